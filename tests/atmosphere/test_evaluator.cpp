#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "orrery/atmosphere/evaluator.h"
#include "orrery/atmosphere/reference.h"
#include "orrery/atmosphere/tables.h"

using namespace orrery::atmosphere;

namespace {

TableSet tables_for(const AtmosphereParameters& p, Parameterisation pm, int size, int samples) {
  TableSpec spec;
  spec.parameterisation = pm;
  spec.sizes.scattering_h = spec.sizes.scattering_s = spec.sizes.scattering_v = size;
  spec.sizes.transmittance_mu = 256;
  spec.sizes.transmittance_h = 64;
  spec.samples = samples;
  spec.transmittance_samples = 128;
  return TableSet::build(p, spec);
}

const TableSet& earth_improved() {
  static TableSet set = tables_for(preset("earth"), Parameterisation::improved, 64, 32);
  return set;
}

double in_plane(double mu, double mu_s) {
  return mu * mu_s + std::sqrt((1 - mu * mu) * (1 - mu_s * mu_s));
}

}  // namespace

TEST(Evaluator, ImprovedMappingKeepsTheHorizonSidesApart) {
  Evaluator ev(earth_improved());
  const int n = earth_improved().scattering->size_v, half = n / 2;
  const float rb = 6360e3f;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 2000; ++i) {
    float r = rb + 60e3f * u(rng);
    float mu = 2 * u(rng) - 1;
    bool ground = mu < 0 && r * r * mu * mu - (r - rb) * (r + rb) >= 0;
    glm::vec3 uvw = ev.scattering_uvw(r, mu, 0.3f, ground, false);
    float x = uvw.x * n;  // texel units
    if (ground) {
      EXPECT_GE(x, 0.5f - 1e-3f);
      EXPECT_LE(x, half - 0.5f + 1e-3f);
    } else {
      EXPECT_GE(x, half + 0.5f - 1e-3f);
      EXPECT_LE(x, n - 0.5f + 1e-3f);
    }
    EXPECT_GE(uvw.y * earth_improved().scattering->size_s, 0.5f - 1e-3f);
    EXPECT_GE(uvw.z * earth_improved().scattering->size_h, 0.5f - 1e-3f);
  }
}

TEST(Evaluator, TransmittanceMatchesReference) {
  AtmosphereParameters p = preset("earth");
  ReferenceIntegrator ref(p);
  Evaluator ev(earth_improved());
  for (double h : {0.0, 1000.0, 10e3, 59e3})
    for (double mu : {1.0, 0.5, 0.1, 0.0}) {
      double r = p.bottom_radius_m + h;
      Rgb expect = ref.transmittance_to_top(r, mu);
      glm::vec3 got = ev.transmittance_to_top(float(r), float(mu));
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], expect[c], 2e-3 + 0.01 * expect[c]) << h << " " << mu;
    }
}

// Eq. 8 corrected: within 1 % of the reference for segments from 1 m to 100 km in
// daylight (viewer >= 100 m up: below that float radii, 0.5 m steps, dominate).
TEST(Evaluator, CorrectedEq8Within1PercentForSegments1mTo100km) {
  AtmosphereParameters p = preset("earth");
  ReferenceIntegrator ref(p);
  TableSet set = tables_for(p, Parameterisation::improved, 128, 32);
  Evaluator ev(set);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0, worst_paper = 0.0;
  for (int i = 0; i < 300; ++i) {
    double r = p.bottom_radius_m + 100.0 + 10e3 * u(rng) * u(rng);
    double mu = -0.3 + 0.9 * u(rng);
    double mu_s = 0.1 + 0.9 * u(rng);
    double nu = in_plane(mu, mu_s);
    double d = std::pow(10.0, 5.0 * u(rng));
    auto want = ref.evaluate(r, mu, mu_s, nu, d);
    auto got = ev.evaluate_ray(r, mu, mu_s, nu, d, Eq8Form::corrected);
    auto paper = ev.evaluate_ray(r, mu, mu_s, nu, d, Eq8Form::paper);
    for (int c = 0; c < 3; ++c) {
      double w = want.rayleigh[c] + want.mie[c];
      double e = std::abs(got.rayleigh[c] + got.mie[c] - w) / w;
      EXPECT_LE(e, 0.01) << "r=" << r << " mu=" << mu << " mu_s=" << mu_s << " d=" << d;
      EXPECT_GE(got.rayleigh[c], 0.0f);
      EXPECT_GE(got.mie[c], 0.0f);
      worst = std::max(worst, e);
      worst_paper = std::max(worst_paper, std::abs(paper.rayleigh[c] + paper.mie[c] - w) / w);
      EXPECT_NEAR(got.transmittance[c], want.transmittance[c], 0.01 * want.transmittance[c] + 1e-4);
    }
  }
  std::printf("[eq8] worst rel. error: corrected %.3f %%, paper %.1f %%\n", 100 * worst, 100 * worst_paper);
  EXPECT_GT(worst_paper, 0.1);  // flaws D, E, F are real
}

TEST(Evaluator, ViewerOutsideIsMovedToTheBoundary) {
  const TableSet& set = earth_improved();
  Evaluator ev(set);
  const double rt = set.params.top_radius_m;
  // At the top looking down at -0.5 vs. from 100 km further back along the same ray.
  double mu = -0.5, mu_s = 0.6, nu = in_plane(mu, mu_s), back = 100e3;
  double r2 = std::sqrt(rt * rt - 2 * rt * mu * back + back * back);
  double mu2 = (rt * mu - back) / r2, mu_s2 = (rt * mu_s - back * nu) / r2;
  auto a = ev.evaluate_ray(rt, mu, mu_s, nu, -1.0, Eq8Form::corrected);
  auto b = ev.evaluate_ray(r2, mu2, mu_s2, nu, -1.0, Eq8Form::corrected);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.rayleigh[c], b.rayleigh[c], 2e-3 * a.rayleigh[c]);
  auto miss = ev.evaluate_ray(1e8, 0.5, 0.5, 0.5, -1.0, Eq8Form::corrected);
  EXPECT_EQ(miss.rayleigh, glm::vec3(0.0f));
  EXPECT_EQ(miss.transmittance, glm::vec3(1.0f));
  auto far = ev.evaluate_ray(1e9, -1.0, 0.5, -0.5, -1.0, Eq8Form::corrected);
  for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(far.rayleigh[c]) && far.rayleigh[c] >= 0.0f);
}

TEST(Evaluator, TerrainLightingEqs9To12) {
  const TableSet& set = earth_improved();
  Evaluator ev(set);
  const float rb = float(set.params.bottom_radius_m);
  // Sun at the zenith over flat ground, viewed from 1 km straight down.
  glm::vec3 ground = ev.ground_radiance(rb, 1.0f, 1.0f, glm::vec3(0.3f));
  glm::vec3 t_sun = ev.transmittance_to_sun(rb, 1.0f);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(ground[c], 0.3f / 3.14159265f * t_sun[c], 1e-6f);
  glm::vec3 total = ev.terrain_radiance(rb + 1000.0f, -1.0f, 1.0f, -1.0f, 1000.0f, 1.0f, glm::vec3(0.3f));
  glm::vec3 t_view = ev.view_transmittance(rb + 1000.0f, -1.0f, 1000.0f);
  auto seg = ev.segment_radiance(rb + 1000.0f, -1.0f, 1.0f, -1.0f, 1000.0f);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(total[c], ground[c] * t_view[c] + seg.rayleigh[c] + seg.mie[c], 1e-6f);
  // No light on the night side.
  EXPECT_EQ(ev.ground_radiance(rb, -0.5f, 1.0f, glm::vec3(0.3f)), glm::vec3(0.0f));
}

TEST(Evaluator, PaperParameterisationWorksToo) {
  TableSet set = tables_for(preset("earth-paper"), Parameterisation::paper, 32, 16);
  Evaluator ev(set);
  auto s = ev.evaluate_ray(6361e3, 0.3, 0.5, in_plane(0.3, 0.5), -1.0, Eq8Form::paper);
  EXPECT_GT(s.rayleigh.b, 0.0f);
  auto out = ev.evaluate_ray(7e6, -0.95, 0.5, -0.2, -1.0, Eq8Form::paper);  // outside slot
  EXPECT_GT(out.rayleigh.b, 0.0f);
}

TEST(Evaluator, GlslFileIsTheEvaluatorsSource) {
  std::ifstream in(std::string(ORRERY_SOURCE_DIR) + "/shaders/atmosphere/evaluate.glsl");
  ASSERT_TRUE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string src = ss.str();
  EXPECT_EQ(src.find("\n#version"), std::string::npos);
  EXPECT_NE(src.rfind("#version", 0), 0u);
  EXPECT_EQ(src.find("void main"), std::string::npos);
  for (const char* name :
       {"uniform sampler2D atmosphere_transmittance", "uniform sampler3D atmosphere_rayleigh",
        "uniform sampler3D atmosphere_mie", "uniform sampler1D atmosphere_phase",
        "vec3 transmittance_to_top(", "vec3 transmittance_to_sun(", "sky_radiance(",
        "segment_radiance(", "vec3 terrain_radiance(", "vec3 ground_radiance(",
        "uniform int atmosphere_eq8", "uniform ivec3 atmosphere_scattering_size"})
    EXPECT_NE(src.find(name), std::string::npos) << name;
}

// The table path through the hard cases: finite and non-negative everywhere.
TEST(Evaluator, HardCasesFiniteNonNegative) {
  for (Parameterisation pm : {Parameterisation::paper, Parameterisation::improved}) {
    for (const char* name : {"earth", "mars"}) {
      AtmosphereParameters p = preset(name);
      TableSet set = tables_for(p, pm, 16, 8);
      Evaluator ev(set);
      const double rb = p.bottom_radius_m, rt = p.top_radius_m;
      const double pi = std::numbers::pi;
      for (double r : {rb - 1e-3, rb, rb + 1.0, rb + 1000.0, rt, rt + 1e-3, 1e9})
        for (double mu : {-1.0, -0.3, -1e-7, 0.0, 1e-7, 0.4, 1.0})
          for (double mu_s : {std::cos(pi / 2 + 0.1 * pi / 180), std::cos(pi / 2 + 18 * pi / 180), 0.5})
            for (double d : {-1.0, 0.0, 1.0, 1e3, 1e5, 1e7}) {
              double nu = in_plane(mu, mu_s);
              for (Eq8Form f : {Eq8Form::paper, Eq8Form::corrected}) {
                auto res = ev.evaluate_ray(r, mu, mu_s, nu, d, f);
                for (int c = 0; c < 3; ++c) {
                  EXPECT_TRUE(std::isfinite(res.transmittance[c]) && res.transmittance[c] >= 0.0f &&
                              res.transmittance[c] <= 1.0f)
                      << name << " r=" << r << " mu=" << mu << " d=" << d;
                  EXPECT_TRUE(std::isfinite(res.rayleigh[c]) && std::isfinite(res.mie[c]));
                  if (f == Eq8Form::corrected) {
                    EXPECT_GE(res.rayleigh[c], -1e-9f) << name << " r=" << r << " mu=" << mu << " d=" << d;
                    EXPECT_GE(res.mie[c], -1e-9f) << name << " r=" << r << " mu=" << mu << " d=" << d;
                  }
                }
              }
            }
    }
  }
}
