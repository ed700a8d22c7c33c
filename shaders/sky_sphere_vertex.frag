#version 450 core
// Depth test before shading: hidden fragments cost nothing (software rasterisers too).
layout(early_fragment_tests) in;
in vec3 v_radiance;
in vec3 v_position_rel;
out vec4 out_radiance;
void main() { out_radiance = vec4(v_radiance, 1.0); }
