#version 450 core
// Sky sphere with per-vertex ray marching (O'Neil 2005, the paper's Table 2 baseline):
// the sphere just inside the outer boundary, drawn with front-face culling.
#include "common/view.glsl"
#include "atmosphere/raymarch.glsl"
layout(location = 0) in vec3 a_position_rel;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_albedo;
out vec3 v_radiance;
out vec3 v_position_rel;
void main() {
  vec3 dir = normalize(a_position_rel);
  vec3 t;
  v_radiance = raymarch_radiance(u_camera_position, dir, 1e30, u_sun_direction, t) * u_sun_irradiance;
  v_position_rel = a_position_rel;
  vec4 clip = u_view_projection * vec4(a_position_rel, 1.0);
  gl_Position = vec4(clip.xy, 0.0, clip.w);  // at infinity (reversed-Z depth 0)
}
