// The terrain's vertex shader (shaders/terrain_nodes.vert) run by the GL driver (llvmpipe)
// on a real draw list, its output captured by transform feedback, against the CPU copy of
// its morph (terrain::expand_draw_list, which the crack and popping tests check): every fan
// vertex of every instance lands where the CPU copy puts it. So the crack-free, pop-free
// mesh the terrain tests hold is the one the GPU draws.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <epoxy/gl.h>
#include <glm/geometric.hpp>

#include "gl_test_context.h"
#include "orrery/core/data_path.h"
#include "orrery/core/geo.h"
#include "orrery/render/shader_library.h"
#include "orrery/terrain/planet_terrain.h"
#include "orrery/terrain/terrain_draw_list.h"
#include "orrery/terrain/terrain_lod.h"

using namespace orrery;

namespace {
GLuint compile_vertex_with_feedback(const std::string& source) {
  GLuint vs = glCreateShader(GL_VERTEX_SHADER);
  const char* src = source.c_str();
  glShaderSource(vs, 1, &src, nullptr);
  glCompileShader(vs);
  GLint ok = 0;
  glGetShaderiv(vs, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(vs, sizeof log, nullptr, log);
    ADD_FAILURE() << "terrain_nodes.vert: " << log;
  }
  GLuint prog = glCreateProgram();
  glAttachShader(prog, vs);
  const char* varyings[] = {"v_position_rel", "v_normal"};
  glTransformFeedbackVaryings(prog, 2, varyings, GL_INTERLEAVED_ATTRIBS);
  glLinkProgram(prog);
  glGetProgramiv(prog, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetProgramInfoLog(prog, sizeof log, nullptr, log);
    ADD_FAILURE() << "link: " << log;
  }
  glDeleteShader(vs);
  return prog;
}
}  // namespace

TEST(TerrainNodesShader, GpuMorphEqualsTheCpuCopy) {
  test::gl_context();  // current headless context
  DataPath dp;
  terrain::TerrainSources src;
  src.require_data = true;  // a missing data file fails the test
  terrain::PlanetTerrain pt = terrain::load_planet_terrain(src, {}, dp);
  terrain::TileLayout layout;
  layout.grid_log2 = 7;
  terrain::TerrainLod tree(pt.height, pt.albedo, layout, {});
  // Descending over the Alps, so that vertices are caught mid-morph.
  terrain::TerrainDrawList list;
  terrain::TerrainMesh cpu;
  int morphing = 0;
  const std::string source = render::expand_shader("terrain_nodes.vert", "#define ATMOSPHERE_MODE 0\n").text;
  GLuint prog = compile_vertex_with_feedback(source);
  ASSERT_NE(prog, 0u);
  // The headless context has no default framebuffer: a complete one to draw "into".
  GLuint fbo, rb;
  glCreateFramebuffers(1, &fbo);
  glCreateRenderbuffers(1, &rb);
  glNamedRenderbufferStorage(rb, GL_RGBA8, 4, 4);
  glNamedFramebufferRenderbuffer(fbo, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  ASSERT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
  double worst = 0;
  std::size_t checked = 0;
  for (double alt : {3000.0, 2200.0}) {
    const double lat = 46.55, lon = 7.98;
    glm::dvec3 pos = geo::position_from_lat_lon_alt(geo::deg_to_rad(lat), geo::deg_to_rad(lon),
                                                    tree.height_at(lat, lon) + alt, pt.radius_m);
    terrain::LodCamera cam;
    cam.position_m = pos;
    cam.orientation = geo::look_rotation(geo::direction_from_heading_pitch(pos, geo::deg_to_rad(150), geo::deg_to_rad(-10)),
                                         glm::normalize(pos));
    cam.viewport_width_px = 320;
    cam.viewport_height_px = 200;
    tree.update(cam, list);
    terrain::expand_draw_list(list, cpu);
    ASSERT_FALSE(list.sphere_mode);
    const std::vector<terrain::TerrainInstance> instances = terrain::flat_instances(list);
    ASSERT_GT(instances.size(), 100u);
    for (const auto& v : cpu.vertices) morphing += v.morph > 0.0f && v.morph < 1.0f;

    GLuint buf[4];
    glCreateBuffers(4, buf);  // instances, blocks, fan indices, feedback
    glNamedBufferData(buf[0], static_cast<GLsizeiptr>(instances.size() * sizeof(terrain::TerrainInstance)),
                      instances.data(), GL_STATIC_DRAW);
    glNamedBufferData(buf[1], static_cast<GLsizeiptr>(list.blocks.size() * sizeof(terrain::TerrainBlock)),
                      list.blocks.data(), GL_STATIC_DRAW);
    GLuint vao;
    glCreateVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glUseProgram(prog);
    glUniform3f(glGetUniformLocation(prog, "u_eye_offset"), 0, 0, 0);
    glUniform3f(glGetUniformLocation(prog, "u_camera_position"), float(pos.x), float(pos.y), float(pos.z));
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, buf[0]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, buf[1]);
    glEnable(GL_RASTERIZER_DISCARD);
    for (int variant = 0; variant < 16; ++variant) {
      const std::uint32_t first = list.variant_first[variant], count = list.variant_first[variant + 1] - first;
      if (count == 0) continue;
      const std::vector<std::uint32_t> fan = terrain::fan_indices(variant);
      glNamedBufferData(buf[2], static_cast<GLsizeiptr>(fan.size() * 4), fan.data(), GL_STATIC_DRAW);
      glVertexArrayElementBuffer(vao, buf[2]);
      const std::size_t floats = static_cast<std::size_t>(count) * fan.size() * 6;
      glNamedBufferData(buf[3], static_cast<GLsizeiptr>(floats * 4), nullptr, GL_STATIC_READ);
      glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, buf[3]);
      glUniform1i(glGetUniformLocation(prog, "u_first_instance"), static_cast<GLint>(first));
      glBeginTransformFeedback(GL_TRIANGLES);
      glDrawElementsInstanced(GL_TRIANGLES, static_cast<GLsizei>(fan.size()), GL_UNSIGNED_INT, nullptr,
                              static_cast<GLsizei>(count));
      glEndTransformFeedback();
      ASSERT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR)) << "transform feedback draw, variant " << variant;
      std::vector<float> out(floats);
      glGetNamedBufferSubData(buf[3], 0, static_cast<GLsizeiptr>(floats * 4), out.data());
      // The CPU copy: patch n is instance n, its vertices the fan's slots in ascending order.
      bool used[terrain::kFanSlots] = {};
      for (std::uint32_t s : fan) used[s] = true;
      for (std::uint32_t n = first; n < first + count; ++n) {
        const terrain::TerrainPatch& p = cpu.patches[n];
        std::uint32_t local[terrain::kFanSlots] = {}, next = 0;
        for (int s = 0; s < terrain::kFanSlots; ++s)
          if (used[s]) local[s] = next++;
        const glm::vec3 origin_rel(instances[n].origin_rel);
        for (std::size_t k = 0; k < fan.size(); ++k) {
          const float* g = &out[((n - first) * fan.size() + k) * 6];
          const terrain::TerrainVertex& v = cpu.vertices[p.first_vertex + local[fan[k]]];
          const glm::vec3 want = origin_rel + v.position;  // the same float sum as the shader
          const glm::vec3 got(g[0], g[1], g[2]);
          worst = std::max(worst, double(glm::length(got - want)) / std::max(1.0, double(glm::length(want))));
          EXPECT_LT(glm::length(glm::vec3(g[3], g[4], g[5]) - v.normal), 1e-4f) << "normal, instance " << n;
          ++checked;
        }
      }
    }
    glDisable(GL_RASTERIZER_DISCARD);
    glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, 0);
    glBindVertexArray(0);
    glUseProgram(0);
    glDeleteVertexArrays(1, &vao);
    glDeleteBuffers(4, buf);
  }
  glDeleteProgram(prog);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteFramebuffers(1, &fbo);
  glDeleteRenderbuffers(1, &rb);
  EXPECT_GT(checked, 10000u);
  EXPECT_GT(morphing, 100) << "the views should catch vertices mid-morph";
  // Float arithmetic in another order (the driver may fuse): a few ulps of the distance to
  // the camera, the precision the camera-relative positions have anyway.
  EXPECT_LT(worst, 1e-6) << "the shader's position differs from the CPU copy (relative to the distance)";
  std::printf("%zu fan vertices, %d mid-morph; worst GPU - CPU %.2e of the distance\n", checked, morphing, worst);
}
