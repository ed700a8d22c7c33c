#include "orrery/terrain/terrain_draw_list.h"

#include "morph_cpu.h"

namespace orrery::terrain {

std::vector<std::uint32_t> fan_indices(int variant) {
  // Ring NE, mN, NW, mW, SW, mS, SE, mE (counter-clockwise seen from outside), as fan slots.
  const std::uint32_t NW = glsl::kTerrainFirstCorner, NE = NW + 1, SE = NW + 2, SW = NW + 3;
  const std::uint32_t mN = glsl::kTerrainFirstEdge, mE = mN + 1, mS = mN + 2, mW = mN + 3;
  std::vector<std::uint32_t> ring;
  ring.push_back(NE);
  if (variant & 1) ring.push_back(mN);
  ring.push_back(NW);
  if (variant & 8) ring.push_back(mW);
  ring.push_back(SW);
  if (variant & 4) ring.push_back(mS);
  ring.push_back(SE);
  if (variant & 2) ring.push_back(mE);
  std::vector<std::uint32_t> idx;
  for (std::size_t i = 0; i < ring.size(); ++i)
    idx.insert(idx.end(), {static_cast<std::uint32_t>(glsl::kTerrainCentre), ring[i], ring[(i + 1) % ring.size()]});
  return idx;
}

void expand_draw_list(const TerrainDrawList& list, TerrainMesh& out) {
  out.clear();
  out.sphere_mode = list.sphere_mode;
  out.ocean = list.ocean;
  out.radius_m = list.radius_m;
  out.revision = list.revision;
  if (list.sphere_mode) {
    out = list.sphere;
    out.revision = list.revision;
    return;
  }
  for (int variant = 0; variant < 16; ++variant) {
    const std::vector<std::uint32_t> fan = fan_indices(variant);
    bool used[kFanSlots] = {};
    for (std::uint32_t s : fan) used[s] = true;
    for (std::uint32_t n = 0; n < list.variant_count(variant); ++n) {
      const TerrainInstance& in = list.instance(variant, n);
      const auto slot = static_cast<std::uint32_t>(in.origin_rel.w);
      const TerrainBlock& b = list.blocks[slot];
      TerrainPatch p;
      p.origin_m = list.block_origins_m[slot];
      p.first_vertex = static_cast<std::uint32_t>(out.vertices.size());
      p.first_index = static_cast<std::uint32_t>(out.indices.size());
      std::uint32_t local[kFanSlots] = {};
      for (int s = 0; s < kFanSlots; ++s) {
        if (!used[s]) continue;
        const TerrainBlockVertex& v = b.v[s];
        glm::vec3 pos, normal;
        float morph = 1.0f;
        const glm::vec3 fine = glm::vec3(v.position_elevation), fine_n = glm::vec3(v.normal_u);
        if (s == glsl::kTerrainCentre) {
          morph = in.centre_coarse.w;
          pos = glsl::terrain_morph_position(glm::vec3(in.centre_coarse), fine, morph);
          normal = glsl::terrain_morph_normal(glm::vec3(in.centre_coarse_normal), fine_n, morph);
        } else if (s < glsl::kTerrainFirstEdge) {
          const int c = s - glsl::kTerrainFirstCorner;
          pos = glm::vec3(in.corner[c]);
          normal = glm::vec3(in.corner_normal[c]);
          morph = in.corner[c].w;
        } else {
          const int d = s - glsl::kTerrainFirstEdge;
          const int a = glsl::terrain_edge_corner_a(d), c = glsl::terrain_edge_corner_b(d);
          morph = in.edge_morph[d];
          pos = glsl::terrain_morph_position(0.5f * (glm::vec3(in.corner[a]) + glm::vec3(in.corner[c])), fine, morph);
          normal = glsl::terrain_morph_normal(
              0.5f * (glm::vec3(in.corner_normal[a]) + glm::vec3(in.corner_normal[c])), fine_n, morph);
        }
        TerrainVertex tv;
        tv.position = pos;
        tv.normal = normal;
        tv.uv = glm::vec2(v.normal_u.w, v.albedo_v.w);
        tv.albedo = glm::vec3(v.albedo_v);
        tv.elevation_m = v.position_elevation.w;
        tv.morph = morph;
        local[s] = static_cast<std::uint32_t>(out.vertices.size()) - p.first_vertex;
        out.vertices.push_back(tv);
        out.vertex_ids.push_back(list.block_ids[slot][s]);
      }
      for (std::size_t t = 0; t < fan.size(); t += 3) {
        // Triangles collapsed at a pole (two ring vertices the same point) are skipped,
        // as in the CPU mesh; the GPU draws them with zero area.
        const auto& ids = list.block_ids[slot];
        if (ids[fan[t + 1]] == ids[fan[t + 2]]) continue;
        out.indices.insert(out.indices.end(), {local[fan[t]], local[fan[t + 1]], local[fan[t + 2]]});
      }
      p.vertex_count = static_cast<std::uint32_t>(out.vertices.size()) - p.first_vertex;
      p.index_count = static_cast<std::uint32_t>(out.indices.size()) - p.first_index;
      out.patches.push_back(p);
    }
  }
}

}  // namespace orrery::terrain
