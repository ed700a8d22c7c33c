#pragma once
// GLSL emulation for compiling the shared shaders (shaders/atmosphere/*.glsl) as C++: glm
// for the vector types and functions, and samplers with GL_LINEAR + GL_CLAMP_TO_EDGE
// filtering (texel i centred at (i + 0.5) / n, weights in float like the GPU). Internal
// to atmosphere/ (evaluator.cpp, lut.cpp).
#include <algorithm>
#include <cmath>
#include <cstddef>
#if defined(__SSE2__) && !defined(ORRERY_NO_SIMD)
#include <emmintrin.h>
#endif

#include <glm/common.hpp>
#include <glm/exponential.hpp>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace orrery::atmosphere::glsl {

using namespace glm;


// Emulated samplers: GL_LINEAR, GL_CLAMP_TO_EDGE, texel i centred at (i + 0.5) / n,
// computed in float like the GPU (which may use fewer bits for the weights).
struct sampler1D {
  const float* data = nullptr;
  int width = 0, channels = 4;
};
struct sampler2D {
  const float* data = nullptr;
  int width = 0, height = 0, channels = 4;
};
struct sampler3D {
  const float* data = nullptr;
  int width = 0, height = 0, depth = 0, channels = 4;
};

struct Tap {
  int i0, i1;
  float f;
};
// floor(x) for the taps: without SSE4.1 (the x86-64 baseline) std::floor is a dozen
// instructions; truncation corrected for negative x is the same value for |x| < 2^31 (a
// tap's x is at most a table's width), and a NaN still gives a NaN weight.
[[gnu::always_inline]] inline float tap_floor(float x) {
  float t = float(static_cast<int>(x));
  return t > x ? t - 1.0f : t;
}
[[gnu::always_inline]] inline Tap linear_tap(float u, int n) {
  float x = u * float(n) - 0.5f;
  float fl = x == x ? tap_floor(x) : x;
  Tap t;
  t.f = x - fl;
  int i = int(fl);
  t.i0 = std::clamp(i, 0, n - 1);
  t.i1 = std::clamp(i + 1, 0, n - 1);
  return t;
}
inline vec4 fetch(const float* data, std::size_t index, int channels) {
  const float* p = data + index * channels;
  if (channels == 4) return vec4(p[0], p[1], p[2], p[3]);  // every table the shaders sample
  vec4 v(0.0f, 0.0f, 0.0f, 1.0f);
  for (int c = 0; c < channels && c < 4; ++c) v[c] = p[c];
  return v;
}
inline vec4 texture(const sampler1D& s, float u) {
  Tap x = linear_tap(u, s.width);
  return mix(fetch(s.data, x.i0, s.channels), fetch(s.data, x.i1, s.channels), x.f);
}
// Four channels (every table the shaders sample) read straight from the rows: the generic
// channel loop, inlined at every call, was a fifth of the CPU sky view's time (perf).
[[gnu::always_inline]] inline vec4 load4(const float* p) { return vec4(p[0], p[1], p[2], p[3]); }
// The bilinear blend of four RGBA texels, mix() of glm (a (1 - f) + b f) per channel; with
// SSE2 the four channels at once, the same operations per lane and so the same bits.
#if defined(__SSE2__) && !defined(ORRERY_NO_SIMD)
[[gnu::always_inline]] inline __m128 blend4_ps(const float* p00, const float* p10, const float* p01, const float* p11,
                                               float fx, float fy) {
  const __m128 gx = _mm_set1_ps(1.0f - fx), wx = _mm_set1_ps(fx);
  const __m128 gy = _mm_set1_ps(1.0f - fy), wy = _mm_set1_ps(fy);
  const __m128 a = _mm_add_ps(_mm_mul_ps(_mm_loadu_ps(p00), gx), _mm_mul_ps(_mm_loadu_ps(p10), wx));
  const __m128 b = _mm_add_ps(_mm_mul_ps(_mm_loadu_ps(p01), gx), _mm_mul_ps(_mm_loadu_ps(p11), wx));
  return _mm_add_ps(_mm_mul_ps(a, gy), _mm_mul_ps(b, wy));
}
#endif
[[gnu::always_inline]] inline vec4 blend4(const float* p00, const float* p10, const float* p01, const float* p11,
                                          float fx, float fy) {
#if defined(__SSE2__) && !defined(ORRERY_NO_SIMD)
  alignas(16) float out[4];
  _mm_store_ps(out, blend4_ps(p00, p10, p01, p11, fx, fy));
  return vec4(out[0], out[1], out[2], out[3]);
#else
  vec4 a = mix(load4(p00), load4(p10), fx);
  vec4 b = mix(load4(p01), load4(p11), fx);
  return mix(a, b, fy);
#endif
}
[[gnu::always_inline]] inline vec4 texture(const sampler2D& s, vec2 uv) {
  Tap x = linear_tap(uv.x, s.width), y = linear_tap(uv.y, s.height);
  if (s.channels == 4) [[likely]] {
    const float* r0 = s.data + static_cast<std::size_t>(y.i0) * s.width * 4;
    const float* r1 = s.data + static_cast<std::size_t>(y.i1) * s.width * 4;
    return blend4(r0 + 4 * x.i0, r0 + 4 * x.i1, r1 + 4 * x.i0, r1 + 4 * x.i1, x.f, y.f);
  }
  auto at = [&](int i, int j) {
    return fetch(s.data, static_cast<std::size_t>(j) * s.width + i, s.channels);
  };
  vec4 a = mix(at(x.i0, y.i0), at(x.i1, y.i0), x.f);
  vec4 b = mix(at(x.i0, y.i1), at(x.i1, y.i1), x.f);
  return mix(a, b, y.f);
}
inline vec4 texture(const sampler3D& s, vec3 uvw) {
  Tap x = linear_tap(uvw.x, s.width), y = linear_tap(uvw.y, s.height),
      z = linear_tap(uvw.z, s.depth);
  auto at = [&](int i, int j, int k) {
    return fetch(s.data, (static_cast<std::size_t>(k) * s.height + j) * s.width + i, s.channels);
  };
  vec4 a0 = mix(at(x.i0, y.i0, z.i0), at(x.i1, y.i0, z.i0), x.f);
  vec4 b0 = mix(at(x.i0, y.i1, z.i0), at(x.i1, y.i1, z.i0), x.f);
  vec4 a1 = mix(at(x.i0, y.i0, z.i1), at(x.i1, y.i0, z.i1), x.f);
  vec4 b1 = mix(at(x.i0, y.i1, z.i1), at(x.i1, y.i1, z.i1), x.f);
  return mix(mix(a0, b0, y.f), mix(a1, b1, y.f), z.f);
}

// exp for Psi_ms (lut.glsl's exp_psi on the CPU): one routine for four lanes and for one
// value, so that the CPU's sky view (four azimuths at once, atmosphere/src/lut_fan_lanes.h)
// and a march alone get the same bits (glibc's expf is not to the bit what a vector routine
// computes). Cody-Waite reduction x = n ln2 + r (|r| <= ln2 / 2; ln2's high part has 9
// bits, so n ln2_hi is exact for the |n| <= 150 of the clamp), e^r by its Taylor series to
// r^7 (truncation under 6e-9 relative), then 2^n as two factors 2^(n/2) 2^(n - n/2), each a
// normal float for n in [-150, 128]: results below FLT_MIN come out as denormals, above
// FLT_MAX as inf. NaN stays NaN. tests/atmosphere/test_glsl_cpu.cpp: within 1.5 ulp of the
// exact value, and the lanes' bits are the scalar routine's.
inline float exp_psi_scalar(float x) {
  if (x != x) return x;
  x = std::min(89.0f, std::max(-104.0f, x));
  const int n = static_cast<int>(std::nearbyint(x * 1.44269504088896341f));  // nearest, as cvtps2dq
  const float fn = static_cast<float>(n);
  const float r = (x - fn * 0.693359375f) - fn * -2.12194440e-4f;
  float p = 1.0f / 5040.0f;
  p = p * r + 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  const int n1 = n >> 1, n2 = n - n1;  // floor(n / 2), as psrad
  return (p * std::ldexp(1.0f, n1)) * std::ldexp(1.0f, n2);
}
#if defined(__SSE2__) && !defined(ORRERY_NO_SIMD)
[[gnu::always_inline]] inline __m128 exp_ps(__m128 x) {
  // max(-104, x) keeps x where it is NaN (its second operand), and so does the min.
  x = _mm_min_ps(_mm_set1_ps(89.0f), _mm_max_ps(_mm_set1_ps(-104.0f), x));
  const __m128i n = _mm_cvtps_epi32(_mm_mul_ps(x, _mm_set1_ps(1.44269504088896341f)));
  const __m128 fn = _mm_cvtepi32_ps(n);
  const __m128 r = _mm_sub_ps(_mm_sub_ps(x, _mm_mul_ps(fn, _mm_set1_ps(0.693359375f))),
                              _mm_mul_ps(fn, _mm_set1_ps(-2.12194440e-4f)));
  __m128 p = _mm_set1_ps(1.0f / 5040.0f);
  p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(1.0f / 720.0f));
  p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(1.0f / 120.0f));
  p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(1.0f / 24.0f));
  p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(1.0f / 6.0f));
  p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(0.5f));
  p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(1.0f));
  p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(1.0f));
  const __m128i n1 = _mm_srai_epi32(n, 1), n2 = _mm_sub_epi32(n, n1);
  const __m128i bias = _mm_set1_epi32(127);
  const __m128 s1 = _mm_castsi128_ps(_mm_slli_epi32(_mm_add_epi32(n1, bias), 23));
  const __m128 s2 = _mm_castsi128_ps(_mm_slli_epi32(_mm_add_epi32(n2, bias), 23));
  return _mm_mul_ps(_mm_mul_ps(p, s1), s2);
}
inline vec3 exp_psi(vec3 v) {
  alignas(16) float f[4] = {v.x, v.y, v.z, 0.0f};
  _mm_store_ps(f, exp_ps(_mm_load_ps(f)));
  return vec3(f[0], f[1], f[2]);
}
#else
inline vec3 exp_psi(vec3 v) { return vec3(exp_psi_scalar(v.x), exp_psi_scalar(v.y), exp_psi_scalar(v.z)); }
#endif

// textureLod(s, x, 0): the shader samples with an explicit level (the tables have no
// mipmaps) so that lookups inside branches need no derivatives and the branches stay real.
template <class S, class X>
[[gnu::always_inline]] inline vec4 textureLod(const S& s, X x, float) {
  return texture(s, x);
}

}  // namespace orrery::atmosphere::glsl
