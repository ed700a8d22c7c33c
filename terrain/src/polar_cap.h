#pragma once
// Polar caps: the tiles that touch a pole, replaced by quads without slivers.
//
// A lat/lon tile row that touches a pole squeezes its top (bottom) edge into one point, so
// its cells get thinner towards the pole without bound (aspect ~ 1 / cos(lat)), whatever
// the latitude spacing. The caps change the topology instead: the disc poleward of the
// first tile row is cut into three quads meeting at the pole (120 degrees each), and each
// quad into n x n sub-tiles (n = tiles_x / 6) that are ordinary quadtree tiles.
//
// Quad q, in the azimuthal-equidistant plane around the pole (w = rho (cos phi, sin phi),
// rho the colatitude; the south cap is the north one turned 180 degrees about the x axis,
// so lon -> -lon, lat -> -lat), spans phi in [phi_q, phi_q + 120 deg], phi_q = -180 + 120 q.
// Its local lattice (i, j) in [0, N]^2, N = n 2^L, has
//   west  (i = 0): the spoke at phi_q, from the pole out (j);
//   north (j = 0): the spoke at phi_q + 120, from the pole out (i);
//   south (j = N): the rim, phi_q + 60 i / N (longitude grows with i);
//   east  (i = N): the rim, phi_q + 120 - 60 j / N (longitude falls with j);
// and the interior is the Coons patch of those four curves. The rim's vertices are exactly
// the lattice points of the first tile row's pole-side edge (a sub-tile's rim edge is one
// lat/lon tile edge), so the two meshes share vertices and stitch like any two tiles. The
// handedness (i, j) matches (east, south) of the lat/lon tiles: triangles stay
// counter-clockwise seen from outside.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace orrery::terrain::detail {

struct PolarCaps {
  bool enabled = false;
  int tiles_x = 24, tiles_y = 12, levels = 0;
  int n = 4;            // sub-tiles along a quad side (tiles_x / 6)
  int level_offset = 2; // a sub-tile is ~2^offset times smaller than a lat/lon tile
  double rho0 = 0;      // the rim's colatitude (radians): one tile row
  std::int64_t side = 0;  // N = n 2^L
  // Per quad, the Coons patch's three fixed corners (rho0 e(phi) at the spokes and the
  // middle): the same doubles plane() computed per point, found once (they were half of the
  // trigonometry of a cap vertex, and a cap vertex's trigonometry a third of the first frame
  // over a pole).
  glm::dvec2 corner_w10[3], corner_w01[3], corner_w11[3];

  static constexpr double kPi = 3.14159265358979323846;

  // Whether a layout can have caps: tiles_x divisible by 6 and a lat/lon row left between.
  static bool possible(int tiles_x, int tiles_y) { return tiles_x % 6 == 0 && tiles_y >= 3; }

  void setup(int tx, int ty, int L) {
    enabled = possible(tx, ty);
    tiles_x = tx;
    tiles_y = ty;
    levels = L;
    n = tx / 6;
    level_offset = static_cast<int>(std::lround(std::log2(static_cast<double>(n))));
    rho0 = kPi / ty;
    side = static_cast<std::int64_t>(n) << L;
    for (int q = 0; q < 3; ++q) {
      const double p = phi_q(q), a120 = 2.0 * kPi / 3.0, a60 = kPi / 3.0;
      corner_w10[q] = rho0 * e(p);
      corner_w01[q] = rho0 * e(p + a120);
      corner_w11[q] = rho0 * e(p + a60);
    }
  }

  static glm::dvec2 e(double phi) { return {std::cos(phi), std::sin(phi)}; }
  double phi_q(int q) const { return -kPi + q * (2.0 * kPi / 3.0); }

  // Plane point of quad q at s = j / N (along the spoke phi_q) and t = i / N.
  glm::dvec2 plane(int q, double s, double t) const {
    const double p = phi_q(q), a120 = 2.0 * kPi / 3.0, a60 = kPi / 3.0;
    const glm::dvec2 &w10 = corner_w10[q], &w01 = corner_w01[q], &w11 = corner_w11[q];
    const glm::dvec2 bt0 = s * w10, bs0 = t * w01;
    const glm::dvec2 bt1 = rho0 * e(p + a120 - a60 * s), bs1 = rho0 * e(p + a60 * t);
    return (1 - t) * bt0 + t * bt1 + (1 - s) * bs0 + s * bs1 - (s * (1 - t) * w10 + (1 - s) * t * w01 + s * t * w11);
  }
  // Unit direction (planet frame, +Z north) of a plane point of cap c (0 north, 1 south).
  static glm::dvec3 dir_of_plane(int c, const glm::dvec2& w) {
    double rho = glm::length(w);
    double k = rho > 1e-15 ? std::sin(rho) / rho : 1.0;
    glm::dvec3 d(k * w.x, k * w.y, std::cos(rho));
    return c == 0 ? d : glm::dvec3(d.x, -d.y, -d.z);
  }
  glm::dvec3 dir(int c, int q, double i, double j) const {
    return dir_of_plane(c, plane(q, j / static_cast<double>(side), i / static_cast<double>(side)));
  }

  // Canonical name of a cap lattice point: rim points become lat/lon lattice points
  // (gi, gj); a west-spoke point becomes its neighbour quad's north-spoke point; the pole
  // is quad 0's (0, 0).
  struct Point {
    bool lattice = false;
    std::int64_t gi = 0, gj = 0;  // when lattice
    int c = 0, q = 0;
    std::int64_t i = 0, j = 0;    // when not
  };
  Point canonical(int c, int q, std::int64_t i, std::int64_t j) const {
    Point p;
    const std::int64_t tile = std::int64_t(1) << levels;
    const std::int64_t nx = static_cast<std::int64_t>(tiles_x) << levels;
    const std::int64_t t3 = tiles_x / 3;  // lat/lon tiles a quad spans
    if (j == side || i == side) {
      std::int64_t gi = j == side ? q * t3 * tile + i : (q * t3 + t3) * tile - j;
      gi = ((gi % nx) + nx) % nx;
      p.lattice = true;
      if (c == 0) {
        p.gi = gi;
        p.gj = tile;
      } else {  // lon -> -lon
        p.gi = (nx - gi) % nx;
        p.gj = (static_cast<std::int64_t>(tiles_y) << levels) - tile;
      }
      return p;
    }
    p.c = c;
    if (i == 0 && j == 0) return p;  // the pole
    if (i == 0) {
      p.q = (q + 2) % 3;
      p.i = j;
      p.j = 0;
      return p;
    }
    p.q = q;
    p.i = i;
    p.j = j;
    return p;
  }
  // Key of a non-lattice cap point (bit 63 set; lattice keys stay below 2^62).
  static std::uint64_t key(const Point& p) {
    return (std::uint64_t(1) << 63) | (static_cast<std::uint64_t>(p.c) << 60) | (static_cast<std::uint64_t>(p.q) << 56) |
           (static_cast<std::uint64_t>(p.j) << 28) | static_cast<std::uint64_t>(p.i);
  }

  // The cap point (quad, i / N, j / N) of a direction poleward of the rim (Newton on the
  // Coons patch); false if the direction is not in cap c.
  bool locate(int c, const glm::dvec3& d_in, int& q, double& t_out, double& s_out) const {
    glm::dvec3 d = c == 0 ? d_in : glm::dvec3(d_in.x, -d_in.y, -d_in.z);
    double rho = std::acos(std::clamp(d.z, -1.0, 1.0));
    if (rho > rho0 * (1 + 1e-12)) return false;
    double phi = std::atan2(d.y, d.x);
    glm::dvec2 target = rho * e(phi);
    q = std::clamp(static_cast<int>(std::floor((phi + kPi) / (2.0 * kPi / 3.0))), 0, 2);
    double s = 0.5, t = 0.5;
    for (int it = 0; it < 40; ++it) {
      glm::dvec2 w = plane(q, s, t), r = w - target;
      if (glm::length(r) < 1e-14) break;
      const double h = 1e-7;
      glm::dvec2 ws = (plane(q, s + h, t) - w) / h, wt = (plane(q, s, t + h) - w) / h;
      double det = ws.x * wt.y - ws.y * wt.x;
      if (std::abs(det) < 1e-30) break;
      double ds = (r.x * wt.y - r.y * wt.x) / det, dt = (ws.x * r.y - ws.y * r.x) / det;
      s = std::clamp(s - ds, -0.1, 1.1);
      t = std::clamp(t - dt, -0.1, 1.1);
    }
    s_out = std::clamp(s, 0.0, 1.0);
    t_out = std::clamp(t, 0.0, 1.0);
    return true;
  }
};

}  // namespace orrery::terrain::detail
