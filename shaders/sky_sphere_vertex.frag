#version 450 core
in vec3 v_radiance;
in vec3 v_position_rel;
out vec4 out_radiance;
void main() { out_radiance = vec4(v_radiance, 1.0); }
