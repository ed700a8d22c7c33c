#pragma once
// The planet's GPU mesh: a tessellated sphere (far away, or until terrain is available)
// or the terrain system's patches. Positions are made camera-relative in double here.
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "gl_util.h"

namespace orrery::render {

struct PlanetVertex {
  float position_rel[3];
  float normal[3];
  float albedo[3];
};

class PlanetMeshGpu {
 public:
  void init();
  // Sphere of radius_m seen from camera_rel_planet (camera minus planet centre).
  void update_sphere(double radius_m, const glm::dvec3& camera_rel_planet, const glm::vec3& albedo,
                     int rings = 128, int segments = 256);
  void upload(const std::vector<PlanetVertex>& vertices, const std::vector<std::uint32_t>& indices);
  void draw() const;
  std::uint64_t triangle_count() const { return index_count_ / 3; }

 private:
  gl::VertexArray vao_;
  gl::Buffer vbo_, ibo_;
  std::size_t vbo_capacity_ = 0, ibo_capacity_ = 0;
  std::uint32_t index_count_ = 0;
  std::vector<PlanetVertex> scratch_;
  std::vector<std::uint32_t> sphere_indices_;
  int sphere_rings_ = 0, sphere_segments_ = 0;
  glm::dvec3 sphere_camera_{0.0};
  double sphere_radius_ = -1.0;
  glm::vec3 sphere_albedo_{-1.0f};
};

}  // namespace orrery::render
