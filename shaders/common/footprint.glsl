// The aerial-perspective volume's footprint from space (lut_shade.frag's LUT_SHADE_FOOTPRINT,
// computed per cell by aerial_perspective.frag): for the centre ray of froxel column ij,
// whether it meets the bottom sphere (x: 1 or 0) and the sun's cosine at that ground point
// (y; unused where it misses). Include after common/view.glsl and atmosphere/evaluate.glsl.
vec2 footprint_column(ivec2 ij, ivec2 size) {
  float r = length(u_camera_position);
  float cq = r * r - atmosphere_bottom_radius_m * atmosphere_bottom_radius_m;
  vec3 dc = view_ray_from_ndc((vec2(ij) + 0.5) / vec2(size) * 2.0 - 1.0);
  float b = dot(u_camera_position, dc), disc = b * b - cq;
  bool hc = cq <= 0.0 || (b < 0.0 && disc >= 0.0);
  if (!hc) return vec2(0.0);
  vec3 g = u_camera_position + dc * (cq / (-b + sqrt(disc)));
  return vec2(1.0, dot(g, u_sun_direction) / length(g));
}
// The cell of the four columns a lookup at i0 blends (i0 and its neighbours east and north,
// clamped at the volume's edge): x = any of them meets the ground, y = all do, z = their
// ground points straddle the terminator (the sun within ~6 degrees of the horizon there).
vec4 footprint_cell(ivec2 i0, ivec2 size) {
  ivec2 i1 = min(i0 + 1, size - 1);
  float lo = 1.0, hi = -1.0;
  bool any_hit = false, all_hit = true;
  for (int c = 0; c < 4; ++c) {
    ivec2 ij = ivec2((c & 1) != 0 ? i1.x : i0.x, (c & 2) != 0 ? i1.y : i0.y);
    vec2 col = footprint_column(ij, size);
    bool hc = col.x > 0.5;
    any_hit = any_hit || hc;
    all_hit = all_hit && hc;
    if (hc) {
      lo = min(lo, col.y);
      hi = max(hi, col.y);
    }
  }
  return vec4(any_hit ? 1.0 : 0.0, all_hit ? 1.0 : 0.0, (lo < 0.1 && hi > -0.1) ? 1.0 : 0.0, 0.0);
}

// The terminator's band: a ground point at radius r whose sun cosine is mu_s lies where the
// in-scatter of the segment to it changes faster than a coarse volume's columns follow (the
// night side's falls by orders of magnitude within a column): the sun within
// u_terminator_band.x of its horizon (0.15, ~8.6 degrees), or, on the day side, its
// transmittance to the sun under u_terminator_band.y in a channel (0.1: a denser atmosphere
// than Earth's; for Earth's air at sea level that is within the band already, 0.1 at mu_s ~
// 0.12). The numbers are atmosphere::kTerminatorBandCosine and kTerminatorBandTransmittance
// (the renderer's test of whether the band is in view uses them too). From space the shade
// pass's footprint marks such pixels for the band's own volume (aerial_perspective.frag with
// LUT_AERIAL_BAND), which marches only the columns near them.
uniform vec2 u_terminator_band;
bool footprint_in_band(float r, float mu_s) {
  if (!(mu_s > -u_terminator_band.x)) return false;
  if (mu_s < u_terminator_band.x) return true;
  vec3 t_sun = transmittance_to_top(clamp_radius(r), mu_s);
  return min(t_sun.x, min(t_sun.y, t_sun.z)) < u_terminator_band.y;
}
