#pragma once
// The exact single-scattering reference (double precision). Everything the tables,
// the evaluator and the renderer claim about accuracy is measured against this.
//
// Geometry (Bruneton's four parameters, flaw A): viewer radius r, mu = cos view zenith,
// mu_s = cos sun zenith at the viewer, nu = cos view-sun angle. At distance t along the
// ray: r_t = sqrt(r^2 + 2 r mu t + t^2), mu_s_t = (r mu_s + t nu) / r_t.
//
// Integration: the ray is split at the ground, the atmosphere's boundary, the absorber's
// kinks and where it enters or leaves the planet's shadow (cylinder for a point sun,
// umbra and penumbra cones for a disc; all found analytically), then each piece is
// integrated with adaptive Gauss-Kronrod (7/15) whose |K15 - G7| error estimate is held
// below rel_tol of the ray's total, per channel.
#include <cmath>
#include <limits>

#include "orrery/atmosphere/parameters.h"

namespace orrery::atmosphere {

// Named guards (STYLE.md): keep cosines and radii in their domains.
inline double clamp_cosine(double mu) { return mu < -1.0 ? -1.0 : (mu > 1.0 ? 1.0 : mu); }
inline double safe_sqrt(double a) { return a > 0.0 ? std::sqrt(a) : 0.0; }

// Normalised per steradian (PAPER.md section 1).
double rayleigh_phase(double nu);
double mie_phase(double g, double nu);  // Cornette-Shanks

// Are (mu, mu_s, nu) the cosines of three directions that exist together? With slack for
// rows on the boundary: (nu - mu mu_s)^2 <= (1 - mu^2)(1 - mu_s^2) + slack.
bool realisable(double mu, double mu_s, double nu, double slack = 1e-9);

inline constexpr double kWholeRay = std::numeric_limits<double>::infinity();

struct ReferenceOptions {
  double rel_tol = 1e-8;  // per channel, relative to the ray's total
  int max_depth = 36;     // bisections per piece
};

struct ReferenceResult {
  Rgb transmittance{1.0};  // viewer to the segment's end
  Rgb rayleigh{0.0};       // radiance per unit sun irradiance (1/sr), phase applied
  Rgb mie{0.0};
  long evaluations = 0;    // integrand evaluations (cost, for benchmarks)
};

class ReferenceIntegrator {
 public:
  explicit ReferenceIntegrator(const AtmosphereParameters& params, ReferenceOptions options = {});

  // Transmittance and single scattering along the ray (r, mu) from the viewer for d_m
  // metres (kWholeRay: to the ground or out of the atmosphere). r below the bottom radius
  // is evaluated at the bottom; a viewer outside is moved to where its ray enters.
  // (mu, mu_s, nu) must be realisable; nu is clamped into the realisable range.
  ReferenceResult evaluate(double r_m, double mu, double mu_s, double nu,
                           double d_m = kWholeRay) const;

  // Optical depth from radius r along direction mu over [0, d_m] (inside the atmosphere).
  Rgb optical_depth(double r_m, double mu, double d_m) const;
  // Transmittance from r along mu to the top, ignoring the ground (the 2D table's content).
  Rgb transmittance_to_top(double r_m, double mu) const;
  // Transmittance of sunlight reaching radius r with sun zenith cosine mu_s: 0 in the
  // shadow, the visible fraction of the disc times the transmittance along the lowest
  // visible ray in the penumbra.
  Rgb transmittance_to_sun(double r_m, double mu_s) const;
  // Fraction of the sun's disc above the horizon at r (1 or 0 for a point sun). The limb
  // is treated as straight across the disc (the disc is <= 0.1 rad).
  double sun_visible_fraction(double r_m, double mu_s) const;

  Rgb extinction_at(double r_m) const;  // 1/m
  double rayleigh_density(double r_m) const;
  double mie_density(double r_m) const;
  double absorption_density(double r_m) const;

  const AtmosphereParameters& params() const { return p_; }
  const ReferenceOptions& options() const { return opt_; }

 private:
  AtmosphereParameters p_;
  ReferenceOptions opt_;
};

// Ray geometry shared by the reference and the tables (double precision).
bool ray_hits_ground(double bottom_radius_m, double r_m, double mu);
double distance_to_top(double top_radius_m, double r_m, double mu);
double distance_to_ground(double bottom_radius_m, double r_m, double mu);

}  // namespace orrery::atmosphere
