#pragma once
// Property tables: for every API object type, its fields with type, unit, valid range and
// documentation. One table validates writes, answers help() and feeds tab completion, so
// the three can never disagree. Internal to scripting/.
#include <lua.hpp>

#include <functional>
#include <string>
#include <vector>

#include "orrery/core/entity.h"

namespace orrery::scripting {

enum class PropType { number, integer, boolean, string, vec3, choice, object };

struct Property {
  std::string name;
  PropType type = PropType::number;
  std::string unit;  // "m", "deg", "" (dimensionless)
  double min = 0, max = 0;
  std::string doc;
  bool writable = true;
  std::vector<std::string> choices;                     // PropType::choice
  std::function<void(lua_State*, Entity)> get;          // pushes the current value
  std::function<void(lua_State*, Entity, int idx)> set;  // value at idx, already validated

  std::string range_text() const;  // "[0.01, 179] deg", "one of paper, corrected"
};

struct Method {
  std::string name, signature, doc;
};

struct ObjectType {
  std::string name;  // "camera"
  std::string doc;
  std::vector<Property> properties;
  std::vector<Method> methods;  // implemented in the type's methods table (C++ or prelude)

  const Property* find(const std::string& field) const;
  std::vector<std::string> field_names() const;  // properties then methods, sorted
  std::string help() const;
};

// Checks the value at idx against p: type, finiteness, range, choices. Raises a Lua error
// "<owner>.<field> = <value> is outside [lo, hi] unit (file:line)".
void validate(lua_State* L, const std::string& owner, const Property& p, int idx);

// Entity userdata: a generation-checked handle plus its type.
struct Handle {
  Entity entity;
  const ObjectType* type;
};

// Creates (once) the metatable of type t: __index/__newindex through the property table,
// __tostring, __eq; its "__methods" table holds the methods.
void register_type(lua_State* L, const ObjectType& t,
                   const std::vector<std::pair<std::string, lua_CFunction>>& methods);
void push_handle(lua_State* L, Entity e, const ObjectType& t);
// The handle at idx if it is one (of type t when t is given), else nullptr.
Handle* to_handle(lua_State* L, int idx, const ObjectType* t = nullptr);
// Same, raising "<what> must be a <type>" otherwise, and "stale handle" when destroyed.
Handle& check_handle(lua_State* L, int idx, const ObjectType& t, const char* what);
// Pushes the methods table of type t (for the prelude to add Lua methods).
void push_methods_table(lua_State* L, const ObjectType& t);
// Applies every key of the table at idx as a property write (obj:set{...}, constructors).
void set_fields(lua_State* L, Entity e, const ObjectType& t, int table_idx);

}  // namespace orrery::scripting
