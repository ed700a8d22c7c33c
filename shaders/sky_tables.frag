#version 450 core
// Sky from the precomputed tables (paper section 4.2): one 3D lookup per fragment for the
// whole ray, phase applied from the 1D table, the viewer outside the atmosphere moved to
// its boundary (evaluate.glsl). Full-screen triangle, or the paper's sky sphere.
// Depth test before shading: hidden fragments cost nothing (software rasterisers too).
layout(early_fragment_tests) in;
#include "common/view.glsl"
#include "atmosphere/evaluate.glsl"
#include "common/albedo.glsl"
uniform float u_ground_radius_m;  // the planet's reference radius (sea level / areoid)
uniform vec3 u_ground_albedo;     // used where there is no albedo map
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
  // Rays that never enter the atmosphere see black space (and the sun's disc): leave early,
  // which is most of the screen in views from orbit.
  float b_top = dot(u_camera_position, dir);
  float c_top = dot(u_camera_position, u_camera_position) - atmosphere_top_radius_m * atmosphere_top_radius_m;
  if (c_top > 0.0 && (b_top >= 0.0 || b_top * b_top < c_top)) {
    out_radiance = vec4(sun_disc_radiance(dir), 1.0);
    return;
  }
  float r = length(u_camera_position);
  vec3 up = u_camera_position / r;
  float mu = dot(up, dir);
  float mu_s = dot(up, u_sun_direction);
  float nu = dot(dir, u_sun_direction);
  // Rays that meet the reference sphere but no mesh fragment (between a coarse mesh's
  // silhouette and the true horizon, or through a crack) see the smooth ground, shaded
  // like the terrain, so the planet's outline stays exact at any mesh resolution.
  float b = dot(u_camera_position, dir);
  float c = dot(u_camera_position, u_camera_position) - u_ground_radius_m * u_ground_radius_m;
  float disc = b * b - c;
  AtmosphereScattering s = sky_radiance(r, mu, mu_s, nu);
  vec3 radiance = (s.rayleigh + s.mie) * u_sun_irradiance;
  if (disc >= 0.0 && -b - sqrt(disc) > 0.0) {
    float d = c / (-b + sqrt(disc));  // near root without cancellation
    vec3 p = u_camera_position + dir * d;
    vec3 n = normalize(p);
    vec3 albedo = surface_albedo(u_ground_albedo, p);
#ifdef GROUND_IS_BOTTOM
    // The reference sphere is the atmosphere's bottom (Earth's sea level): the table's
    // ground ray ends exactly there, so the whole-ray lookup already is Eq. 8's segment.
    float mu_s_g = clamp((r * mu_s + d * nu) / length(p), -1.0, 1.0);
    radiance += ground_radiance(length(p), mu_s_g, dot(n, u_sun_direction), albedo) *
                view_transmittance(r, mu, -1.0) * u_sun_irradiance;
#else
    radiance = terrain_radiance(r, mu, mu_s, nu, d, dot(n, u_sun_direction), albedo) * u_sun_irradiance;
#endif
  } else if (!ray_hits_ground(max(r, atmosphere_bottom_radius_m), mu)) {
    radiance += sun_disc_radiance(dir) * view_transmittance(r, mu, -1.0);
  }
  out_radiance = vec4(radiance, 1.0);
}
