#pragma once
// A stable 64-bit content hash (FNV-1a) for cache keys. Stable across runs and
// machines of the same endianness; not cryptographic.
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <type_traits>

namespace orrery {

class Hasher {
 public:
  Hasher& bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h_ ^= p[i];
      h_ *= 0x100000001b3ULL;
    }
    return *this;
  }
  Hasher& str(std::string_view s) {
    std::uint64_t n = s.size();
    bytes(&n, sizeof n);
    return bytes(s.data(), s.size());
  }
  template <class T>
    requires std::is_arithmetic_v<T>
  Hasher& value(T v) {
    if constexpr (std::is_floating_point_v<T>) {
      if (v == T(0)) v = T(0);  // -0 and +0 hash alike
    }
    return bytes(&v, sizeof v);
  }
  std::uint64_t digest() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

}  // namespace orrery
