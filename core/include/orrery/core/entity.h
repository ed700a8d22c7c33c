#pragma once
#include <cstdint>
#include <functional>

namespace orrery {

// An entity handle: slot index plus generation. Destroying an entity bumps its slot's
// generation, so an old handle can never alias a new entity (it fails loudly instead).
struct Entity {
  std::uint32_t index = UINT32_MAX;
  std::uint32_t generation = 0;

  constexpr bool valid() const { return index != UINT32_MAX; }
  friend constexpr bool operator==(Entity, Entity) = default;
};

inline constexpr Entity null_entity{};

// Change ticks: the registry's clock, advanced once per frame and on demand. Every write
// stamps the component with the current tick.
using Tick = std::uint64_t;

}  // namespace orrery

template <>
struct std::hash<orrery::Entity> {
  std::size_t operator()(orrery::Entity e) const noexcept {
    return (static_cast<std::size_t>(e.generation) << 32) ^ e.index;
  }
};
