#version 450 core
// Sky from the precomputed tables (paper section 4.2): one 3D lookup per fragment for the
// whole ray, phase applied from the 1D table, the viewer outside the atmosphere moved to
// its boundary (evaluate.glsl). Full-screen triangle, or the paper's sky sphere.
#include "common/view.glsl"
#include "atmosphere/evaluate.glsl"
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
  float r = length(u_camera_position);
  vec3 up = u_camera_position / r;
  float mu = dot(up, dir);
  float mu_s = dot(up, u_sun_direction);
  float nu = dot(dir, u_sun_direction);
  AtmosphereScattering s = sky_radiance(r, mu, mu_s, nu);
  vec3 radiance = (s.rayleigh + s.mie) * u_sun_irradiance;
  if (!ray_hits_ground(max(r, atmosphere_bottom_radius_m), mu))
    radiance += sun_disc_radiance(dir) * view_transmittance(r, mu, -1.0);
  out_radiance = vec4(radiance, 1.0);
}
