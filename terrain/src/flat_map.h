#pragma once
// Open-addressing hash map from 64-bit keys (never ~0) to small values; clear() keeps
// capacity. Faster than std::unordered_map for the per-frame node and vertex tables.
#include <cstdint>
#include <vector>

namespace orrery::terrain::detail {

template <class V>
class FlatMap {
 public:
  static constexpr std::uint64_t kEmpty = ~0ull;
  explicit FlatMap(std::size_t capacity = 1024) { rehash(capacity); }
  std::size_t size() const { return size_; }
  void clear() {
    if (size_ == 0) return;
    std::fill(keys_.begin(), keys_.end(), kEmpty);
    size_ = 0;
  }
  V* find(std::uint64_t key) {
    std::size_t i = slot(key);
    while (keys_[i] != kEmpty) {
      if (keys_[i] == key) return &values_[i];
      i = (i + 1) & mask_;
    }
    return nullptr;
  }
  const V* find(std::uint64_t key) const { return const_cast<FlatMap*>(this)->find(key); }
  // Returns the value slot and whether it was inserted (value-initialised) now.
  std::pair<V*, bool> insert(std::uint64_t key) {
    if ((size_ + 1) * 2 > keys_.size()) rehash(keys_.size() * 2);
    std::size_t i = slot(key);
    while (keys_[i] != kEmpty) {
      if (keys_[i] == key) return {&values_[i], false};
      i = (i + 1) & mask_;
    }
    keys_[i] = key;
    values_[i] = V{};
    ++size_;
    return {&values_[i], true};
  }
  template <class Fn>
  void each(Fn&& fn) const {
    for (std::size_t i = 0; i < keys_.size(); ++i)
      if (keys_[i] != kEmpty) fn(keys_[i], values_[i]);
  }

 private:
  std::size_t slot(std::uint64_t k) const {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return static_cast<std::size_t>(k) & mask_;
  }
  void rehash(std::size_t cap) {
    std::size_t n = 16;
    while (n < cap) n *= 2;
    std::vector<std::uint64_t> old_keys(n, kEmpty);
    std::vector<V> old_values(n);
    old_keys.swap(keys_);
    old_values.swap(values_);
    mask_ = n - 1;
    size_ = 0;
    for (std::size_t i = 0; i < old_keys.size(); ++i)
      if (old_keys[i] != kEmpty) *insert(old_keys[i]).first = old_values[i];
  }
  std::vector<std::uint64_t> keys_;
  std::vector<V> values_;
  std::size_t mask_ = 0, size_ = 0;
};

}  // namespace orrery::terrain::detail
