#include "terrain_mesh_gpu.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace orrery::render {

void TerrainMeshGpu::init() { vao_ = gl::make_vertex_array(); }

bool TerrainMeshGpu::sync(const terrain::TerrainMesh& mesh) {
  if (mesh.revision == revision_ && vbo_) return false;
  using V = terrain::TerrainVertex;
  vbo_ = gl::make_buffer();
  ibo_ = gl::make_buffer();
  glNamedBufferStorage(vbo_.id(), static_cast<GLsizeiptr>(std::max<std::size_t>(1, mesh.vertices.size()) * sizeof(V)),
                       mesh.vertices.empty() ? nullptr : mesh.vertices.data(), 0);
  glNamedBufferStorage(ibo_.id(),
                       static_cast<GLsizeiptr>(std::max<std::size_t>(1, mesh.indices.size()) * sizeof(std::uint32_t)),
                       mesh.indices.empty() ? nullptr : mesh.indices.data(), 0);
  glVertexArrayVertexBuffer(vao_.id(), 0, vbo_.id(), 0, sizeof(V));
  glVertexArrayElementBuffer(vao_.id(), ibo_.id());
  struct Attr {
    GLuint index;
    GLint size;
    GLuint offset;
  };
  const Attr attrs[] = {{0, 3, offsetof(V, position)}, {1, 3, offsetof(V, normal)}, {2, 2, offsetof(V, uv)},
                        {3, 3, offsetof(V, albedo)},   {4, 1, offsetof(V, elevation_m)}};
  for (const Attr& a : attrs) {
    glEnableVertexArrayAttrib(vao_.id(), a.index);
    glVertexArrayAttribFormat(vao_.id(), a.index, a.size, GL_FLOAT, GL_FALSE, a.offset);
    glVertexArrayAttribBinding(vao_.id(), a.index, 0);
  }
  revision_ = mesh.revision;
  return true;
}

std::uint64_t TerrainMeshGpu::draw(const terrain::TerrainMesh& mesh, GLint origin_uniform,
                                   const glm::dvec3& camera_rel_planet) const {
  glBindVertexArray(vao_.id());
  std::uint64_t calls = 0;
  for (const auto& p : mesh.patches) {
    if (p.index_count == 0) continue;
    glm::dvec3 rel = p.origin_m - camera_rel_planet;  // double: camera subtracted exactly
    glUniform3f(origin_uniform, float(rel.x), float(rel.y), float(rel.z));
    glDrawElementsBaseVertex(GL_TRIANGLES, static_cast<GLsizei>(p.index_count), GL_UNSIGNED_INT,
                             reinterpret_cast<const void*>(static_cast<std::uintptr_t>(p.first_index) * 4),
                             static_cast<GLint>(p.first_vertex));
    ++calls;
  }
  return calls;
}

}  // namespace orrery::render
