#include "properties.h"

#include <algorithm>

#include "host_impl.h"
#include "lua_util.h"
#include "orrery/core/registry.h"

namespace orrery::scripting {

std::string Property::range_text() const {
  std::string u = unit.empty() ? "" : " " + unit;
  switch (type) {
    case PropType::number:
    case PropType::integer:
      if (!writable) return std::string(type == PropType::integer ? "an integer" : "a number") + u;
      return "[" + lua::format_number(min) + ", " + lua::format_number(max) + "]" + u;
    case PropType::boolean: return "true or false";
    case PropType::string: return "a string";
    case PropType::vec3: return "{x, y, z}" + u;
    case PropType::object: return "an object";
    case PropType::choice: {
      std::string s = "one of ";
      for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + choices[i];
      return s;
    }
  }
  return "";
}

const Property* ObjectType::find(const std::string& field) const {
  for (const auto& p : properties)
    if (p.name == field) return &p;
  return nullptr;
}

std::vector<std::string> ObjectType::field_names() const {
  std::vector<std::string> out;
  for (const auto& p : properties) out.push_back(p.name);
  for (const auto& m : methods) out.push_back(m.name);
  std::sort(out.begin(), out.end());
  return out;
}

std::string ObjectType::help() const {
  std::string s = name + ": " + doc + "\n";
  if (!properties.empty()) s += "fields:\n";
  for (const auto& p : properties) {
    std::string head = "  " + p.name;
    head.resize(std::max<std::size_t>(head.size() + 1, 18), ' ');
    s += head + p.range_text() + (p.writable ? "" : " (read-only)") + "  " + p.doc + "\n";
  }
  if (!methods.empty()) s += "methods:\n";
  for (const auto& m : methods) s += "  " + m.signature + "  " + m.doc + "\n";
  return s;
}

namespace {

std::string value_text(lua_State* L, int idx) { return lua::repr(L, idx, 2); }

[[noreturn]] void bad_value(lua_State* L, const std::string& owner, const Property& p, int idx,
                            const std::string& why) {
  lua::raise(L, owner + "." + p.name + " = " + value_text(L, idx) + " " + why);
}

std::string near_names(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

}  // namespace

void validate(lua_State* L, const std::string& owner, const Property& p, int idx) {
  idx = lua_absindex(L, idx);
  if (!p.writable) lua::raise(L, owner + "." + p.name + " is read-only");
  switch (p.type) {
    case PropType::number:
    case PropType::integer: {
      if (lua_type(L, idx) != LUA_TNUMBER)
        bad_value(L, owner, p, idx, std::string("is a ") + luaL_typename(L, idx) +
                                        ", expected a number in " + p.range_text());
      double v = lua_tonumber(L, idx);
      if (!std::isfinite(v)) bad_value(L, owner, p, idx, "is not finite; valid: " + p.range_text());
      if (p.type == PropType::integer && v != std::floor(v))
        bad_value(L, owner, p, idx, "is not an integer; valid: " + p.range_text());
      if (v < p.min || v > p.max) bad_value(L, owner, p, idx, "is outside " + p.range_text());
      return;
    }
    case PropType::boolean:
      if (!lua_isboolean(L, idx)) bad_value(L, owner, p, idx, "is not true or false");
      return;
    case PropType::string:
      if (lua_type(L, idx) != LUA_TSTRING) bad_value(L, owner, p, idx, "is not a string");
      return;
    case PropType::choice: {
      if (lua_type(L, idx) == LUA_TSTRING) {
        std::string s = lua_tostring(L, idx);
        if (std::find(p.choices.begin(), p.choices.end(), s) != p.choices.end()) return;
      }
      bad_value(L, owner, p, idx, "is not " + p.range_text());
    }
    case PropType::vec3: {
      std::string what = owner + "." + p.name;
      lua::check_vec3(L, idx, what.c_str());
      return;
    }
    case PropType::object: return;  // the setter checks
  }
}

namespace {

std::string metatable_name(const ObjectType& t) { return "orrery." + t.name; }

// Raises for a handle whose entity was destroyed.
void check_alive(lua_State* L, const Handle& h) {
  if (!host_of(L).engine.registry().alive(h.entity))
    lua::raise(L, h.type->name + " (entity " + std::to_string(h.entity.index) + "v" +
                      std::to_string(h.entity.generation) +
                      ") was destroyed; this handle is stale");
}

int handle_index(lua_State* L) {
  Handle* h = to_handle(L, 1);
  std::string key = lua_type(L, 2) == LUA_TSTRING ? lua_tostring(L, 2) : "";
  check_alive(L, *h);
  if (const Property* p = h->type->find(key)) {
    p->get(L, h->entity);
    return 1;
  }
  lua_getmetatable(L, 1);
  lua_getfield(L, -1, "__methods");
  lua_pushvalue(L, 2);
  if (lua_rawget(L, -2) != LUA_TNIL) return 1;
  lua::raise(L, h->type->name + " has no field '" + key + "'; fields: " + near_names(h->type->field_names()));
}

int handle_newindex(lua_State* L) {
  Handle* h = to_handle(L, 1);
  check_alive(L, *h);
  std::string key = lua_type(L, 2) == LUA_TSTRING ? lua_tostring(L, 2) : "";
  const Property* p = h->type->find(key);
  if (!p)
    lua::raise(L, h->type->name + " has no field '" + key + "'; fields: " + near_names(h->type->field_names()));
  validate(L, h->type->name, *p, 3);
  p->set(L, h->entity, 3);
  return 0;
}

int handle_tostring(lua_State* L) {
  Handle* h = to_handle(L, 1);
  if (!host_of(L).engine.registry().alive(h->entity)) {
    lua_pushfstring(L, "%s (destroyed)", h->type->name.c_str());
    return 1;
  }
  std::string s = h->type->name + "{";
  bool first = true;
  for (const auto& p : h->type->properties) {
    if (p.type == PropType::object) continue;
    p.get(L, h->entity);
    s += (first ? "" : ", ") + p.name + " = " + lua::repr(L, -1, 1);
    lua_pop(L, 1);
    first = false;
  }
  s += "}";
  lua_pushlstring(L, s.data(), s.size());
  return 1;
}

int handle_eq(lua_State* L) {
  Handle* a = to_handle(L, 1);
  Handle* b = to_handle(L, 2);
  lua_pushboolean(L, a && b && a->entity == b->entity && a->type == b->type);
  return 1;
}

int handle_set(lua_State* L) {
  Handle* h = to_handle(L, 1);
  if (!h) lua::raise(L, "set: call it as object:set{field = value, ...}");
  check_alive(L, *h);
  set_fields(L, h->entity, *h->type, 2);
  lua_settop(L, 1);
  return 1;
}

}  // namespace

void register_type(lua_State* L, const ObjectType& t,
                   const std::vector<std::pair<std::string, lua_CFunction>>& methods) {
  if (!luaL_newmetatable(L, metatable_name(t).c_str())) {
    lua_pop(L, 1);
    return;
  }
  lua_pushlightuserdata(L, const_cast<ObjectType*>(&t));
  lua_setfield(L, -2, "__orrery_type");
  lua_pushcfunction(L, lua::guarded<handle_index>);
  lua_setfield(L, -2, "__index");
  lua_pushcfunction(L, lua::guarded<handle_newindex>);
  lua_setfield(L, -2, "__newindex");
  lua_pushcfunction(L, lua::guarded<handle_tostring>);
  lua_setfield(L, -2, "__tostring");
  lua_pushcfunction(L, handle_eq);
  lua_setfield(L, -2, "__eq");
  lua_pushstring(L, t.name.c_str());
  lua_setfield(L, -2, "__name");
  lua_pushliteral(L, "locked");
  lua_setfield(L, -2, "__metatable");
  lua_newtable(L);
  lua_pushcfunction(L, lua::guarded<handle_set>);
  lua_setfield(L, -2, "set");
  for (const auto& [name, fn] : methods) {
    lua_pushcfunction(L, fn);
    lua_setfield(L, -2, name.c_str());
  }
  // help(cam.activate) finds the method's doc like any API function's.
  lua_getfield(L, LUA_REGISTRYINDEX, "orrery.docs");
  if (lua_istable(L, -1)) {
    for (const auto& m : t.methods) {
      lua_getfield(L, -2, m.name.c_str());
      if (lua_isfunction(L, -1)) {
        std::string text = m.signature + "\n  " + m.doc + "\n";
        lua_pushstring(L, text.c_str());
        lua_rawset(L, -3);
      } else {
        lua_pop(L, 1);
      }
    }
  }
  lua_pop(L, 1);
  lua_setfield(L, -2, "__methods");
  lua_pop(L, 1);
}

void push_handle(lua_State* L, Entity e, const ObjectType& t) {
  auto* h = static_cast<Handle*>(lua_newuserdatauv(L, sizeof(Handle), 0));
  h->entity = e;
  h->type = &t;
  luaL_setmetatable(L, metatable_name(t).c_str());
}

Handle* to_handle(lua_State* L, int idx, const ObjectType* t) {
  if (lua_type(L, idx) != LUA_TUSERDATA || !lua_getmetatable(L, idx)) return nullptr;
  lua_getfield(L, -1, "__orrery_type");
  auto* type = static_cast<const ObjectType*>(lua_touserdata(L, -1));
  lua_pop(L, 2);
  if (!type || (t && type != t)) return nullptr;
  return static_cast<Handle*>(lua_touserdata(L, idx));
}

Handle& check_handle(lua_State* L, int idx, const ObjectType& t, const char* what) {
  Handle* h = to_handle(L, idx, &t);
  if (!h) lua::raise(L, std::string(what) + " must be a " + t.name + ", got " + luaL_typename(L, idx));
  check_alive(L, *h);
  return *h;
}

void push_methods_table(lua_State* L, const ObjectType& t) {
  luaL_getmetatable(L, metatable_name(t).c_str());
  lua_getfield(L, -1, "__methods");
  lua_remove(L, -2);
}

void set_fields(lua_State* L, Entity e, const ObjectType& t, int table_idx) {
  table_idx = lua_absindex(L, table_idx);
  if (!lua_istable(L, table_idx))
    lua::raise(L, t.name + ": expected a table of fields, got " + luaL_typename(L, table_idx));
  // In the order of the property table, so dependent fields (position before look_at)
  // apply predictably; unknown keys are errors, not silently ignored.
  for (const auto& key : lua::string_keys(L, table_idx)) {
    if (!t.find(key))
      lua::raise(L, t.name + " has no field '" + key + "'; fields: " + near_names(t.field_names()));
  }
  lua_pushnil(L);
  while (lua_next(L, table_idx)) {
    lua_pop(L, 1);
    if (lua_type(L, -1) != LUA_TSTRING)
      lua::raise(L, t.name + ": field names must be strings, got " + lua::repr(L, -1));
  }
  for (const auto& p : t.properties) {
    if (lua_getfield(L, table_idx, p.name.c_str()) != LUA_TNIL) {
      validate(L, t.name, p, -1);
      p.set(L, e, lua_gettop(L));
    }
    lua_pop(L, 1);
  }
}

}  // namespace orrery::scripting
