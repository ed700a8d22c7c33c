#pragma once
// GPU side of the lut method (atmosphere/lut.h, shaders/atmosphere/lut.glsl): the
// multiple-scattering table (built on the CPU from the planet's transmittance table when
// its key changes, then uploaded) and the per-frame sky-view table, rendered by a fragment
// pass only when the viewer's altitude, the sun or the tables changed, and the per-frame
// aerial-perspective volume (froxels: screen x depth slices), rendered slice by slice
// only when the view, the sun or the tables changed. Binds lut.glsl's uniforms and textures.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "gl_util.h"
#include "orrery/atmosphere/lut.h"
#include "orrery/atmosphere/tables.h"

namespace orrery::render {

class LutGpu {
 public:
  // Texture units: the multiple-scattering table, the three sky-view textures and the
  // three aerial-perspective volumes.
  static constexpr int kMultipleScatteringUnit = 6, kSkyViewUnit = 7;  // 7, 8, 9
  static constexpr int kAerialUnit = 10;                               // 10, 11, 12
  static constexpr int kAerialFootprintUnit = 15;  // the footprint's cells (lut_shade.frag)
  // The band volume's columns, read by the footprint pass (LUT_AERIAL_BAND_CHECK): unit 0,
  // which no shade pass uses (the tables take 1-4; the tone map binds its input there after).
  static constexpr int kAerialBandColumnsUnit = 0;

  // What the aerial-perspective volume is laid out for: the view (its froxels' rays) and
  // the sun; the volume reaches depth_m (atmosphere::aerial_perspective_depth_m).
  struct AerialView {
    glm::vec3 camera_position{0.0f};  // planet-centred, m
    glm::mat3 camera_to_world{1.0f};
    glm::vec2 tan_half_fov{0.0f};
    glm::vec3 sun_direction{0.0f};
    float altitude_m = 0.0f;  // above the atmosphere's bottom, computed in double
    float depth_m = 0.0f;
    bool polar = false;  // by azimuth and impact parameter: camera_position (0, 0, r), sun_direction (0, 0, mu_s)
    bool operator==(const AerialView&) const = default;
  };

  void init(const atmosphere::LutSpec& spec);
  // Rebuilds and uploads the multiple-scattering table when its key changed; returns the
  // number of tables rebuilt (0 or 1).
  int sync(const atmosphere::TableSet& tables);
  // Renders the sky-view table for a viewer at radius r (altitude h, both clamped into the
  // atmosphere) and sun mu_s, unless it is current; returns true when it rendered. single:
  // sky_view.frag (the Rayleigh and Mie tables), multiple: the same with SKY_VIEW_MULTIPLE
  // (the multiple table, LutSpec::sky_view_multiple_azimuth wide).
  bool update_sky_view(const gl::Program& single, const gl::Program& multiple, double r_m, double altitude_m,
                       double mu_s, int steps);
  // Whether the sky-view table is current for that viewer and sun (update_sky_view would
  // draw nothing): the caller need not bind its programs.
  // From space a table drawn for a viewer within LutSpec::space_redraw_tolerance (its
  // radius, relative, and the sun's zenith angle) is current too (space_close).
  bool sky_view_current(double r_m, double mu_s) const {
    if (sky_tables_key_ != ms_key_ || sky_shape_ != shape_) return false;
    if (r_m == sky_r_ && mu_s == sky_mu_s_) return true;
    return r_m > params_.top_radius_m && sky_r_ > params_.top_radius_m && space_close(r_m, sky_r_, mu_s, sky_mu_s_);
  }
  // Whether two viewers outside the atmosphere are within LutSpec::space_redraw_tolerance of
  // each other (the radius relative, the sun's zenith angle in radians: its cosine changes
  // slowly near the zenith, where the ring's light still moves with the angle): what a far
  // viewer's own tables (the sky view by tangent altitude and the sun at the tangent point,
  // the volume by azimuth and impact parameter) hold barely depends on where it is, only on
  // the rays' impact parameters and the sun's cosines along them, which the lookups compute
  // from the current viewer.
  bool space_close(double r_a, double r_b, double mu_s_a, double mu_s_b) const {
    const double tol = spec_.space_redraw_tolerance;
    auto zenith = [](double mu_s) { return std::acos(std::clamp(mu_s, -1.0, 1.0)); };
    return std::abs(r_a - r_b) <= tol * r_a && std::abs(zenith(mu_s_a) - zenith(mu_s_b)) <= tol;
  }
  // Renders the aerial-perspective volume for view v (every slice: the march from the viewer
  // along each froxel's centre ray to the slice's distance), unless it is current; returns
  // true when it rendered. The program is aerial_perspective.frag.
  bool update_aerial_perspective(const gl::Program& program, const AerialView& v, int steps);
  // Binds the volume and its uniforms (lut_shade.frag) for the current program.
  void bind_aerial_perspective(const gl::Program& program) const;
  // From space, the terminator band's own volume (aerial_perspective.frag with
  // LUT_AERIAL_BAND): screen columns every LutSpec::aerial_band_pixels of a width x height
  // frame, or from afar (v.polar) columns by azimuth and impact parameter as the volume's
  // but finer; LutSpec::aerial_band_slices slices, marched only near the band. Renders it
  // unless it is current for that view, sun and frame size (from afar within
  // LutSpec::space_redraw_tolerance, as the volume; its textures follow its size);
  // returns true when it rendered. scissor: the columns that can meet the atmosphere (x, y,
  // width, height in columns), the rest are left as they are and read by no pixel.
  bool update_aerial_band(const gl::Program& program, const AerialView& v, int width, int height,
                          const glm::ivec4& scissor, int steps);
  // The band's size in columns for a width x height frame: the screen's, or from afar (polar)
  // by azimuth and impact parameter (LutSpec::aerial_band_azimuths x aerial_band_rows).
  glm::ivec2 aerial_band_size(int width, int height, bool polar) const {
    if (polar) return {spec_.aerial_band_azimuths, spec_.aerial_band_rows};
    const int b = std::max(spec_.aerial_band_pixels, 1);
    return {std::max((width + b - 1) / b, 2), std::max((height + b - 1) / b, 2)};
  }
  // Binds the band's volume in the place of the volume (the same samplers and uniforms), for
  // the band's LUT_SHADE_VOLUME.
  void bind_aerial_band(const gl::Program& program) const;
  // Binds the band's columns (whether each meets the ground, was marched, its ground's sun
  // cosine) and their size and span, for the footprint's LUT_AERIAL_BAND_CHECK.
  void bind_aerial_band_columns(const gl::Program& program) const;
  // Sets lut.glsl's uniforms on the current program and binds the textures; `steps` is the
  // program's lut_steps, multiple = atmosphere_multiple_scattering_on, uniform_nodes =
  // lut_uniform_nodes (sky rays from space).
  void bind(const gl::Program& program, int steps, bool multiple, bool uniform_nodes = false) const;
  // The same for a host's program (Renderer::bind_host_atmosphere), current: the
  // multiple-scattering table on unit ms_unit, no sky-view textures (a host marches).
  void bind_host(GLuint program, int ms_unit, int steps, bool multiple, bool shape) const;
  // Whether sync has built the multiple-scattering table (lut.glsl's uniforms are known).
  bool ready() const { return static_cast<bool>(ms_); }
  // The multiple scattering's second-order shape for what is bound next (the frame's, from
  // the options and the settings); the per-frame tables are redrawn when it changes.
  void set_shape(bool on) { shape_ = on; }
  const atmosphere::LutSpec& spec() const { return spec_; }

 private:
  void set_uniforms(const std::function<GLint(const char*)>& location, int steps, bool multiple, bool shape, int ms_unit,
                    int sky_unit, bool uniform_nodes) const;
  // The volume and the band's volume alike: whether one drawn for `drawn` is current for v
  // (the same view, or from afar within the tolerance); their pass into fbo (the three
  // volumes and the cells' image, size = columns x slices); their binding for the shade pass.
  bool volume_current(const AerialView& v, const AerialView& drawn) const;
  void draw_volume(const gl::Program& program, const AerialView& v, GLuint fbo, const gl::Texture (&volume)[3],
                   const gl::Texture& cells, const glm::ivec3& size, int steps);
  void bind_volume(const gl::Program& prog, const gl::Texture (&volume)[3], const gl::Texture& cells, float depth_m,
                   const glm::ivec3& size) const;
  atmosphere::LutSpec spec_;
  atmosphere::AtmosphereParameters params_;
  glm::vec3 mie_legendre_1_{0.0f}, mie_legendre_2_{0.0f};  // chi_1, chi_2 of the Mie phase (lut.glsl)
  bool shape_ = true, sky_shape_ = true, aerial_shape_ = true;
  gl::Texture ms_, sky_[3];
  gl::Framebuffer sky_fbo_, sky_multiple_fbo_;
  gl::VertexArray vao_;
  std::uint64_t ms_key_ = 0, sky_tables_key_ = 0;
  double sky_r_ = -1.0, sky_mu_s_ = -2.0;
  gl::Texture aerial_[3];  // rgb: Rayleigh, Mie, multiple; a: the optical depth's r, g, b
  // Per cell of four neighbouring froxel columns (the four a pixel's lookup blends, named by
  // the lower one): whether any and whether all of their centre rays meet the ground, and
  // whether their ground points straddle the terminator. The footprint variant of the shade
  // pass reads one texel a pixel instead of tracing the four rays itself.
  gl::Texture aerial_footprint_;
  gl::Framebuffer aerial_fbo_;
  std::uint64_t aerial_tables_key_ = 0;
  AerialView aerial_view_;
  // The terminator band's volume (update_aerial_band): allocated for its frame size.
  gl::Texture band_[3], band_columns_;
  gl::Framebuffer band_fbo_;
  glm::ivec2 band_size_{0};
  std::uint64_t band_tables_key_ = 0;
  bool band_shape_ = true;
  AerialView band_view_;
  glm::ivec4 band_scissor_{0};
};

}  // namespace orrery::render
