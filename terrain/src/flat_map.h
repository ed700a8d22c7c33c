#pragma once
// Open-addressing hash map from 64-bit keys to small values; clear() keeps capacity and
// costs O(1). Key and value share a slot (one cache miss per probe), and the hash can keep
// related keys together (siblings of a quadtree node land in one cache line).
#include <algorithm>
#include <cstdint>
#include <vector>

namespace orrery::terrain::detail {

struct MixHash {
  std::uint64_t operator()(std::uint64_t k) const {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return k;
  }
};

template <class V, class Hash = MixHash>
class FlatMap {
 public:
  explicit FlatMap(std::size_t capacity = 1024) { rehash(capacity); }
  std::size_t size() const { return size_; }
  // O(1): a slot is live only while its generation is the map's (the padding after the
  // key holds it), so evicting a large cache costs no pass over its memory.
  void clear() {
    if (size_ == 0) return;
    size_ = 0;
    if (++gen_ == 0) {  // wrapped: really empty every slot once
      for (auto& s : slots_) s.gen = 0;
      gen_ = 1;
    }
  }
  V* find(std::uint64_t key) {
    std::size_t i = Hash{}(key) & mask_;
    while (slots_[i].gen == gen_) {
      if (slots_[i].key == key) return &slots_[i].value;
      i = (i + 1) & mask_;
    }
    return nullptr;
  }
  const V* find(std::uint64_t key) const { return const_cast<FlatMap*>(this)->find(key); }
  // Asks for key's first slot ahead of a find() or insert(): a caller that knows a batch of
  // keys prefetches them all first, and their cache misses overlap instead of queueing.
  void prefetch(std::uint64_t key) const { __builtin_prefetch(&slots_[Hash{}(key) & mask_]); }
  // Returns the value slot and whether it was inserted (value-initialised) now.
  std::pair<V*, bool> insert(std::uint64_t key) {
    if ((size_ + 1) * 2 > slots_.size()) rehash(slots_.size() * 2);
    std::size_t i = Hash{}(key) & mask_;
    while (slots_[i].gen == gen_) {
      if (slots_[i].key == key) return {&slots_[i].value, false};
      i = (i + 1) & mask_;
    }
    slots_[i].key = key;
    slots_[i].gen = gen_;
    slots_[i].value = V{};
    ++size_;
    return {&slots_[i].value, true};
  }
  template <class Fn>
  void each(Fn&& fn) const {
    for (const auto& s : slots_)
      if (s.gen == gen_) fn(s.key, s.value);
  }

 private:
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t gen = 0;  // live iff == the map's gen_ (>= 1)
    V value{};
  };
  void rehash(std::size_t cap) {
    std::size_t n = 16;
    while (n < cap) n *= 2;
    std::vector<Slot> old(n);
    old.swap(slots_);
    const std::uint32_t old_gen = gen_;
    gen_ = 1;
    mask_ = n - 1;
    size_ = 0;
    for (const auto& s : old)
      if (s.gen == old_gen) *insert(s.key).first = s.value;
  }
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
  std::uint32_t gen_ = 1;
};

}  // namespace orrery::terrain::detail
