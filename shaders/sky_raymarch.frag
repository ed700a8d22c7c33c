#version 450 core
// Sky by per-fragment ray marching of Eq. 5 (the Table 2 baseline at equal image quality).
// Depth test before shading: hidden fragments cost nothing (software rasterisers too).
layout(early_fragment_tests) in;
#include "common/view.glsl"
#include "atmosphere/raymarch.glsl"
#ifdef SKY_SPHERE
in vec3 v_position_rel;
#else
in vec2 v_ndc;
#endif
out vec4 out_radiance;
void main() {
#ifdef SKY_SPHERE
  vec3 dir = normalize(v_position_rel);
#else
  vec3 dir = view_ray_from_ndc(v_ndc);
#endif
  vec3 t;
  vec3 l = raymarch_radiance(u_camera_position, dir, 1e30, u_sun_direction, t);
  vec3 radiance = l * u_sun_irradiance;
  vec2 ground = rm_sphere(u_camera_position, dir, u_bottom_radius_m);
  if (!(ground.x > 0.0)) radiance += sun_disc_radiance(dir) * t;
  out_radiance = vec4(radiance, 1.0);
}
