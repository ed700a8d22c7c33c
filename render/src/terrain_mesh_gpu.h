#pragma once
// GPU copy of the terrain system's per-frame mesh (terrain/terrain_mesh.h). Uploaded once
// per mesh revision; drawn patch by patch with the patch origin made camera-relative in
// double.
#include <cstdint>

#include <glm/vec3.hpp>

#include "gl_util.h"
#include "orrery/terrain/terrain_mesh.h"

namespace orrery::render {

class TerrainMeshGpu {
 public:
  void init();
  // Uploads when mesh.revision differs from the last upload; returns true if it did.
  bool sync(const terrain::TerrainMesh& mesh);
  // Draws every patch; returns the number of draw calls.
  std::uint64_t draw(const terrain::TerrainMesh& mesh, GLint origin_uniform, const glm::dvec3& camera_rel_planet) const;

 private:
  gl::VertexArray vao_;
  gl::Buffer vbo_, ibo_;
  std::uint64_t revision_ = UINT64_MAX;
};

}  // namespace orrery::render
