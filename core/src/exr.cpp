// A minimal OpenEXR writer: one part, scanlines, no compression, 32-bit float A, B, G, R
// (channels in the alphabetical order the format requires). Enough for HDR read-back of
// orrery.render{out = "x.exr"}; any EXR reader opens it.
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "orrery/core/error.h"
#include "orrery/core/file_util.h"
#include "orrery/core/image.h"

namespace orrery {

namespace {
struct Bytes {
  std::vector<std::uint8_t> v;
  void raw(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    v.insert(v.end(), b, b + n);
  }
  void i32(std::int32_t x) { raw(&x, 4); }  // EXR is little-endian, as is this machine
  void u64(std::uint64_t x) { raw(&x, 8); }
  void f32(float x) { raw(&x, 4); }
  void str(const char* s) { raw(s, std::strlen(s) + 1); }
  void attr(const char* name, const char* type, std::int32_t size) {
    str(name);
    str(type);
    i32(size);
  }
};
}  // namespace

void write_exr(const std::filesystem::path& path, const ImageF& img) {
  if (img.width <= 0 || img.height <= 0 ||
      img.rgba.size() != static_cast<std::size_t>(img.width) * img.height * 4)
    throw Error("write_exr: invalid image for " + path.string());
  const char* channels[] = {"A", "B", "G", "R"};
  const int source_channel[] = {3, 2, 1, 0};
  Bytes b;
  b.i32(20000630);  // magic
  b.i32(2);         // version 2, single-part scanline
  b.attr("channels", "chlist", 4 * (2 + 16) + 1);
  for (const char* c : channels) {
    b.str(c);
    b.i32(2);  // FLOAT
    std::uint8_t linear_and_reserved[4] = {0, 0, 0, 0};
    b.raw(linear_and_reserved, 4);
    b.i32(1);
    b.i32(1);
  }
  b.raw("", 1);
  b.attr("compression", "compression", 1);
  b.raw("", 1);  // NO_COMPRESSION
  for (const char* window : {"dataWindow", "displayWindow"}) {
    b.attr(window, "box2i", 16);
    b.i32(0);
    b.i32(0);
    b.i32(img.width - 1);
    b.i32(img.height - 1);
  }
  b.attr("lineOrder", "lineOrder", 1);
  b.raw("", 1);  // INCREASING_Y
  b.attr("pixelAspectRatio", "float", 4);
  b.f32(1.0f);
  b.attr("screenWindowCenter", "v2f", 8);
  b.f32(0.0f);
  b.f32(0.0f);
  b.attr("screenWindowWidth", "float", 4);
  b.f32(1.0f);
  b.raw("", 1);  // end of header
  const std::size_t line_bytes = static_cast<std::size_t>(img.width) * 4 * 4;
  std::uint64_t offset = b.v.size() + 8ull * img.height;
  for (int y = 0; y < img.height; ++y) {
    b.u64(offset);
    offset += 8 + line_bytes;
  }
  for (int y = 0; y < img.height; ++y) {
    b.i32(y);
    b.i32(static_cast<std::int32_t>(line_bytes));
    for (int c = 0; c < 4; ++c)
      for (int x = 0; x < img.width; ++x)
        b.f32(img.rgba[(static_cast<std::size_t>(y) * img.width + x) * 4 + source_channel[c]]);
  }
  write_file_atomic(path, std::span<const std::uint8_t>(b.v.data(), b.v.size()));
}

}  // namespace orrery
