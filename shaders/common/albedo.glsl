// Surface colour: the planet's equirectangular albedo map sampled per fragment by the
// fragment's own latitude/longitude (no seam, no per-vertex blur), else the vertex albedo.
uniform int u_has_albedo_map;
uniform float u_albedo_lon_left_deg;   // longitude of the map's left edge
layout(binding = 5) uniform sampler2D u_albedo_map;  // linear RGB, cell-registered
vec3 surface_albedo(vec3 vertex_albedo, vec3 world_position) {
  if (u_has_albedo_map == 0) return vertex_albedo;
  vec3 n = normalize(world_position);
  float lat = asin(clamp(n.z, -1.0, 1.0));
  float lon = atan(n.y, n.x);
  const float pi = 3.14159265358979;
  float u = (degrees(lon) - u_albedo_lon_left_deg) / 360.0;
  float v = 0.5 - lat / pi;
  return textureLod(u_albedo_map, vec2(fract(u), v), 0.0).rgb;  // no mipmaps; fine inside branches
}
