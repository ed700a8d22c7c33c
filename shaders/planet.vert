#version 450 core
// Planet surface: positions arrive camera-relative (computed in double on the CPU, so a
// view 1 m above the ground and one from 1e8 m are both stable).
layout(location = 0) in vec3 a_position_rel;  // vertex - camera, metres
layout(location = 1) in vec3 a_normal;        // surface normal, world frame
layout(location = 2) in vec3 a_albedo;        // linear albedo
uniform mat4 u_view_projection;               // rotation-only view, reversed-Z infinite
out vec3 v_position_rel;
out vec3 v_normal;
out vec3 v_albedo;
void main() {
  v_position_rel = a_position_rel;
  v_normal = a_normal;
  v_albedo = a_albedo;
  gl_Position = u_view_projection * vec4(a_position_rel, 1.0);
}
