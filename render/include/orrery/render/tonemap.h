#pragma once
// The CPU twin of shaders/common/tonemap.glsl, for tests that compare GPU and CPU images.
#include <cmath>

namespace orrery::render {
inline float tonemap_channel(float radiance, float exposure) {
  float x = radiance > 0.0f ? radiance * exposure : 0.0f;
  return 1.0f - std::exp(-x);
}
}  // namespace orrery::render
