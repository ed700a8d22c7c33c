#version 450 core
// Planet surface: positions arrive camera-relative (computed in double on the CPU, so a
// view 1 m above the ground and one from 1e8 m are both stable).
#ifndef ATMOSPHERE_MODE
#define ATMOSPHERE_MODE 0
#endif
layout(location = 0) in vec3 a_position_rel;  // vertex - camera, metres
layout(location = 1) in vec3 a_normal;        // surface normal, world frame
layout(location = 2) in vec3 a_albedo;        // linear albedo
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
  v_position_rel = a_position_rel;
  v_altitude = altitude_above_camera(u_camera_position, a_position_rel);
  v_normal = a_normal;
  v_albedo = a_albedo;
#if ATMOSPHERE_MODE == 3
  float d = length(a_position_rel);
  vec3 ground_p = u_camera_position + a_position_rel;
  vec3 tau_sun = rm_optical_depth_to_sun(ground_p + a_normal * 1.0, u_sun_direction);
  v_sun_transmittance = tau_sun.x < 0.0 ? vec3(0.0) : exp(-tau_sun);
  v_inscatter = raymarch_radiance(u_camera_position, a_position_rel / max(d, 1e-6), d, u_sun_direction,
                                  v_transmittance);
#endif
  gl_Position = u_view_projection * vec4(a_position_rel, 1.0);
}
