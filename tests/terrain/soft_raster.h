#pragma once
// A tiny CPU rasteriser for terrain meshes: depth-buffered, Lambert-shaded with the
// vertex albedo, over a magenta background. Used by the culling test (the CPU half of
// the render test: no magenta inside the planet's silhouette) and the preview tool.
// Vertices go through the same float path the renderer uses: (origin - camera) in
// double, then float offsets.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "orrery/terrain/terrain_lod.h"

namespace orrery::terrain::testing {

struct SoftImage {
  int width = 0, height = 0;
  std::vector<float> rgb;     // linear
  std::vector<float> depth;   // view-space distance along -Z; infinity = background
  bool background(int x, int y) const { return !std::isfinite(depth[static_cast<std::size_t>(y) * width + x]); }
};

inline SoftImage rasterise(const TerrainMesh& mesh, const LodCamera& cam, int width, int height,
                           const glm::dvec3& sun_dir = glm::dvec3(1, 0.3, 0.5), bool wire = false) {
  SoftImage img;
  img.width = width;
  img.height = height;
  img.rgb.assign(static_cast<std::size_t>(width) * height * 3, 0.0f);
  img.depth.assign(static_cast<std::size_t>(width) * height, INFINITY);
  for (std::size_t i = 0; i < img.depth.size(); ++i) img.rgb[3 * i] = 1, img.rgb[3 * i + 2] = 1;  // magenta
  const glm::quat inv = glm::quat(glm::inverse(cam.orientation));
  const double ty = std::tan(cam.fov_y_deg * 3.14159265358979 / 360.0);
  const double sx = height / (2 * ty), sy = sx;
  const glm::vec3 sun = glm::vec3(glm::normalize(sun_dir));
  struct P {
    float x, y, z;
  };
  for (const auto& patch : mesh.patches) {
    glm::vec3 o = glm::vec3(patch.origin_m - cam.position_m);
    std::vector<P> pv(patch.vertex_count);
    for (std::uint32_t v = 0; v < patch.vertex_count; ++v) {
      glm::vec3 c = inv * (o + mesh.vertices[patch.first_vertex + v].position);
      float z = -c.z;
      pv[v] = z > 1e-3f ? P{static_cast<float>(width * 0.5 + c.x / z * sx), static_cast<float>(height * 0.5 - c.y / z * sy), z}
                        : P{0, 0, -1};
    }
    for (std::uint32_t t = 0; t < patch.index_count; t += 3) {
      std::uint32_t ia = mesh.indices[patch.first_index + t], ib = mesh.indices[patch.first_index + t + 1],
                    ic = mesh.indices[patch.first_index + t + 2];
      const P &a = pv[ia], &b = pv[ib], &c = pv[ic];
      if (a.z <= 0 || b.z <= 0 || c.z <= 0) continue;  // crosses the near plane: skip (tests look ahead)
      float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
      if (area >= 0) continue;  // back face (y down: counter-clockwise is negative)
      int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))));
      int x1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
      int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))));
      int y1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
      const TerrainVertex &va = mesh.vertices[patch.first_vertex + ia], &vb = mesh.vertices[patch.first_vertex + ib],
                          &vc = mesh.vertices[patch.first_vertex + ic];
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          float px = x + 0.5f, py = y + 0.5f;
          float w0 = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) / area;
          float w1 = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) / area;
          float w2 = 1 - w0 - w1;
          const float eps = -1e-5f;  // inclusive edges: shared edges leave no gaps
          if (w0 < eps || w1 < eps || w2 < eps) continue;
          float z = 1.0f / (w0 / a.z + w1 / b.z + w2 / c.z);
          std::size_t i = static_cast<std::size_t>(y) * width + x;
          if (z >= img.depth[i]) continue;
          img.depth[i] = z;
          glm::vec3 n = glm::normalize(w0 * va.normal + w1 * vb.normal + w2 * vc.normal);
          glm::vec3 alb = w0 * va.albedo + w1 * vb.albedo + w2 * vc.albedo;
          float water = (mesh.ocean && (w0 * va.elevation_m + w1 * vb.elevation_m + w2 * vc.elevation_m) < 0) ? 1.f : 0.f;
          float lam = std::max(0.0f, glm::dot(n, sun));
          glm::vec3 col = alb * (0.08f + 0.92f * lam) + water * glm::vec3(0.0f, 0.01f, 0.03f);
          if (wire) {  // triangle edges in dark red: distance to an edge = w * |area| / its length
            auto len = [](const P& u, const P& v) { return std::hypot(u.x - v.x, u.y - v.y) + 1e-9f; };
            float d = std::min({w0 * std::abs(area) / len(b, c), w1 * std::abs(area) / len(c, a),
                                w2 * std::abs(area) / len(a, b)});
            if (d < 0.6f) col = glm::vec3(0.5f, 0.0f, 0.0f);
          }
          img.rgb[3 * i] = col.x, img.rgb[3 * i + 1] = col.y, img.rgb[3 * i + 2] = col.z;
        }
    }
  }
  return img;
}

}  // namespace orrery::terrain::testing
