// The GLSL emulation's own routines (atmosphere/src/glsl_cpu.h): exp_psi, the exponential of
// the multiple-scattering table's ln Psi_ms on the CPU, one routine for four lanes and for
// one value.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "glsl_cpu.h"

namespace G = orrery::atmosphere::glsl;

namespace {

std::vector<float> arguments() {
  std::vector<float> xs = {0.0f, -0.0f, 1e-30f, -1e-30f, 1.0f, -1.0f, 88.72f, 88.7228317f, 88.7228394f, 89.5f,
                           -87.33f, -87.34f, -100.0f, -103.5f, -1000.0f, 1000.0f, -1e30f, 1e30f};
  std::mt19937 g(7);
  std::uniform_real_distribution<float> wide(-104.0f, 89.0f), unit(-1.0f, 1.0f);
  for (int i = 0; i < 200000; ++i) {
    xs.push_back(wide(g));
    xs.push_back(unit(g));
    xs.push_back(unit(g) * 1e-3f);
  }
  return xs;
}

}  // namespace

TEST(GlslCpu, ExpPsiIsWithinOneAndAHalfUlpOfTheExactValue) {
  double worst = 0.0;
  float worst_x = 0.0f;
  for (float x : arguments()) {
    const float a = G::exp_psi_scalar(x);
    const double exact = std::exp(static_cast<double>(x));
    if (exact > FLT_MAX) {
      EXPECT_TRUE(std::isinf(a)) << x;
      continue;
    }
    if (exact < FLT_MIN) {  // denormal or 0: within the smallest denormal's step
      EXPECT_LE(std::fabs(a - exact), 1.5 * std::ldexp(1.0, -149)) << x;
      continue;
    }
    const double ulp = std::nextafter(static_cast<float>(exact), INFINITY) - static_cast<float>(exact);
    const double err = std::fabs(a - exact) / ulp;
    if (err > worst) worst = err, worst_x = x;
  }
  std::printf("exp_psi: at most %.3f ulp from the exact value (x = %g)\n", worst, static_cast<double>(worst_x));
  EXPECT_LE(worst, 1.5) << "at x = " << worst_x;
  EXPECT_EQ(G::exp_psi_scalar(0.0f), 1.0f);
  EXPECT_TRUE(std::isnan(G::exp_psi_scalar(NAN)));
  EXPECT_TRUE(std::isinf(G::exp_psi_scalar(INFINITY)));
  EXPECT_EQ(G::exp_psi_scalar(-INFINITY), 0.0f);
}

TEST(GlslCpu, ExpPsiLanesAreTheScalarRoutine) {
  std::vector<float> xs = arguments();
  xs.push_back(NAN);
  xs.push_back(INFINITY);
  xs.push_back(-INFINITY);
  while (xs.size() % 3) xs.push_back(0.5f);
  for (std::size_t i = 0; i < xs.size(); i += 3) {
    const G::vec3 v = G::exp_psi(G::vec3(xs[i], xs[i + 1], xs[i + 2]));
    for (int c = 0; c < 3; ++c) {
      const float s = G::exp_psi_scalar(xs[i + c]);
      if (std::isnan(s)) {
        EXPECT_TRUE(std::isnan(v[c]));
      } else {
        EXPECT_EQ(std::memcmp(&s, &v[c], sizeof s), 0) << xs[i + c] << ": " << s << " vs " << v[c];
      }
    }
  }
}
