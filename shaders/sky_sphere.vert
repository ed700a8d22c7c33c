#version 450 core
// The paper's sky sphere: a shell just inside the atmosphere's outer boundary, front faces
// culled from inside. The fragment shader evaluates the atmosphere per fragment along
// the direction to the shell vertex.
#include "common/view.glsl"
layout(location = 0) in vec3 a_position_rel;
out vec3 v_position_rel;
void main() {
  v_position_rel = a_position_rel;
  vec4 clip = u_view_projection * vec4(a_position_rel, 1.0);
  gl_Position = vec4(clip.xy, 0.0, clip.w);  // at infinity (reversed-Z depth 0)
}
