// Shared tone map (render/src/tonemap.cpp mirrors it).
vec3 tonemap(vec3 radiance, float exposure) {
  vec3 x = max(radiance, vec3(0.0)) * exposure;
  return vec3(1.0) - exp(-x);
}
vec3 linear_to_srgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
