#include "orrery/render/renderer.h"

#include <epoxy/gl.h>

#include <chrono>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "gl_util.h"
#include "orrery/core/components.h"
#include "orrery/core/error.h"
#include "orrery/core/geo.h"
#include "orrery/render/camera_math.h"
#include "orrery/render/context.h"
#include "planet_mesh.h"

namespace orrery::render {

using clock_type = std::chrono::steady_clock;

struct Renderer::Impl {
  Engine& engine;
  GlContext& ctx;
  RendererOptions options;
  int width = 0, height = 0;

  gl::Texture hdr_color, depth, display_color;
  gl::Framebuffer hdr_fbo, display_fbo;
  gl::Program planet_program, tonemap_program;
  gl::VertexArray empty_vao;
  PlanetMeshGpu planet_mesh;
  PassTimings timings;
  std::uint64_t draw_calls = 0;

  Impl(Engine& e, GlContext& c, RendererOptions o) : engine(e), ctx(c), options(o) {
    ctx.make_current();
    if (epoxy_gl_version() < 45)
      throw Error("OpenGL 4.5 core is required; the context offers " + std::to_string(epoxy_gl_version()));
    planet_program = gl::Program("planet.vert", "planet.frag");
    tonemap_program = gl::Program("fullscreen.vert", "tonemap.frag");
    empty_vao = gl::make_vertex_array();
    planet_mesh.init();
  }

  void ensure_targets(int w, int h) {
    if (w == width && h == height && hdr_fbo) return;
    if (w <= 0 || h <= 0 || w > 16384 || h > 16384)
      throw Error("render size " + std::to_string(w) + "x" + std::to_string(h) + " is outside [1, 16384]");
    width = w;
    height = h;
    hdr_color = gl::make_texture(GL_TEXTURE_2D);
    glTextureStorage2D(hdr_color.id(), 1, GL_RGBA32F, w, h);
    depth = gl::make_texture(GL_TEXTURE_2D);
    glTextureStorage2D(depth.id(), 1, GL_DEPTH_COMPONENT32F, w, h);
    hdr_fbo = gl::make_framebuffer();
    glNamedFramebufferTexture(hdr_fbo.id(), GL_COLOR_ATTACHMENT0, hdr_color.id(), 0);
    glNamedFramebufferTexture(hdr_fbo.id(), GL_DEPTH_ATTACHMENT, depth.id(), 0);
    display_color = gl::make_texture(GL_TEXTURE_2D);
    glTextureStorage2D(display_color.id(), 1, GL_RGBA16F, w, h);
    display_fbo = gl::make_framebuffer();
    glNamedFramebufferTexture(display_fbo.id(), GL_COLOR_ATTACHMENT0, display_color.id(), 0);
    if (glCheckNamedFramebufferStatus(hdr_fbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE ||
        glCheckNamedFramebufferStatus(display_fbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw Error("cannot create the HDR framebuffer (RGBA32F + DEPTH32F) of " + std::to_string(w) + "x" +
                  std::to_string(h));
  }

  void finish_pass(const char* name, clock_type::time_point t0) {
    if (options.measure_passes) glFinish();
    timings.cpu_ms[name] = std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
  }

  void draw(int w, int h) {
    auto t_frame = clock_type::now();
    ctx.make_current();
    ensure_targets(w, h);
    timings = PassTimings{};
    FrameStats& stats = engine.last_stats_for_writing();
    const Registry& reg = engine.registry();
    const SceneSettings& settings = engine.settings();

    // Save the host's GL state we touch.
    GLint prev_fbo = 0, prev_viewport[4] = {0, 0, 0, 0}, prev_program = 0, prev_vao = 0;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &prev_fbo);
    glGetIntegerv(GL_VIEWPORT, prev_viewport);
    glGetIntegerv(GL_CURRENT_PROGRAM, &prev_program);
    glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &prev_vao);
    GLint prev_clip_origin = 0, prev_clip_depth = 0;
    glGetIntegerv(GL_CLIP_ORIGIN, &prev_clip_origin);
    glGetIntegerv(GL_CLIP_DEPTH_MODE, &prev_clip_depth);

    glBindFramebuffer(GL_FRAMEBUFFER, hdr_fbo.id());
    glViewport(0, 0, w, h);
    glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    const float black[4] = {0, 0, 0, 1};
    glClearNamedFramebufferfv(hdr_fbo.id(), GL_COLOR, 0, black);
    const float far_depth = 0.0f;  // reversed-Z
    glClearNamedFramebufferfv(hdr_fbo.id(), GL_DEPTH, 0, &far_depth);

    Entity cam = settings.active_camera;
    Entity planet = settings.active_planet;
    const Transform* cam_tf = reg.try_get<Transform>(cam);
    const Camera* cam_c = reg.try_get<Camera>(cam);
    if (!cam_tf || !cam_c) {
      stats.pass_reasons["planet"] = "skipped: no active camera";
    } else if (!reg.try_get<Planet>(planet)) {
      stats.pass_reasons["planet"] = "skipped: no active planet";
    } else {
      auto t0 = clock_type::now();
      const Planet& p = reg.get<Planet>(planet);
      glm::dvec3 planet_pos = reg.has<Transform>(planet) ? reg.get<Transform>(planet).position_m : glm::dvec3(0);
      glm::dvec3 cam_rel_planet = cam_tf->position_m - planet_pos;
      glm::dvec3 sun_dir(0, 0, 1);
      if (const Sun* s = reg.try_get<Sun>(settings.sun)) sun_dir = glm::normalize(s->direction);

      glm::dmat4 vp = reversed_z_infinite_projection(geo::deg_to_rad(cam_c->fov_y_deg),
                                                     static_cast<double>(w) / h, cam_c->near_m) *
                      view_rotation(cam_tf->orientation);
      glm::mat4 vpf(vp);

      planet_mesh.update_sphere(p.reference_radius_m, cam_rel_planet, glm::vec3(0.3f, 0.3f, 0.3f));
      glEnable(GL_DEPTH_TEST);
      glDepthFunc(GL_GREATER);
      glEnable(GL_CULL_FACE);
      glCullFace(GL_BACK);
      glUseProgram(planet_program.id());
      glUniformMatrix4fv(planet_program.uniform("u_view_projection"), 1, GL_FALSE, glm::value_ptr(vpf));
      glUniform3f(planet_program.uniform("u_sun_direction"), float(sun_dir.x), float(sun_dir.y), float(sun_dir.z));
      glUniform3f(planet_program.uniform("u_sun_irradiance"), 1.474f, 1.8504f, 1.91198f);
      planet_mesh.draw();
      ++draw_calls;
      stats.draw_calls += 1;
      stats.triangles += planet_mesh.triangle_count();
      stats.passes_run.push_back("planet");
      stats.pass_reasons["planet"] = "drawn: tessellated sphere";
      glDisable(GL_CULL_FACE);
      glDisable(GL_DEPTH_TEST);
      finish_pass("planet", t0);
    }

    // Tone map into the display target.
    {
      auto t0 = clock_type::now();
      glBindFramebuffer(GL_FRAMEBUFFER, display_fbo.id());
      glUseProgram(tonemap_program.id());
      glBindTextureUnit(0, hdr_color.id());
      glUniform1f(tonemap_program.uniform("u_exposure"), static_cast<float>(settings.exposure));
      glUniform1i(tonemap_program.uniform("u_encode_srgb"), 0);
      glBindVertexArray(empty_vao.id());
      glDrawArrays(GL_TRIANGLES, 0, 3);
      ++draw_calls;
      stats.draw_calls += 1;
      stats.passes_run.push_back("tonemap");
      finish_pass("tonemap", t0);
    }

    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(prev_fbo));
    glViewport(prev_viewport[0], prev_viewport[1], prev_viewport[2], prev_viewport[3]);
    glUseProgram(static_cast<GLuint>(prev_program));
    glBindVertexArray(static_cast<GLuint>(prev_vao));
    glClipControl(static_cast<GLenum>(prev_clip_origin), static_cast<GLenum>(prev_clip_depth));
    gl::check_error("Renderer::draw");
    timings.total_ms = std::chrono::duration<double, std::milli>(clock_type::now() - t_frame).count();
    stats.times_ms["render"] += timings.total_ms;
  }

  ImageF read(GLuint texture) const {
    ImageF img;
    img.width = width;
    img.height = height;
    img.rgba.resize(static_cast<std::size_t>(width) * height * 4);
    glGetTextureImage(texture, 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(img.rgba.size() * sizeof(float)),
                      img.rgba.data());
    // GL rows run bottom to top; images run top to bottom.
    for (int y = 0; y < height / 2; ++y)
      std::swap_ranges(img.pixel(0, y), img.pixel(0, y) + width * 4, img.pixel(0, height - 1 - y));
    return img;
  }
};

Renderer::Renderer(Engine& engine, GlContext& ctx, RendererOptions options)
    : impl_(std::make_unique<Impl>(engine, ctx, options)) {}
Renderer::~Renderer() = default;

void Renderer::draw(int width, int height) { impl_->draw(width, height); }

ImageF Renderer::read_hdr() const {
  if (!impl_->hdr_color) throw Error("read_hdr: nothing has been drawn yet");
  return impl_->read(impl_->hdr_color.id());
}
ImageF Renderer::read_display() const {
  if (!impl_->display_color) throw Error("read_display: nothing has been drawn yet");
  return impl_->read(impl_->display_color.id());
}
Image8 Renderer::read_srgb8() const { return to_srgb8(read_display()); }

void Renderer::present(int fb_width, int fb_height) {
  glBlitNamedFramebuffer(impl_->display_fbo.id(), 0, 0, 0, impl_->width, impl_->height, 0, 0, fb_width, fb_height,
                         GL_COLOR_BUFFER_BIT, GL_LINEAR);
}

const PassTimings& Renderer::timings() const { return impl_->timings; }
std::uint64_t Renderer::backend_draw_calls() const { return impl_->draw_calls; }

void render_to_png(Engine& engine, int width, int height, const std::string& path) {
  auto ctx = GlContext::create_headless();
  Renderer r(engine, *ctx);
  r.draw(width, height);
  write_png(path, r.read_srgb8());
}

}  // namespace orrery::render
