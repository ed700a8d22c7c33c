// Curvature-correct surface points. A coarse mesh's flat triangles cut chords below the
// sphere (a 10 degree triangle on Mars sags 13 km), and the atmosphere changes steeply
// with altitude, so evaluating it at the chord would fill far views with haze. Each vertex
// carries its altitude relative to the camera's radius; the fragment is moved radially to
// the interpolated altitude. All in camera-relative terms, so nothing cancels in float for
// a camera 2 m above the ground (the correction is then ~0).
float altitude_above_camera(vec3 camera_position, vec3 rel) {
  // |C + rel| - |C| without subtracting two planet-sized numbers.
  float rc = length(camera_position);
  return (2.0 * dot(camera_position, rel) + dot(rel, rel)) / (length(camera_position + rel) + rc);
}
vec3 surface_point_rel(vec3 camera_position, vec3 rel, float vertex_altitude) {
  float sag = vertex_altitude - altitude_above_camera(camera_position, rel);
  return rel + normalize(camera_position + rel) * sag;
}
