#include "lut_gpu.h"

#include <functional>
#include <string>

#include "orrery/core/error.h"

namespace orrery::render {

namespace {
void linear_clamp(GLuint tex) {
  glTextureParameteri(tex, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(tex, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(tex, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(tex, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}
}  // namespace

void LutGpu::init(const atmosphere::LutSpec& spec) {
  if (auto problem = atmosphere::lut_spec_error(spec)) throw Error("lut method: " + *problem);
  spec_ = spec;
  vao_ = gl::make_vertex_array();
  // The Rayleigh and Mie tables, one target of two; the multiple table, its own (fewer azimuths).
  sky_fbo_ = gl::make_framebuffer();
  sky_multiple_fbo_ = gl::make_framebuffer();
  GLenum buffers[2];
  for (int i = 0; i < 3; ++i) {
    sky_[i] = gl::make_texture(GL_TEXTURE_2D);
    const int width = i == 2 ? spec.sky_view_multiple_azimuth : spec.sky_view_azimuth;
    glTextureStorage2D(sky_[i].id(), 1, GL_RGBA32F, width, spec.sky_view_zenith);
    linear_clamp(sky_[i].id());
    const GLuint fbo = i == 2 ? sky_multiple_fbo_.id() : sky_fbo_.id();
    const int attachment = i == 2 ? 0 : i;
    glNamedFramebufferTexture(fbo, static_cast<GLenum>(GL_COLOR_ATTACHMENT0 + attachment), sky_[i].id(), 0);
    if (i < 2) buffers[i] = static_cast<GLenum>(GL_COLOR_ATTACHMENT0 + i);
  }
  glNamedFramebufferDrawBuffers(sky_fbo_.id(), 2, buffers);
  glNamedFramebufferDrawBuffer(sky_multiple_fbo_.id(), GL_COLOR_ATTACHMENT0);
  if (glCheckNamedFramebufferStatus(sky_fbo_.id(), GL_DRAW_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE ||
      glCheckNamedFramebufferStatus(sky_multiple_fbo_.id(), GL_DRAW_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("lut method: cannot create the sky-view targets (3 x RGBA32F)");
  aerial_fbo_ = gl::make_framebuffer();  // no attachments: the pass stores into the volume
  glNamedFramebufferParameteri(aerial_fbo_.id(), GL_FRAMEBUFFER_DEFAULT_WIDTH, spec.aerial_width);
  glNamedFramebufferParameteri(aerial_fbo_.id(), GL_FRAMEBUFFER_DEFAULT_HEIGHT, spec.aerial_height);
  for (int i = 0; i < 3; ++i) {
    aerial_[i] = gl::make_texture(GL_TEXTURE_2D_ARRAY);  // a layer per slice: bilinear lookups
    glTextureStorage3D(aerial_[i].id(), 1, GL_RGBA32F, spec.aerial_width, spec.aerial_height, spec.aerial_slices);
    linear_clamp(aerial_[i].id());
  }
  aerial_footprint_ = gl::make_texture(GL_TEXTURE_2D);  // read with texelFetch
  glTextureStorage2D(aerial_footprint_.id(), 1, GL_RGBA32F, spec.aerial_width, spec.aerial_height);
  if (glCheckNamedFramebufferStatus(aerial_fbo_.id(), GL_DRAW_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("lut method: cannot create the aerial-perspective pass (" + std::to_string(spec.aerial_width) + "x" +
                std::to_string(spec.aerial_height) + ", no attachments)");
}

int LutGpu::sync(const atmosphere::TableSet& tables) {
  std::uint64_t key = atmosphere::multiple_scattering_key(tables.params, *tables.transmittance, spec_);
  if (ms_ && key == ms_key_) return 0;
  atmosphere::MultipleScatteringTable t = atmosphere::build_multiple_scattering(tables.params, *tables.transmittance, spec_);
  ms_ = gl::make_texture(GL_TEXTURE_2D);
  // Its two parts side by side (lut.glsl, multiple_scattering_uv_at): one texture unit.
  glTextureStorage2D(ms_.id(), 1, GL_RGBA32F, 2 * t.size_s, t.size_h);
  glTextureSubImage2D(ms_.id(), 0, 0, 0, 2 * t.size_s, t.size_h, GL_RGBA, GL_FLOAT, t.rgba.data());
  linear_clamp(ms_.id());
  ms_key_ = key;
  params_ = tables.params;
  for (int c = 0; c < 3; ++c) {  // with the table: a numeric integral, not per bind
    const glm::dvec2 chi = atmosphere::mie_legendre_moments(params_.mie.g[c]);
    mie_legendre_1_[c] = static_cast<float>(chi.x);
    mie_legendre_2_[c] = static_cast<float>(chi.y);
  }
  sky_tables_key_ = 0;  // the per-frame tables depend on the tables too
  aerial_tables_key_ = 0;
  band_tables_key_ = 0;
  return 1;
}

bool LutGpu::update_sky_view(const gl::Program& single, const gl::Program& multiple, double r_m, double altitude_m,
                             double mu_s, int steps) {
  if (sky_view_current(r_m, mu_s)) return false;
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glBindVertexArray(vao_.id());
  for (int part = 0; part < 2; ++part) {
    const gl::Program& program = part == 0 ? single : multiple;
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, part == 0 ? sky_fbo_.id() : sky_multiple_fbo_.id());
    glViewport(0, 0, part == 0 ? spec_.sky_view_azimuth : spec_.sky_view_multiple_azimuth, spec_.sky_view_zenith);
    glUseProgram(program.id());
    bind(program, steps, true, r_m > params_.top_radius_m);  // from space: sky rays, evenly spaced nodes
    glUniform1f(program.uniform("u_view_r"), static_cast<float>(r_m));
    glUniform1f(program.uniform("u_view_altitude"), static_cast<float>(altitude_m));
    glUniform1f(program.uniform("u_view_mu_s"), static_cast<float>(mu_s));
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  sky_tables_key_ = ms_key_;
  sky_r_ = r_m;
  sky_mu_s_ = mu_s;
  sky_shape_ = shape_;
  return true;
}

bool LutGpu::volume_current(const AerialView& v, const AerialView& drawn) const {
  if (v == drawn) return true;
  // From afar (by azimuth and impact parameter) a volume drawn for a viewer within the
  // tolerance is current (space_close); its depth is the atmosphere's height either way.
  return v.polar && drawn.polar &&
         space_close(v.camera_position.z, drawn.camera_position.z, v.sun_direction.z, drawn.sun_direction.z);
}

void LutGpu::draw_volume(const gl::Program& program, const AerialView& v, GLuint fbo, const gl::Texture (&volume)[3],
                         const gl::Texture& cells, const glm::ivec3& size, int steps) {
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
  glViewport(0, 0, size.x, size.y);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glUseProgram(program.id());
  bind(program, steps, true);
  glUniform1f(program.uniform("u_camera_altitude_m"), v.altitude_m);
  glUniform1f(program.uniform("u_aerial_depth_m"), v.depth_m);
  glUniform3i(program.uniform("u_aerial_size"), size.x, size.y, size.z);
  for (int i = 0; i < 3; ++i)
    glBindImageTexture(static_cast<GLuint>(i), volume[i].id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA32F);
  glBindImageTexture(3, cells.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
  glBindVertexArray(vao_.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  for (int i = 0; i < 4; ++i) glBindImageTexture(static_cast<GLuint>(i), 0, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA32F);
  glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);  // the shade pass samples what was stored
}

void LutGpu::bind_volume(const gl::Program& prog, const gl::Texture (&volume)[3], const gl::Texture& cells,
                         float depth_m, const glm::ivec3& size) const {
  const char* names[3] = {"aerial_rayleigh", "aerial_mie", "aerial_multiple"};
  for (int i = 0; i < 3; ++i) {
    glBindTextureUnit(static_cast<GLuint>(kAerialUnit + i), volume[i].id());
    glUniform1i(prog.uniform(names[i]), kAerialUnit + i);
  }
  glBindTextureUnit(static_cast<GLuint>(kAerialFootprintUnit), cells.id());
  glUniform1i(prog.uniform("aerial_footprint"), kAerialFootprintUnit);  // -1 (ignored) but in its variants
  glUniform1f(prog.uniform("u_aerial_depth_m"), depth_m);
  glUniform3i(prog.uniform("u_aerial_size"), size.x, size.y, size.z);
}

bool LutGpu::update_aerial_perspective(const gl::Program& program, const AerialView& v, int steps) {
  if (aerial_tables_key_ == ms_key_ && aerial_shape_ == shape_ && volume_current(v, aerial_view_)) return false;
  draw_volume(program, v, aerial_fbo_.id(), aerial_, aerial_footprint_,
              glm::ivec3(spec_.aerial_width, spec_.aerial_height, spec_.aerial_slices), steps);
  aerial_tables_key_ = ms_key_;
  aerial_view_ = v;
  aerial_shape_ = shape_;
  return true;
}

bool LutGpu::update_aerial_band(const gl::Program& program, const AerialView& v, int width, int height,
                                const glm::ivec4& scissor, int steps) {
  const glm::ivec2 size = aerial_band_size(width, height, v.polar);
  if (size != band_size_) {
    band_fbo_ = gl::make_framebuffer();  // no attachments, as the volume's
    glNamedFramebufferParameteri(band_fbo_.id(), GL_FRAMEBUFFER_DEFAULT_WIDTH, size.x);
    glNamedFramebufferParameteri(band_fbo_.id(), GL_FRAMEBUFFER_DEFAULT_HEIGHT, size.y);
    for (int i = 0; i < 3; ++i) {
      band_[i] = gl::make_texture(GL_TEXTURE_2D_ARRAY);
      glTextureStorage3D(band_[i].id(), 1, GL_RGBA32F, size.x, size.y, spec_.aerial_band_slices);
      linear_clamp(band_[i].id());
    }
    band_columns_ = gl::make_texture(GL_TEXTURE_2D);  // read with texelFetch
    glTextureStorage2D(band_columns_.id(), 1, GL_RGBA32F, size.x, size.y);
    if (glCheckNamedFramebufferStatus(band_fbo_.id(), GL_DRAW_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw Error("lut method: cannot create the terminator band's volume (" + std::to_string(size.x) + "x" +
                  std::to_string(size.y) + ", no attachments)");
    band_size_ = size;
    band_tables_key_ = 0;  // nothing drawn into the new textures yet
  }
  if (band_tables_key_ == ms_key_ && band_shape_ == shape_ && scissor == band_scissor_ && volume_current(v, band_view_))
    return false;
  glEnable(GL_SCISSOR_TEST);  // the columns outside are read by no pixel
  glScissor(scissor.x, scissor.y, scissor.z, scissor.w);
  draw_volume(program, v, band_fbo_.id(), band_, band_columns_, glm::ivec3(size, spec_.aerial_band_slices), steps);
  glDisable(GL_SCISSOR_TEST);
  band_tables_key_ = ms_key_;
  band_view_ = v;
  band_shape_ = shape_;
  band_scissor_ = scissor;
  return true;
}

void LutGpu::bind_aerial_band(const gl::Program& prog) const {
  bind_volume(prog, band_, band_columns_, band_view_.depth_m, glm::ivec3(band_size_, spec_.aerial_band_slices));
}

void LutGpu::bind_aerial_band_columns(const gl::Program& prog) const {
  glBindTextureUnit(static_cast<GLuint>(kAerialBandColumnsUnit), band_columns_.id());
  glUniform1i(prog.uniform("aerial_band_columns"), kAerialBandColumnsUnit);
  glUniform2i(prog.uniform("u_aerial_band_size"), band_size_.x, band_size_.y);
  glUniform1f(prog.uniform("u_aerial_band_cell_span"), static_cast<float>(spec_.aerial_band_cell_span));
}

void LutGpu::bind_aerial_perspective(const gl::Program& prog) const {
  bind_volume(prog, aerial_, aerial_footprint_, aerial_view_.depth_m,
              glm::ivec3(spec_.aerial_width, spec_.aerial_height, spec_.aerial_slices));
}

void LutGpu::bind(const gl::Program& prog, int steps, bool multiple, bool uniform_nodes) const {
  set_uniforms([&](const char* n) { return prog.uniform(n); }, steps, multiple, shape_, kMultipleScatteringUnit,
               kSkyViewUnit, uniform_nodes);
}

void LutGpu::bind_host(GLuint program, int ms_unit, int steps, bool multiple, bool shape) const {
  set_uniforms([&](const char* n) { return glGetUniformLocation(program, n); }, steps, multiple, shape, ms_unit, -1,
               false);
}

void LutGpu::set_uniforms(const std::function<GLint(const char*)>& u, int steps, bool multiple, bool shape, int ms_unit,
                          int sky_unit, bool uniform_nodes) const {
  const auto& p = params_;
  auto v3 = [&](const char* n, const glm::dvec3& x) { glUniform3f(u(n), float(x.x), float(x.y), float(x.z)); };
  v3("atmosphere_mie_extinction", p.mie.extinction);
  v3("atmosphere_absorption_extinction", p.absorption.enabled ? p.absorption.extinction : glm::dvec3(0.0));
  glUniform1f(u("atmosphere_absorption_center_m"), float(p.absorption.center_m));
  glUniform1f(u("atmosphere_absorption_width_m"), p.absorption.enabled ? float(p.absorption.width_m) : 0.0f);
  glUniform1f(u("atmosphere_ground_albedo"), float(p.ground_albedo));
  glUniform3f(u("atmosphere_mie_g"), float(p.mie.g.r), float(p.mie.g.g), float(p.mie.g.b));
  glUniform1i(u("atmosphere_multiple_scattering_on"), multiple ? 1 : 0);
  glUniform2i(u("atmosphere_multiple_scattering_size"), spec_.multiple_scattering_s, spec_.multiple_scattering_h);
  glUniform1i(u("atmosphere_multiple_scattering_shape"), shape ? 1 : 0);
  glUniform3f(u("atmosphere_mie_legendre_1"), mie_legendre_1_.x, mie_legendre_1_.y, mie_legendre_1_.z);
  glUniform3f(u("atmosphere_mie_legendre_2"), mie_legendre_2_.x, mie_legendre_2_.y, mie_legendre_2_.z);
  glUniform1i(u("lut_steps"), steps);
  glUniform1i(u("lut_uniform_nodes"), uniform_nodes ? 1 : 0);
  glUniform2i(u("sky_view_size"), spec_.sky_view_azimuth, spec_.sky_view_zenith);
  glUniform2i(u("sky_view_multiple_size"), spec_.sky_view_multiple_azimuth, spec_.sky_view_zenith);
  glBindTextureUnit(static_cast<GLuint>(ms_unit), ms_.id());
  glUniform1i(u("atmosphere_multiple_scattering"), ms_unit);
  if (sky_unit < 0) return;
  const char* names[3] = {"sky_view_rayleigh", "sky_view_mie", "sky_view_multiple"};
  for (int i = 0; i < 3; ++i) {
    glBindTextureUnit(static_cast<GLuint>(sky_unit + i), sky_[i].id());
    glUniform1i(u(names[i]), sky_unit + i);
  }
}

}  // namespace orrery::render
