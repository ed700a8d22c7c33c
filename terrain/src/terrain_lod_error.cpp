// Error metrics: a tile's node errors (own and propagated) and displayed height bounds,
// the measured error of virtual nodes, and node geometry (bounding sphere, edge length).
#include "terrain_lod_impl.h"

namespace orrery::terrain {

void TerrainLod::Impl::build_tile(Tile& t) const {
  if (t.built) return;
  const int L = self.levels_, a = t.a, n = (1 << a) + 1;
  const HeightField& hf = *self.height_;
  const std::int64_t step = std::int64_t(1) << (L - a);
  const std::int64_t gi0 = static_cast<std::int64_t>(t.tx) << L, gj0 = static_cast<std::int64_t>(t.ty) << L;
  t.h.resize(static_cast<std::size_t>(n) * n);
  std::vector<glm::dvec3> p(t.h.size());
  if (t.cap < 0) {
    std::vector<double> clat(n), slat(n), clon(n), slon(n);
    for (int j = 0; j < n; ++j) {
      double la = lat_of(gj0 + j * step);
      clat[j] = std::cos(la);
      slat[j] = std::sin(la);
    }
    for (int i = 0; i < n; ++i) {
      double lo = lon_of(gi0 + i * step);
      clon[i] = std::cos(lo);
      slon[i] = std::sin(lo);
    }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        float h = static_cast<float>(hf.height_at_lattice(gi0 + i * step, gj0 + j * step, L));
        t.h[static_cast<std::size_t>(j) * n + i] = h;
        double r = R + hf.display_m(h);
        p[static_cast<std::size_t>(j) * n + i] = glm::dvec3(clat[j] * clon[i], clat[j] * slon[i], slat[j]) * r;
      }
  } else {
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        VId v = vid(t, i * step, j * step);
        float h = static_cast<float>(compute_height(v));
        t.h[static_cast<std::size_t>(j) * n + i] = h;
        p[static_cast<std::size_t>(j) * n + i] = vdir(v) * (R + hf.display_m(h));
      }
  }
  auto P = [&](int i, int j) -> const glm::dvec3& { return p[static_cast<std::size_t>(j) * n + i]; };
  t.nodes.assign(Tile::offset(a), NodeData{});
  std::vector<float> own5(Tile::offset(a));
  const double fac = lod_factor();
  std::vector<float> rug_tmp(std::size_t(1) << (2 * (a - 1)), 1.0f);
  for (int k = a - 1; k >= 0; --k) {
    int cells = 1 << k, s = 1 << (a - k), hs = s / 2;
    for (int iy = 0; iy < cells; ++iy)
      for (int ix = 0; ix < cells; ++ix) {
        int i0 = ix * s, j0 = iy * s;
        const bool npole = t.cap < 0 && t.ty == 0 && j0 == 0;
        const bool spole = t.cap < 0 && t.ty == self.layout_.tiles_y - 1 && j0 + s == n - 1;
        double e = own_deviation([&](int i, int j) -> const glm::dvec3& { return P(i0 + i * hs, j0 + j * hs); },
                                 npole, spole);
        std::size_t idx = Tile::offset(k) + static_cast<std::size_t>(iy) * cells + ix;
        own5[idx] = static_cast<float>(e);
        NodeData& nd = t.nodes[idx];
        if (k == a - 1) {
          float lo = 1e30f, hi = -1e30f;
          for (int j = j0; j <= j0 + s; ++j)
            for (int i = i0; i <= i0 + s; ++i) {
              float v = t.h[static_cast<std::size_t>(j) * n + i];  // raw; displayed below
              lo = std::min(lo, v);
              hi = std::max(hi, v);
            }
          // All virtual octaves, plus a tenth of the relief for the bicubic's overshoot.
          float b = static_cast<float>(hf.detail_bound_m(a + t.size_off) + 0.1 * (hi - lo));
          // Displayed bounds; over open sea (even with all detail) both are 0: flat.
          nd.hmin = static_cast<float>(hf.display_m(lo - b));
          nd.hmax = static_cast<float>(hf.display_m(hi + b));
          double ds = node_detail_scale(t, j0 * step, static_cast<std::int64_t>(s) * step);
          // Ruggedness bound: twice the leaf's mean slope (relief over size), clamped.
          float rug = static_cast<float>(std::clamp(2.0 * (hi - lo) / hf.node_size_m(a - 1 + t.size_off) / HeightField::kRuggedSlope,
                                                    HeightField::kRuggedMin, HeightField::kRuggedMax));
          rug_tmp[static_cast<std::size_t>(iy) * cells + ix] = rug;
          double own = std::max(e, vown(t, a, static_cast<float>(e), nd.hmax, ds, rug));
          nd.own = static_cast<float>(own);
          nd.eps = static_cast<float>(std::max(own, fac * vown(t, a + 1, static_cast<float>(e), nd.hmax, ds, rug)));
        } else {
          // Own error: this node's centre and edge midpoints (absent or still morphing
          // while it is a leaf) and its children's (what splitting it would add).
          float own = static_cast<float>(e), eps = 0, lo = 1e30f, hi = -1e30f;
          for (int c = 0; c < 4; ++c) {
            std::size_t ci2 = Tile::offset(k + 1) + static_cast<std::size_t>(2 * iy + (c >> 1)) * (2 * cells) + 2 * ix + (c & 1);
            own = std::max(own, own5[ci2]);
            eps = std::max(eps, t.nodes[ci2].eps);
            lo = std::min(lo, t.nodes[ci2].hmin);
            hi = std::max(hi, t.nodes[ci2].hmax);
          }
          nd.own = own;
          nd.eps = static_cast<float>(std::max<double>(own, fac * eps));
          nd.hmin = lo;
          nd.hmax = hi;
        }
      }
  }
  t.leaf_own5.assign(own5.begin() + static_cast<std::ptrdiff_t>(Tile::offset(a - 1)), own5.end());
  t.leaf_rug = std::move(rug_tmp);
  t.built = true;
}

double TerrainLod::Impl::vown(const Tile& t, int kk, float e5, float hmax_display, double detail_scale, float rug) const {
  if (kk >= self.levels_) return 0.0;  // no vertices below the deepest level
  const HeightField& hf = *self.height_;
  if (hf.ocean() && hmax_display <= 0.0f) return 0.0;  // flat sea
  // Bicubic between grid samples bends by up to ~half the leaf's deviation at the first
  // virtual level, then falls by 4 per level (quadratic).
  return amp[std::min(kk + t.size_off, 33)] * detail_scale * rug + e5 * quarter_pow[kk - t.a];
}

double TerrainLod::Impl::node_detail_scale(const Tile& t, std::int64_t lj0, std::int64_t s) const {
  if (t.cap >= 0) return cap_detail_scale;
  const std::int64_t gj0 = (static_cast<std::int64_t>(t.ty) << self.levels_) + lj0;
  // Tiles wholly within 60 degrees of the equator have full detail: no trigonometry.
  if (std::abs(lat_of(gj0)) <= kPi / 3 + 1e-12 && std::abs(lat_of(gj0 + s)) <= kPi / 3 + 1e-12) return 1.0;
  double la = std::abs(lat_of(gj0)), lb = std::abs(lat_of(gj0 + s));
  double eq = (lat_of(gj0) > 0) != (lat_of(gj0 + s) > 0) ? 0.0 : std::min(la, lb);
  return HeightField::detail_scale(eq * 180.0 / kPi);
}

TerrainLod::Impl::NodeData TerrainLod::Impl::node_data(int tile, int k, std::int64_t ix, std::int64_t iy) {
  Tile& t = tiles[tile];
  build_tile(t);
  if (k < t.a - 1) return t.nodes[Tile::offset(k) + static_cast<std::size_t>(iy) * (std::size_t(1) << k) + ix];
  if (k == t.a - 1) {  // a data leaf: its children's vertices lie below the grid
    NodeData nd = t.nodes[Tile::offset(k) + static_cast<std::size_t>(iy) * (std::size_t(1) << k) + ix];
    float own = measured_own(tile, k, ix, iy);
    nd.own = std::max(nd.own, own);
    nd.eps = std::max(nd.eps, own);
    return nd;
  }
  int sh = k - t.a + 1;
  std::int64_t ax = ix >> sh, ay = iy >> sh;
  std::size_t li = static_cast<std::size_t>(ay) * (std::size_t(1) << (t.a - 1)) + ax;
  NodeData nd = t.nodes[Tile::offset(t.a - 1) + li];
  float e5 = t.leaf_own5[li];
  NodeData out = nd;
  // Height bounds: the exact displayed height of the node's centre vertex (cached; it
  // is drawn anyway when the node is visible) plus the steepest slope the data and the
  // detail octaves down to this level can have across the node, plus all finer octaves.
  // (The grid alone would need every virtual octave as margin: ~400 m on Mars.)
  {
    const int L = self.levels_;
    const HeightField& hf = *self.height_;
    std::int64_t s = std::int64_t(1) << (L - k);
    double hc = raw_height(vid(t, ix * s + s / 2, iy * s + s / 2));
    const int off = t.size_off;
    double dem_slope = 2.0 * (nd.hmax - nd.hmin) / hf.node_size_m(t.a - 1 + off);
    double detail_slope = 2.5 * hf.detail_roughness() * t.leaf_rug[li] * (k - t.a + 1);
    double half = 0.75 * hf.node_size_m(k + off) * (dem_slope + detail_slope) + bound[std::min(k + 1 + off, 33)];
    out.hmin = static_cast<float>(hf.display_m(hc - half));
    out.hmax = static_cast<float>(hf.display_m(hc + half));
  }
  std::int64_t sk = std::int64_t(1) << (self.levels_ - k);
  double ds = node_detail_scale(t, iy * sk, sk);
  float rug = t.leaf_rug[li];
  // Own error measured on the true surface one level down; below that, the estimate.
  out.own = measured_own(tile, k, ix, iy);
  out.eps = static_cast<float>(std::max<double>(out.own, lod_factor() * vown(t, k + 1, e5, nd.hmax, ds, rug)));
  return out;
}

float TerrainLod::Impl::measured_own(int tile, int k, std::int64_t ix, std::int64_t iy) {
  const int L = self.levels_;
  if (k + 2 > L) return 0.0f;
  const Tile& t = tiles[tile];
  const std::int64_t s = std::int64_t(1) << (L - k), q = s / 4;
  glm::dvec3 p[5][5];
  const HeightField& hf = *self.height_;
  if (t.cap < 0) {
    const std::int64_t gi0 = (static_cast<std::int64_t>(t.tx) << L) + ix * s;
    const std::int64_t gj0 = (static_cast<std::int64_t>(t.ty) << L) + iy * s;
    // The first row's and column's angles, then steps by angle addition (two sincos
    // instead of ten; the stencil only measures errors, 1e-16 relative is plenty).
    double clat[5], slat[5], clon[5], slon[5];
    const double dla = -static_cast<double>(q) * step_lat_rad, dlo = static_cast<double>(q) * step_lon_rad;
    const double cdla = std::cos(dla), sdla = std::sin(dla), cdlo = std::cos(dlo), sdlo = std::sin(dlo);
    clat[0] = std::cos(lat_of(gj0)), slat[0] = std::sin(lat_of(gj0));
    clon[0] = std::cos(lon_of(gi0)), slon[0] = std::sin(lon_of(gi0));
    for (int j = 1; j < 5; ++j) {
      clat[j] = clat[j - 1] * cdla - slat[j - 1] * sdla, slat[j] = slat[j - 1] * cdla + clat[j - 1] * sdla;
      clon[j] = clon[j - 1] * cdlo - slon[j - 1] * sdlo, slon[j] = slon[j - 1] * cdlo + clon[j - 1] * sdlo;
    }
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) prefetch_height(gi0 + i * q, gj0 + j * q);
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) {
        double r = R + hf.display_m(raw_height(gi0 + i * q, gj0 + j * q));
        p[j][i] = glm::dvec3(clat[j] * clon[i], clat[j] * slon[i], slat[j]) * r;
      }
  } else {
    VId v[5][5];
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) {
        v[j][i] = vid(t, ix * s + i * q, iy * s + j * q);
        prefetch_height(v[j][i]);
      }
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) p[j][i] = vdir(v[j][i]) * (R + hf.display_m(raw_height(v[j][i])));
  }
  const std::int64_t cells = std::int64_t(1) << k;
  const bool npole = t.cap < 0 && t.ty == 0 && iy == 0;
  const bool spole = t.cap < 0 && t.ty == self.layout_.tiles_y - 1 && iy == cells - 1;
  double e = own_deviation([&](int i, int j) -> const glm::dvec3& { return p[2 * j][2 * i]; }, npole, spole);
  for (int c = 0; c < 4; ++c) {
    int ci = 2 * (c & 1), cj = 2 * (c >> 1);
    e = std::max(e, own_deviation([&](int i, int j) -> const glm::dvec3& { return p[cj + j][ci + i]; },
                                  npole && cj == 0, spole && cj == 2));
  }
  return static_cast<float>(e);
}

TerrainLod::Impl::NodeGeom TerrainLod::Impl::geom(int tile, int k, std::int64_t ix, std::int64_t iy, const NodeData& nd) const {
  const Tile& t = tiles[tile];
  const int L = self.levels_;
  std::int64_t s = std::int64_t(1) << (L - k);
  if (t.cap >= 0) {  // cap tiles: from the node's corner and edge-midpoint directions
    glm::dvec3 d[9];
    for (int c = 0; c < 9; ++c) d[c] = vdir(vid(t, ix * s + (c % 3) * s / 2, iy * s + (c / 3) * s / 2));
    const glm::dvec3 u = d[4];
    double theta = 0;
    for (int c = 0; c < 9; ++c) theta = std::max(theta, std::acos(std::clamp(glm::dot(d[c], u), -1.0, 1.0)));
    NodeGeom g;
    g.centre = u * (R + 0.5 * (nd.hmin + nd.hmax));
    g.radius = (R + nd.hmax) * theta * 1.02 + 0.5 * (nd.hmax - nd.hmin) + 1e-3;
    g.d = R * std::sqrt(glm::length(glm::cross(d[2] - d[0], d[6] - d[0])));
    g.l = std::max(glm::length(eye - g.centre) - g.radius, 1e-3);
    return g;
  }
  std::int64_t gi = (static_cast<std::int64_t>(t.tx) << L) + ix * s + s / 2;
  std::int64_t gj = (static_cast<std::int64_t>(t.ty) << L) + iy * s + s / 2;
  double lat = lat_of(gj), lon = lon_of(gi);
  double half = 0.5 * static_cast<double>(s) * step_lat_rad;
  double clat = std::cos(lat), slat = std::sin(lat);
  // cos of the equator-most latitude, |lat| - half, by angle subtraction (no more trig).
  double cos_eq = std::abs(lat) <= half ? 1.0 : clat * cos_half[k] + std::abs(slat) * sin_half[k];
  double dlon = static_cast<double>(s) * step_lon_rad;
  glm::dvec3 u(clat * std::cos(lon), clat * std::sin(lon), slat);
  NodeGeom g;
  double hmid = 0.5 * (nd.hmin + nd.hmax);
  g.centre = u * (R + hmid);
  double theta = 0.505 * std::sqrt(4 * half * half + dlon * dlon * cos_eq * cos_eq);
  g.radius = (R + nd.hmax) * theta + 0.5 * (nd.hmax - nd.hmin) + 1e-3;
  // Edge length: the square root of the node's area, so the thin wedges that meet at a
  // pole count as the small blocks they are instead of refining 24 x 2^k of them.
  g.d = R * std::sqrt(2 * half * std::min(2 * half, dlon * std::max(clat, 1e-6)));
  g.l = std::max(glm::length(eye - g.centre) - g.radius, 1e-3);
  return g;
}

}  // namespace orrery::terrain
