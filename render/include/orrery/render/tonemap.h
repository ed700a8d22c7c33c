#pragma once
// The CPU twin of shaders/common/tonemap.glsl, for tests that compare GPU and CPU images.
#include <cmath>

namespace orrery::render {
// white: the white point's channel (the sun's irradiance normalised to mean 1; 1 = none).
inline float tonemap_channel(float radiance, float exposure, float white = 1.0f) {
  float x = radiance > 0.0f ? radiance / white * exposure : 0.0f;
  return 1.0f - std::exp(-x);
}
}  // namespace orrery::render
