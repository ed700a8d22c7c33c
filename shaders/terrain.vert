#version 450 core
// Terrain patches (terrain/terrain_mesh.h): float positions relative to the patch origin;
// u_origin_rel = patch origin - camera, computed in double on the CPU, so the GPU never
// sees a planet-sized float. Geomorphing is already applied to position and normal.
#ifndef ATMOSPHERE_MODE
#define ATMOSPHERE_MODE 0
#endif
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec3 a_albedo;
layout(location = 4) in float a_elevation_m;
uniform vec3 u_origin_rel;
uniform int u_ocean;            // 1: elevation < 0 is water at sea level
uniform vec3 u_ocean_albedo;
out vec3 v_position_rel;
out vec3 v_normal;
out vec3 v_albedo;
out float v_altitude;  // vertex altitude above the camera radius (common/surface.glsl)
#include "common/view.glsl"
#include "common/surface.glsl"
#if ATMOSPHERE_MODE == 3
#include "atmosphere/raymarch.glsl"
out vec3 v_inscatter;
out vec3 v_transmittance;
out vec3 v_sun_transmittance;
#endif
void main() {
  vec3 rel = u_origin_rel + a_position;
  v_position_rel = rel;
  v_altitude = altitude_above_camera(u_camera_position, rel);
  v_normal = a_normal;
  v_albedo = (u_ocean == 1 && a_elevation_m < 0.0) ? u_ocean_albedo : a_albedo;
#if ATMOSPHERE_MODE == 3
  float d = length(rel);
  vec3 ground_p = u_camera_position + rel;
  vec3 tau_sun = rm_optical_depth_to_sun(ground_p + a_normal * 1.0, u_sun_direction);
  v_sun_transmittance = tau_sun.x < 0.0 ? vec3(0.0) : exp(-tau_sun);
  v_inscatter = raymarch_radiance(u_camera_position, rel / max(d, 1e-6), d, u_sun_direction, v_transmittance);
#endif
  gl_Position = u_view_projection * vec4(rel, 1.0);
}
