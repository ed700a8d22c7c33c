#pragma once
// Surface colour (issue 5 "Surface colour"): linear albedo from an equirectangular sRGB
// image (sRGB-decoded once at load) or from a palette driven by elevation and slope.
#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "orrery/terrain/elevation.h"

namespace orrery::terrain {

enum class Palette { earth, mars };

class AlbedoSource {
 public:
  // Any equirectangular RGB(A) image; lon_left_deg is the longitude of the left edge
  // (-180 for Blue Marble, xplanet and mars_albedo.png). Throws orrery::Error.
  static AlbedoSource from_image(const std::filesystem::path& path, double lon_left_deg = -180.0);
  static AlbedoSource from_palette(Palette palette);

  // Linear albedo in [0, 1]. slope = tan of the ground's inclination (palette only).
  glm::vec3 sample(double lat_deg, double lon_deg, double elevation_m, double slope) const;
  bool has_image() const { return width_ > 0; }
  const std::string& description() const { return description_; }
  // The decoded image for a renderer that samples per fragment: linear RGB floats, rows
  // from the north; pixel centres at lon = lon_left + (i + 0.5) * 360 / width.
  int width() const { return width_; }
  int height() const { return height_; }
  double lon_left_deg() const { return lon_left_deg_; }
  const std::vector<float>& linear_rgb() const { return rgb_; }

 private:
  int width_ = 0, height_ = 0;
  double lon_left_deg_ = -180.0;
  std::vector<float> rgb_;
  Palette palette_ = Palette::earth;
  std::string description_;
};

}  // namespace orrery::terrain
