#include "orrery/terrain/albedo.h"

#include <algorithm>
#include <cmath>

#include "orrery/core/error.h"
#include "orrery/core/image.h"

namespace orrery::terrain {

AlbedoSource AlbedoSource::from_image(const std::filesystem::path& path, double lon_left_deg) {
  Image8 img = read_image8(path, 3);
  if (img.width < 2 || img.height < 1 || img.width != 2 * img.height)
    throw Error("albedo image '" + path.string() + "' is " + std::to_string(img.width) + "x" +
                std::to_string(img.height) + "; an equirectangular map must be W x W/2");
  AlbedoSource a;
  a.width_ = img.width;
  a.height_ = img.height;
  a.lon_left_deg_ = lon_left_deg;
  float lut[256];
  for (int i = 0; i < 256; ++i) lut[i] = srgb_to_linear(i / 255.0f);
  a.rgb_.resize(img.data.size());
  for (std::size_t i = 0; i < img.data.size(); ++i) a.rgb_[i] = lut[img.data[i]];
  a.description_ = "image " + path.string();
  return a;
}

AlbedoSource AlbedoSource::from_palette(Palette p) {
  AlbedoSource a;
  a.palette_ = p;
  a.description_ = p == Palette::earth ? "palette (Earth, by elevation and slope)"
                                       : "palette (Mars, by elevation and slope)";
  return a;
}

glm::vec3 AlbedoSource::sample(double lat_deg, double lon_deg, double h, double slope) const {
  if (width_ > 0) {
    // Bilinear on cell centres, wrapped in longitude, clamped at the poles.
    double x = (lon_deg - lon_left_deg_) / 360.0 * width_ - 0.5;
    double y = (90.0 - lat_deg) / 180.0 * height_ - 0.5;
    x -= std::floor(x / width_) * width_;
    y = std::clamp(y, 0.0, height_ - 1.0);
    int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    double fx = x - x0, fy = y - y0;
    int x1 = (x0 + 1) % width_, y1 = std::min(y0 + 1, height_ - 1);
    x0 %= width_;
    auto px = [&](int i, int j, int c) {
      return rgb_[(static_cast<std::size_t>(j) * width_ + i) * 3 + c];
    };
    glm::vec3 out;
    for (int c = 0; c < 3; ++c) {
      double top = px(x0, y0, c) + fx * (px(x1, y0, c) - px(x0, y0, c));
      double bot = px(x0, y1, c) + fx * (px(x1, y1, c) - px(x0, y1, c));
      out[c] = static_cast<float>(top + fy * (bot - top));
    }
    return out;
  }
  double rock = std::clamp(slope * 1.5, 0.0, 1.0);
  if (palette_ == Palette::mars) {
    glm::vec3 low(0.16f, 0.08f, 0.05f), high(0.30f, 0.17f, 0.10f), cliff(0.10f, 0.07f, 0.06f);
    float t = static_cast<float>(std::clamp((h + 8000.0) / 29000.0, 0.0, 1.0));
    glm::vec3 c = low + t * (high - low);
    c += static_cast<float>(rock) * (cliff - c);
    if (std::abs(lat_deg) > 82.0) c = glm::vec3(0.7f);  // polar caps
    return c;
  }
  if (h < 0.0) return {0.01f, 0.03f, 0.08f};  // ocean
  glm::vec3 grass(0.06f, 0.12f, 0.04f), dry(0.25f, 0.20f, 0.12f), stone(0.18f, 0.17f, 0.16f);
  float t = static_cast<float>(std::clamp(h / 2500.0, 0.0, 1.0));
  glm::vec3 c = grass + t * (dry - grass);
  c += static_cast<float>(rock) * (stone - c);
  double snow_line = 4500.0 * std::cos(lat_deg * 3.14159265358979 / 180.0);
  if (h > snow_line && slope < 0.7) c = glm::vec3(0.8f);
  return c;
}

}  // namespace orrery::terrain
