#include "orrery/core/image.h"

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include "orrery/core/error.h"
#include "orrery/core/file_util.h"

namespace orrery {

float linear_to_srgb(float x) {
  x = std::clamp(x, 0.0f, 1.0f);
  return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

float srgb_to_linear(float s) {
  s = std::clamp(s, 0.0f, 1.0f);
  return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f);
}

Image8 to_srgb8(const ImageF& in) {
  Image8 out;
  out.width = in.width;
  out.height = in.height;
  out.channels = 4;
  out.data.resize(static_cast<std::size_t>(in.width) * in.height * 4);
  for (std::size_t i = 0; i < out.data.size(); ++i) {
    float v = in.rgba[i];
    if (!std::isfinite(v)) v = 0.0f;
    float s = (i % 4 == 3) ? std::clamp(v, 0.0f, 1.0f) : linear_to_srgb(v);
    out.data[i] = static_cast<std::uint8_t>(std::lround(s * 255.0f));
  }
  return out;
}

static void append_bytes(void* ctx, void* data, int size) {
  auto* v = static_cast<std::vector<std::uint8_t>*>(ctx);
  auto* p = static_cast<std::uint8_t*>(data);
  v->insert(v->end(), p, p + size);
}

void write_png(const std::filesystem::path& path, const Image8& image) {
  if (image.width <= 0 || image.height <= 0 || image.channels < 1 || image.channels > 4 ||
      image.data.size() != static_cast<std::size_t>(image.width) * image.height * image.channels)
    throw Error("write_png '" + path.string() + "': invalid image " + std::to_string(image.width) +
                "x" + std::to_string(image.height) + "x" + std::to_string(image.channels));
  std::vector<std::uint8_t> bytes;
  if (!stbi_write_png_to_func(append_bytes, &bytes, image.width, image.height, image.channels,
                              image.data.data(), image.width * image.channels))
    throw Error("write_png '" + path.string() + "': PNG encoding failed");
  write_file_atomic(path, bytes);
}

Image8 read_image8(const std::filesystem::path& path, int want) {
  auto bytes = read_file_bytes(path);
  int w = 0, h = 0, n = 0;
  stbi_uc* px = stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &n, want);
  if (!px)
    throw Error("cannot decode image '" + path.string() + "': " + stbi_failure_reason());
  Image8 img;
  img.width = w;
  img.height = h;
  img.channels = want ? want : n;
  img.data.assign(px, px + static_cast<std::size_t>(w) * h * img.channels);
  stbi_image_free(px);
  return img;
}

Image16 read_png16(const std::filesystem::path& path) {
  auto bytes = read_file_bytes(path);
  static const std::uint8_t sig[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  if (bytes.size() < 33 || std::memcmp(bytes.data(), sig, 8) != 0)
    throw Error("'" + path.string() + "' is not a PNG file (bad signature)");
  // IHDR: bit depth at byte 24, colour type at 25.
  int depth = bytes[24], colour = bytes[25];
  if (depth != 16 || colour != 0)
    throw Error("'" + path.string() + "' is a PNG with bit depth " + std::to_string(depth) +
                " and colour type " + std::to_string(colour) +
                "; a DEM must be 16-bit grayscale (depth 16, colour type 0)");
  int w = 0, h = 0, n = 0;
  stbi_us* px = stbi_load_16_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &n, 1);
  if (!px)
    throw Error("cannot decode PNG '" + path.string() + "': " + stbi_failure_reason() +
                " (truncated or corrupt?)");
  Image16 img;
  img.width = w;
  img.height = h;
  img.data.assign(px, px + static_cast<std::size_t>(w) * h);
  stbi_image_free(px);
  return img;
}

void write_float_image(const std::filesystem::path& path, const ImageF& image) {
  std::vector<std::uint8_t> bytes(12 + image.rgba.size() * sizeof(float));
  std::memcpy(bytes.data(), "ORRF", 4);
  std::int32_t wh[2] = {image.width, image.height};
  std::memcpy(bytes.data() + 4, wh, 8);
  std::memcpy(bytes.data() + 12, image.rgba.data(), image.rgba.size() * sizeof(float));
  write_file_atomic(path, bytes);
}

}  // namespace orrery
