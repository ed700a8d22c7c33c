#version 450 core
// Planet pass of the deferred (lut) frame: what lighting needs and nothing else, so the
// atmosphere is shaded once per pixel afterwards (lut_shade.frag) and hidden terrain
// costs only this: the camera-relative surface point (curvature-corrected) with n . sun,
// and the albedo with a planet flag (1; the targets are not cleared, so elsewhere they hold
// an older frame's values: lut_shade.frag reads them only where the stencil marks a planet).
// The smooth reference sphere where the mesh left ground uncovered (depth at infinity) is
// filled in two full-screen steps, neither writing depth:
//  - GBUFFER_SPHERE_MASK: the ray-sphere test alone, with late fragment tests (an early
//    stencil write would land before the discard of sky pixels): stencil 2 where it hits;
//  - GBUFFER_SPHERE: the G-buffer of those pixels (stencil 2, early tests), which sets
//    their stencil to 1 like the mesh's.
#ifndef GBUFFER_SPHERE_MASK
layout(early_fragment_tests) in;
#endif
#include "common/view.glsl"
#include "common/albedo.glsl"
#if defined(GBUFFER_SPHERE) || defined(GBUFFER_SPHERE_MASK)
#define GBUFFER_FULLSCREEN 1
uniform float u_ground_radius_m;
uniform vec3 u_ground_albedo;
in vec2 v_ndc;
#endif
#ifndef GBUFFER_FULLSCREEN
in vec3 v_position_rel;
in vec3 v_normal;
in vec3 v_albedo;
in float v_altitude;
#include "common/terrain_normal.glsl"
#include "common/surface.glsl"
#endif
layout(location = 0) out vec4 out_position;  // xyz: surface point minus camera (m); w: n . sun
layout(location = 1) out vec4 out_albedo;    // rgb: albedo; a: 1 = planet
void main() {
#ifdef GBUFFER_FULLSCREEN
  vec3 dir = view_ray_from_ndc(v_ndc);
  float b = dot(u_camera_position, dir);
  float c = dot(u_camera_position, u_camera_position) - u_ground_radius_m * u_ground_radius_m;
  float disc = b * b - c;
  if (!(disc >= 0.0 && -b - sqrt(disc) > 0.0)) discard;  // the sky
#endif
#ifdef GBUFFER_SPHERE_MASK
  out_position = vec4(0.0);
  out_albedo = vec4(0.0);
#elif defined(GBUFFER_SPHERE)
  vec3 rel = dir * (c / (-b + sqrt(disc)));
  vec3 p = u_camera_position + rel;
  out_position = vec4(rel, dot(normalize(p), u_sun_direction));
  out_albedo = vec4(surface_albedo(u_ground_albedo, p), 1.0);
#else
  vec3 rel = surface_point_rel(u_camera_position, v_position_rel, v_altitude);
  float n_dot_s = dot(terrain_pixel_normal(v_normal), u_sun_direction);
  out_position = vec4(rel, n_dot_s);
  out_albedo = vec4(surface_albedo(v_albedo, u_camera_position + v_position_rel), 1.0);
#endif
}
