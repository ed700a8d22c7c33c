#include "planet_mesh.h"

#include <cmath>
#include <cstddef>

#include "orrery/core/geo.h"

namespace orrery::render {

void PlanetMeshGpu::init() {
  vao_ = gl::make_vertex_array();
  vbo_ = gl::make_buffer();
  ibo_ = gl::make_buffer();
}

void PlanetMeshGpu::upload(const std::vector<PlanetVertex>& v, const std::vector<std::uint32_t>& idx) {
  std::size_t vbytes = v.size() * sizeof(PlanetVertex), ibytes = idx.size() * sizeof(std::uint32_t);
  if (vbytes > vbo_capacity_) {
    vbo_ = gl::make_buffer();
    glNamedBufferData(vbo_.id(), static_cast<GLsizeiptr>(vbytes), nullptr, GL_DYNAMIC_DRAW);
    vbo_capacity_ = vbytes;
    glVertexArrayVertexBuffer(vao_.id(), 0, vbo_.id(), 0, sizeof(PlanetVertex));
  }
  if (ibytes > ibo_capacity_) {
    ibo_ = gl::make_buffer();
    glNamedBufferData(ibo_.id(), static_cast<GLsizeiptr>(ibytes), nullptr, GL_DYNAMIC_DRAW);
    ibo_capacity_ = ibytes;
    glVertexArrayElementBuffer(vao_.id(), ibo_.id());
  }
  glNamedBufferSubData(vbo_.id(), 0, static_cast<GLsizeiptr>(vbytes), v.data());
  glNamedBufferSubData(ibo_.id(), 0, static_cast<GLsizeiptr>(ibytes), idx.data());
  const GLuint offsets[3] = {offsetof(PlanetVertex, position_rel), offsetof(PlanetVertex, normal),
                             offsetof(PlanetVertex, albedo)};
  for (GLuint a = 0; a < 3; ++a) {
    glEnableVertexArrayAttrib(vao_.id(), a);
    glVertexArrayAttribFormat(vao_.id(), a, 3, GL_FLOAT, GL_FALSE, offsets[a]);
    glVertexArrayAttribBinding(vao_.id(), a, 0);
  }
  index_count_ = static_cast<std::uint32_t>(idx.size());
}

void PlanetMeshGpu::update_sphere(double radius_m, const glm::dvec3& cam, const glm::vec3& albedo, int rings,
                                  int segments) {
  // The camera-relative vertices are rebuilt (in double) only when something changed.
  if (rings == sphere_rings_ && segments == sphere_segments_ && cam == sphere_camera_ && radius_m == sphere_radius_ &&
      albedo == sphere_albedo_)
    return;
  sphere_camera_ = cam;
  sphere_radius_ = radius_m;
  sphere_albedo_ = albedo;
  if (rings != sphere_rings_ || segments != sphere_segments_) {
    sphere_indices_.clear();
    // Rows 0..rings (pole to pole), columns 0..segments (seam duplicated).
    for (int r = 0; r < rings; ++r)
      for (int s = 0; s < segments; ++s) {
        std::uint32_t a = r * (segments + 1) + s, b = a + 1, c = a + (segments + 1), d = c + 1;
        // Counter-clockwise seen from outside.
        sphere_indices_.insert(sphere_indices_.end(), {a, c, b, b, c, d});
      }
    sphere_rings_ = rings;
    sphere_segments_ = segments;
  }
  scratch_.resize(static_cast<std::size_t>(rings + 1) * (segments + 1));
  for (int r = 0; r <= rings; ++r) {
    double lat = geo::kPi / 2 - geo::kPi * r / rings;
    for (int s = 0; s <= segments; ++s) {
      double lon = -geo::kPi + 2 * geo::kPi * s / segments;
      glm::dvec3 n = geo::unit_from_lat_lon(lat, lon);
      glm::dvec3 rel = n * radius_m - cam;  // double, then float: camera-relative precision
      PlanetVertex& v = scratch_[static_cast<std::size_t>(r) * (segments + 1) + s];
      v = PlanetVertex{{float(rel.x), float(rel.y), float(rel.z)},
                       {float(n.x), float(n.y), float(n.z)},
                       {albedo.r, albedo.g, albedo.b}};
    }
  }
  upload(scratch_, sphere_indices_);
}

void PlanetMeshGpu::draw() const {
  glBindVertexArray(vao_.id());
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(index_count_), GL_UNSIGNED_INT, nullptr);
}

}  // namespace orrery::render
