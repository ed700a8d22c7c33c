#pragma once
// The per-frame terrain mesh the renderer draws (no GL types here).
//
// Layout: one vertex array and one index array for the whole frame; `patches` are ranges
// of both. Each patch has a double-precision origin in the planet-centred frame (+Z north
// pole, +X lat 0 / lon 0, +Y lat 0 / lon 90 E, metres); its vertex positions are floats
// relative to that origin, and its indices are 32-bit and relative to first_vertex.
//
// Drawing a patch: upload `vertices` and `indices` once per mesh revision, then per patch
//   uniform vec3 u_origin_rel = vec3(patch.origin_m - camera_position_m)  // double on CPU
//   gl_Position = view_proj_rotation_only * vec4(u_origin_rel + position, 1)
//   glDrawElementsBaseVertex(GL_TRIANGLES, index_count, GL_UNSIGNED_INT,
//                            first_index * 4, first_vertex)
// so the camera is subtracted in double and the GPU never sees a planet-sized float
// (issue 5 "Precision"). Triangles are counter-clockwise seen from outside the planet.
//
// Geomorphing (Röttger 1998, PAPER.md section 4) is applied on the CPU: `position` and
// `normal` are already blended by the vertex's morph factor (driven by f), so the
// vertex shader does nothing special; `morph` is kept for debug views.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace orrery::terrain {

struct TerrainVertex {
  glm::vec3 position;   // metres, relative to the patch origin, geomorphed
  glm::vec3 normal;     // unit, planet frame, geomorphed
  glm::vec2 uv;         // equirectangular: u = (lon + 180) / 360, v = (90 - lat) / 180
  glm::vec3 albedo;     // linear RGB (sRGB-decoded), sampled at the vertex
  float elevation_m;    // raw height above the datum: < 0 with `ocean` means water
  float morph;          // 1 = at its own height, 0 = on the coarser level's surface
};
static_assert(sizeof(TerrainVertex) == 52);  // 13 floats, tightly packed

struct TerrainPatch {
  glm::dvec3 origin_m{0.0};
  std::uint32_t first_vertex = 0, vertex_count = 0;
  std::uint32_t first_index = 0, index_count = 0;
  int tile = 0, level = 0;  // the quadtree node it was cut at
};

struct TerrainMesh {
  std::vector<TerrainVertex> vertices;
  std::vector<std::uint32_t> indices;
  std::vector<TerrainPatch> patches;
  // Per vertex: its lattice identity (equal ids are the same point, shared between
  // patches and tiles); for tests and tools, the renderer can ignore it.
  std::vector<std::uint64_t> vertex_ids;
  std::uint64_t revision = 0;      // bumped whenever the content changes
  bool sphere_mode = false;        // far away: tessellated sphere, refinement off
  bool ocean = false;              // Earth: elevation < 0 is drawn as water at sea level
  double radius_m = 0.0;
  std::uint64_t triangles() const { return indices.size() / 3; }
  void clear() {
    vertices.clear();
    vertex_ids.clear();
    indices.clear();
    patches.clear();
  }
};

}  // namespace orrery::terrain
