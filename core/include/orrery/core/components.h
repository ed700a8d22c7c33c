#pragma once
// Core components. Modules above core add their own (AtmosphereComponent in
// atmosphere/, TerrainComponent in terrain/); the registry stores any type.
// Frame conventions (shared with Lua, see docs/conventions.md): the planet-centred
// frame has +Z through the north pole, +X through (lat 0, lon 0), +Y through
// (lat 0, lon 90 E); metres.
#include <string>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "orrery/core/entity.h"
#include "orrery/core/planets.h"

namespace orrery {

// Double precision on the CPU; the GPU only sees camera-relative floats.
struct Transform {
  glm::dvec3 position_m{0.0};
  glm::dquat orientation{1.0, 0.0, 0.0, 0.0};  // body-to-world rotation
};

struct Planet {
  std::string name;            // unique within an engine: "earth", "earth#2", "mars"
  std::string preset;          // preset it came from ("earth", "mars", "custom")
  double reference_radius_m = planets::kEarthRadiusM;  // sea level / areoid; alt_m is measured from here
};

struct Camera {
  double fov_y_deg = 60.0;     // vertical field of view
  double near_m = 0.1;         // reversed-Z float depth: far plane at infinity
};

struct Sun {
  glm::dvec3 direction{0.0, 0.0, 1.0};  // unit vector towards the sun, world frame
};

// Singleton scene settings (one entity carries it; Engine::settings_entity()). The
// atmosphere's quality settings (Eq. 8 form, table mapping and sizes) are its own
// component on the same entity (atmosphere/quality.h).
struct SceneSettings {
  Entity active_camera = null_entity;
  Entity active_planet = null_entity;
  Entity sun = null_entity;
  double exposure = 10.0;          // render-time only
  // Auto exposure (render-time only): the exposure follows the frame's geometric-mean
  // luminance, adapting with time constant exposure_adaptation_s of simulation time (0:
  // at once); `exposure` is then unused. Off by default (headless runs stay fixed); the
  // viewer turns it on.
  bool auto_exposure = false;
  double exposure_adaptation_s = 0.5;
  double terrain_pixel_error = 1.0;
  // The renderer's atmosphere method unless its options name one (render::RendererOptions):
  // "lut" (the default: per-frame sky-view and aerial-perspective tables with multiple
  // scattering), "tables" (the paper's precomputed 3D table; the atmosphere system builds
  // it only while this names it or a consumer asks), "raymarch-fragment",
  // "raymarch-vertex" or "none"; and the lut method's multiple scattering.
  std::string atmosphere_method = "lut";
  bool multiple_scattering = true;
  // The lut method's multiple scattering with its second order's angular shape (true), or
  // Hillaire's isotropic closure (false: faster). A renderer built with
  // RendererOptions::lut.multiple_scattering_shape = false never draws the shape.
  bool multiple_scattering_shape = true;
};

}  // namespace orrery
