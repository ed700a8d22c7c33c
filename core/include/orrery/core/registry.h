#pragma once
// A small ECS registry with EnTT-style verbs: create, destroy, emplace, get (throws),
// try_get (may be null), patch/replace (the only ways to write, so every write stamps
// the change tick), remove. Storages are typed and created on first use, so modules
// above core (atmosphere, terrain, render) declare their own components without core
// depending on them (see docs/decisions.md, "open component set").
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <typeindex>
#include <unordered_map>
#include <utility>
#include <vector>

#include "orrery/core/entity.h"
#include "orrery/core/error.h"

namespace orrery {

namespace detail {
std::string describe_entity(Entity e);
std::string demangle(const char* name);
}  // namespace detail

class Registry {
 public:
  Registry() = default;
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  Entity create();
  // Destroys the entity and its components. Throws ContractError for a stale handle.
  void destroy(Entity e);
  bool alive(Entity e) const;
  std::size_t size() const { return alive_count_; }

  // The clock. Every write is stamped with tick(); the Engine advances it each frame.
  Tick tick() const { return tick_; }
  Tick advance_tick() { return ++tick_; }

  template <class T>
  const T& emplace(Entity e, T value) {
    check_alive(e, "emplace");
    auto& s = storage<T>();
    if (s.slots.size() <= e.index) s.slots.resize(e.index + 1);
    if (s.slots[e.index]) {
      throw ContractError("emplace<" + type_name<T>() + ">: " + detail::describe_entity(e) +
                          " already has this component (use replace or patch)");
    }
    s.slots[e.index].emplace(Slot<T>{std::move(value), tick_});
    s.changed = tick_;
    ++s.count;
    return s.slots[e.index]->value;
  }

  template <class T>
  const T* try_get(Entity e) const {
    if (!alive(e)) return nullptr;
    const auto* s = find_storage<T>();
    if (!s || s->slots.size() <= e.index || !s->slots[e.index]) return nullptr;
    return &s->slots[e.index]->value;
  }

  template <class T>
  bool has(Entity e) const { return try_get<T>(e) != nullptr; }

  template <class T>
  const T& get(Entity e) const {
    check_alive(e, "get");
    if (const T* v = try_get<T>(e)) return *v;
    throw ContractError("get<" + type_name<T>() + ">: " + detail::describe_entity(e) +
                        " has no such component");
  }

  // Mutates a component in place and stamps it. fn receives T&.
  template <class T, class Fn>
  const T& patch(Entity e, Fn&& fn) {
    Slot<T>& slot = slot_for_write<T>(e, "patch");
    std::forward<Fn>(fn)(slot.value);
    slot.changed = tick_;
    storage<T>().changed = tick_;
    return slot.value;
  }

  template <class T>
  const T& replace(Entity e, T value) {
    return patch<T>(e, [&](T& v) { v = std::move(value); });
  }

  template <class T>
  const T& emplace_or_replace(Entity e, T value) {
    if (has<T>(e)) return replace<T>(e, std::move(value));
    return emplace<T>(e, std::move(value));
  }

  template <class T>
  void remove(Entity e) {
    check_alive(e, "remove");
    auto* s = find_storage<T>();
    if (!s || s->slots.size() <= e.index || !s->slots[e.index]) return;
    s->slots[e.index].reset();
    s->changed = tick_;
    --s->count;
  }

  // Tick of the last write to this entity's T (0 if absent).
  template <class T>
  Tick changed_tick(Entity e) const {
    if (!alive(e)) return 0;
    const auto* s = find_storage<T>();
    if (!s || s->slots.size() <= e.index || !s->slots[e.index]) return 0;
    return s->slots[e.index]->changed;
  }
  // "Changed since my last run?": true if written after tick `since` (a system's
  // last_run). The schedule advances the tick after every system it runs, so a system's
  // own writes do not retrigger it but anything written later does.
  template <class T>
  bool changed_since(Entity e, Tick since) const { return changed_tick<T>(e) > since; }
  // Tick of the last write, add or removal of any T.
  template <class T>
  Tick storage_changed_tick() const {
    const auto* s = find_storage<T>();
    return s ? s->changed : 0;
  }
  template <class T>
  bool any_changed_since(Tick since) const { return storage_changed_tick<T>() > since; }

  // Visits every live entity that has T: fn(Entity, const T&).
  template <class T, class Fn>
  void each(Fn&& fn) const {
    const auto* s = find_storage<T>();
    if (!s) return;
    for (std::uint32_t i = 0; i < s->slots.size(); ++i) {
      if (s->slots[i]) fn(Entity{i, generations_[i]}, s->slots[i]->value);
    }
  }
  template <class T>
  std::vector<Entity> entities_with() const {
    std::vector<Entity> out;
    each<T>([&](Entity e, const T&) { out.push_back(e); });
    return out;
  }
  template <class T>
  std::size_t count() const {
    const auto* s = find_storage<T>();
    return s ? s->count : 0;
  }

  template <class T>
  static std::string type_name() { return detail::demangle(typeid(T).name()); }

 private:
  template <class T>
  struct Slot {
    T value;
    Tick changed;
  };
  struct StorageBase {
    virtual ~StorageBase() = default;
    virtual void erase(std::uint32_t index) = 0;
    Tick changed = 0;
    std::size_t count = 0;
  };
  template <class T>
  struct Storage final : StorageBase {
    std::vector<std::optional<Slot<T>>> slots;
    void erase(std::uint32_t index) override {
      if (index < slots.size() && slots[index]) {
        slots[index].reset();
        --count;
      }
    }
  };

  template <class T>
  Storage<T>& storage() {
    auto& p = storages_[std::type_index(typeid(T))];
    if (!p) p = std::make_unique<Storage<T>>();
    return static_cast<Storage<T>&>(*p);
  }
  template <class T>
  const Storage<T>* find_storage() const {
    auto it = storages_.find(std::type_index(typeid(T)));
    return it == storages_.end() ? nullptr : static_cast<const Storage<T>*>(it->second.get());
  }
  template <class T>
  Storage<T>* find_storage() {
    auto it = storages_.find(std::type_index(typeid(T)));
    return it == storages_.end() ? nullptr : static_cast<Storage<T>*>(it->second.get());
  }
  template <class T>
  Slot<T>& slot_for_write(Entity e, const char* verb) {
    check_alive(e, verb);
    auto* s = find_storage<T>();
    if (!s || s->slots.size() <= e.index || !s->slots[e.index]) {
      throw ContractError(std::string(verb) + "<" + type_name<T>() + ">: " +
                          detail::describe_entity(e) + " has no such component");
    }
    return *s->slots[e.index];
  }
  void check_alive(Entity e, const char* verb) const;

  std::vector<std::uint32_t> generations_;  // per slot; odd = alive
  std::vector<std::uint32_t> free_;
  std::size_t alive_count_ = 0;
  Tick tick_ = 1;
  std::unordered_map<std::type_index, std::unique_ptr<StorageBase>> storages_;
};

}  // namespace orrery
