#version 450 core
// The lut method's sky-view tables for this frame (atmosphere/lut.glsl): one fragment per
// texel, the same functions the CPU evaluator runs. Without SKY_VIEW_MULTIPLE the Rayleigh
// and Mie tables (an azimuth x zenith target with two colour attachments, sky_view_texel);
// with it the multiple table (its own azimuths, the same rows: sky_view_multiple_texel).
#include "atmosphere/evaluate.glsl"
#include "atmosphere/lut.glsl"
uniform float u_view_r;         // the viewer's radius, clamped into the atmosphere
uniform float u_view_altitude;  // its altitude, computed in double on the CPU
uniform float u_view_mu_s;      // cos of the sun's zenith at the viewer
#ifdef SKY_VIEW_MULTIPLE
layout(location = 0) out vec4 out_multiple;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  out_multiple = vec4(sky_view_multiple_texel(u_view_r, u_view_altitude, u_view_mu_s, p.x, p.y).multiple, 0.0);
}
#else
layout(location = 0) out vec4 out_rayleigh;
layout(location = 1) out vec4 out_mie;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  LutScattering s = sky_view_texel(u_view_r, u_view_altitude, u_view_mu_s, p.x, p.y);
  out_rayleigh = vec4(s.rayleigh, 0.0);
  out_mie = vec4(s.mie, 0.0);
}
#endif
