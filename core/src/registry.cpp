#include "orrery/core/registry.h"

#include <cxxabi.h>

#include <cstdlib>
#include <memory>

namespace orrery {
namespace detail {

std::string describe_entity(Entity e) {
  return "entity " + std::to_string(e.index) + "v" + std::to_string(e.generation);
}

std::string demangle(const char* name) {
  int status = 0;
  std::unique_ptr<char, void (*)(void*)> out(abi::__cxa_demangle(name, nullptr, nullptr, &status),
                                             std::free);
  return status == 0 && out ? std::string(out.get()) : std::string(name);
}

}  // namespace detail

// Generations: even = free slot, odd = alive. A handle carries the odd generation it was
// created with; destroy makes it even, create makes it odd again (a new value).
Entity Registry::create() {
  std::uint32_t index;
  if (!free_.empty()) {
    index = free_.back();
    free_.pop_back();
    ++generations_[index];
  } else {
    index = static_cast<std::uint32_t>(generations_.size());
    generations_.push_back(1);
  }
  ++alive_count_;
  return Entity{index, generations_[index]};
}

bool Registry::alive(Entity e) const {
  return e.index < generations_.size() && generations_[e.index] == e.generation &&
         (e.generation & 1u);
}

void Registry::check_alive(Entity e, const char* verb) const {
  if (!alive(e)) {
    throw ContractError(std::string(verb) + ": " + detail::describe_entity(e) +
                        (e.valid() ? " was destroyed (stale handle)" : " is the null entity"));
  }
}

void Registry::destroy(Entity e) {
  check_alive(e, "destroy");
  for (auto& [type, storage] : storages_) {
    (void)type;
    storage->erase(e.index);
    storage->changed = tick_;
  }
  ++generations_[e.index];
  free_.push_back(e.index);
  --alive_count_;
}

}  // namespace orrery
