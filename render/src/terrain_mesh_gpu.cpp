#include "terrain_mesh_gpu.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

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

void TerrainDrawListGpu::init() {
  vao_ = gl::make_vertex_array();
  std::vector<std::uint32_t> all;
  for (int v = 0; v < 16; ++v) {
    fan_first_[v] = static_cast<std::uint32_t>(all.size());
    const std::vector<std::uint32_t> f = terrain::fan_indices(v);
    all.insert(all.end(), f.begin(), f.end());
  }
  fan_first_[16] = static_cast<std::uint32_t>(all.size());
  fan_ibo_ = gl::make_buffer();
  glNamedBufferStorage(fan_ibo_.id(), static_cast<GLsizeiptr>(all.size() * sizeof(std::uint32_t)), all.data(), 0);
  glVertexArrayElementBuffer(vao_.id(), fan_ibo_.id());
  blocks_ = gl::make_buffer();
  instances_ = gl::make_buffer();
}

std::size_t TerrainDrawListGpu::sync(const terrain::TerrainDrawList& list) {
  using B = terrain::TerrainBlock;
  std::size_t bytes = 0;
  const std::size_t n = list.blocks.size();
  auto upload_range = [&](std::size_t first, std::size_t count) {
    glNamedBufferSubData(blocks_.id(), static_cast<GLintptr>(first * sizeof(B)), static_cast<GLsizeiptr>(count * sizeof(B)),
                         list.blocks.data() + first);
    bytes += count * sizeof(B);
  };
  if (list.revision != revision_ || !synced_) {
    const bool whole = !synced_ || list.blocks_reset_revision > revision_ || n > block_capacity_;
    if (whole) {
      // A new or larger store (half again, so growth is rare), then every block.
      if (n > block_capacity_ || !synced_) {
        block_capacity_ = std::max<std::size_t>(n + n / 2, 1024);
        glNamedBufferData(blocks_.id(), static_cast<GLsizeiptr>(block_capacity_ * sizeof(B)), nullptr, GL_DYNAMIC_DRAW);
      }
      if (n) upload_range(0, n);
    } else if (list.revision == revision_ + 1) {
      // The usual case: the slots the last update wrote, in runs of consecutive slots.
      std::vector<std::uint32_t> d = list.dirty;
      std::sort(d.begin(), d.end());
      for (std::size_t i = 0; i < d.size();) {
        std::size_t j = i + 1;
        while (j < d.size() && d[j] == d[j - 1] + 1) ++j;
        upload_range(d[i], j - i);
        i = j;
      }
    } else {
      // Updates this copy did not see: every slot written since.
      for (std::size_t s = 0; s < n; ++s)
        if (list.block_revision[s] > revision_) upload_range(s, 1);
    }
    using I = terrain::TerrainInstance;
    const std::size_t ni = list.instance_count();
    if (ni > instance_capacity_) instance_capacity_ = std::max<std::size_t>(ni + ni / 2, 1024);
    // Orphaned each frame (the driver may still read last frame's).
    glNamedBufferData(instances_.id(), static_cast<GLsizeiptr>(instance_capacity_ * sizeof(I)), nullptr, GL_STREAM_DRAW);
    for (int v = 0; v < 16; ++v)  // one variant after the other, variant v from variant_first[v]
      if (const std::uint32_t c = list.variant_count(v))
        glNamedBufferSubData(instances_.id(), static_cast<GLintptr>(list.variant_first[v] * sizeof(I)),
                             static_cast<GLsizeiptr>(c * sizeof(I)), list.instances_by_variant[v].data());
    bytes += ni * sizeof(I);
    revision_ = list.revision;
    synced_ = true;
  }
  return bytes;
}

std::uint64_t TerrainDrawListGpu::draw(const terrain::TerrainDrawList& list, GLint first_instance_uniform) const {
  glBindVertexArray(vao_.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, instances_.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, blocks_.id());
  std::uint64_t calls = 0;
  for (int v = 0; v < 16; ++v) {
    const std::uint32_t first = list.variant_first[v], count = list.variant_first[v + 1] - first;
    if (count == 0) continue;
    glUniform1i(first_instance_uniform, static_cast<GLint>(first));
    glDrawElementsInstanced(GL_TRIANGLES, static_cast<GLsizei>(fan_first_[v + 1] - fan_first_[v]), GL_UNSIGNED_INT,
                            reinterpret_cast<const void*>(static_cast<std::uintptr_t>(fan_first_[v]) * 4),
                            static_cast<GLsizei>(count));
    ++calls;
  }
  return calls;
}

}  // namespace orrery::render
