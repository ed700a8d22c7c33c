#version 450 core
// The lut method's aerial-perspective volume for this frame (atmosphere/lut.glsl): one
// fragment per column (a target without attachments of the volume's width x height),
// marching from the viewer along the column's ray once (inside the atmosphere a froxel
// column's centre ray; from space from where its ray enters, and with LUT_AERIAL_POLAR a
// column by azimuth and impact parameter, aerial_space_column), through every slice
// (aerial_slice_distance in lut.glsl; inside the atmosphere the slices LutEvaluator lays
// along a ray, and the column goes on under the ground: lut_march_through_ground), and
// each slice's piece is integrated with lut_steps nodes (LutSpec::aerial_steps) onto what
// the slices before it hold. Stored with imageStore: Rayleigh and Mie without phase
// (applied per pixel), multiple scattering, and the optical depth's r, g, b in the alphas;
// a layer of three 2D-array targets per slice.
// With LUT_AERIAL_BAND (a viewer outside the atmosphere) the volume is the terminator band's
// own: screen columns a few pixels apart (LutSpec::aerial_band_pixels), or from afar with
// LUT_AERIAL_POLAR columns by azimuth and impact parameter (aerial_band_azimuths x
// aerial_band_rows), their values logarithms as from afar, and only the columns within one column of a ground point in the
// band (footprint_in_band) are marched; every column stores whether its centre ray meets
// the ground, whether it was marched and the sun's cosine at its ground point, for the shade
// pass's footprint (LUT_AERIAL_BAND_CHECK in lut_shade.frag).
#include "common/view.glsl"
#include "atmosphere/evaluate.glsl"
#include "atmosphere/lut.glsl"
#include "common/footprint.glsl"
uniform float u_camera_altitude_m;  // above the atmosphere's bottom, computed in double
uniform float u_aerial_depth_m;     // D
uniform ivec3 u_aerial_size;        // froxels across, down, slices (N)
layout(binding = 0, rgba32f) uniform writeonly image2DArray aerial_rayleigh_out;
layout(binding = 1, rgba32f) uniform writeonly image2DArray aerial_mie_out;
layout(binding = 2, rgba32f) uniform writeonly image2DArray aerial_multiple_out;
// The footprint's cell named by this column (common/footprint.glsl; read from space).
layout(binding = 3, rgba32f) uniform writeonly image2D aerial_footprint_out;
#ifdef LUT_AERIAL_BAND
// A band column's centre ray: whether it meets the ground (x: 1 or 0) and the sun's cosine
// at that ground point (y): the screen's (footprint_column), or by azimuth and impact
// parameter, where the lower half meets the ground by construction.
vec2 band_column(ivec2 ij, float r, float mu_s) {
#ifdef LUT_AERIAL_POLAR
  if (ij.y < 0 || ij.y >= u_aerial_size.y / 2) return vec2(0.0);
  int n = u_aerial_size.x - 1;
  int i = ij.x < 0 ? -ij.x : (ij.x > n ? 2 * n - ij.x : ij.x);  // azimuths beyond 0 and pi: mirrored
  vec2 column = aerial_space_column(i, ij.y, u_aerial_size.xy, r, mu_s);
  float rb = atmosphere_bottom_radius_m;
  float d = max(-r * column.x - safe_sqrt(r * r * column.x * column.x - (r - rb) * (r + rb)), 0.0);
  return vec2(1.0, clamp_cosine((r * mu_s + d * column.y) / rb));
#else
  return footprint_column(ij, u_aerial_size.xy);
#endif
}
#endif
void main() {
  ivec2 froxel = ivec2(gl_FragCoord.xy);
  float r = length(u_camera_position);
  vec3 up = u_camera_position / r;
  float mu_s = dot(up, u_sun_direction);
#ifdef LUT_AERIAL_POLAR
  // From space, by azimuth and impact parameter (atmosphere/lut.glsl).
  vec2 column = aerial_space_column(froxel.x, froxel.y, u_aerial_size.xy, r, mu_s);
  float nu = column.y;
  AtmosphereRay v = viewer_at_boundary(r, column.x, mu_s, nu, -1.0);
#else
  vec2 ndc = gl_FragCoord.xy / vec2(u_aerial_size.xy) * 2.0 - 1.0;  // the froxel column's centre
  vec3 dir = view_ray_from_ndc(ndc);
  float nu = dot(dir, u_sun_direction);
  AtmosphereRay v = viewer_at_boundary(r, dot(up, dir), mu_s, nu, -1.0);
#endif
#ifdef LUT_AERIAL_BAND
  // Marched only near the band: where it or one of its eight neighbours has its ground point
  // in it (a pixel's lookup blends the four columns around it, and at least one of those
  // lies in the band wherever the pixel does).
  bool needed = false;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      vec2 col = band_column(froxel + ivec2(dx, dy), r, mu_s);
      if (col.x > 0.5 && footprint_in_band(atmosphere_bottom_radius_m, col.y)) needed = true;
    }
  vec2 own = band_column(froxel, r, mu_s);
  imageStore(aerial_footprint_out, froxel, vec4(own.x, needed && v.outside ? 1.0 : 0.0, own.y, 0.0));
  if (!needed || !v.outside) return;
#elif !defined(LUT_AERIAL_POLAR)
  // A viewer outside the atmosphere: the column starts where its ray enters (v), the
  // footprint's cell tells the shade pass where the volume cannot shade the ground (by
  // azimuth and impact parameter the shade pass tests the pixel's own ground point).
  if (v.outside) imageStore(aerial_footprint_out, froxel, footprint_cell(froxel, u_aerial_size.xy));
#endif
  float h = v.outside ? atmosphere_top_radius_m - atmosphere_bottom_radius_m : max(u_camera_altitude_m, 0.0);
#ifdef LUT_AERIAL_POLAR
  // The lower rows meet the ground by construction (the last one grazes it: the distance to
  // its tangent point), whatever the float test says.
  bool hits = froxel.y < u_aerial_size.y / 2;
#else
  bool hits = lut_hits_ground(v.r, h, v.mu);
#endif
  // From space the column's own path (to the ground, or out of the atmosphere again);
  // inside, slices at fixed distances, and the column goes on under the ground.
  float end = hits ? lut_distance_to_ground(v.r, h, v.mu) : distance_to_top(v.r, v.mu);
  LutScattering s = lut_zero();
  float t = 0.0;
  for (int k = 0; k < u_aerial_size.z; ++k) {
    float next = aerial_slice_distance(k, u_aerial_size.z, u_aerial_depth_m, end, v.outside);
    if (!v.misses) {
      if (v.outside) s = lut_march_between(s, v.r, h, v.mu, v.mu_s, nu, t, next, kLutSourceSun);
      else s = lut_march_through_ground(s, v.r, h, v.mu, v.mu_s, nu, t, next, kLutSourceSun);
    }
    t = next;
    ivec3 at = ivec3(froxel, k);
#if defined(LUT_AERIAL_POLAR) || defined(LUT_AERIAL_BAND)
    imageStore(aerial_rayleigh_out, at, vec4(aerial_space_encode(s.rayleigh), s.optical_depth.r));
    imageStore(aerial_mie_out, at, vec4(aerial_space_encode(s.mie), s.optical_depth.g));
    imageStore(aerial_multiple_out, at, vec4(aerial_space_encode(s.multiple), s.optical_depth.b));
#else
    imageStore(aerial_rayleigh_out, at, vec4(s.rayleigh, s.optical_depth.r));
    imageStore(aerial_mie_out, at, vec4(s.mie, s.optical_depth.g));
    imageStore(aerial_multiple_out, at, vec4(s.multiple, s.optical_depth.b));
#endif
  }
}
