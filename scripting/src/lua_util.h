#pragma once
// Internal helpers for the Lua binding (never in a public header: no Lua types there).
// Lua is Debian's C++-compiled build, so lua_error unwinds C++ frames with an exception
// and destructors run. C++ exceptions must still not cross Lua frames untranslated:
// every C function goes through `guarded`, which turns orrery::Error, ContractError and
// std::exception into a Lua error that names the script's file and line.
#include <lua.hpp>

#include <cmath>
#include <exception>
#include <string>
#include <vector>

#include "orrery/core/error.h"

namespace orrery::scripting::lua {

// "file:line" of the innermost Lua function on the stack (the script that called us).
std::string where(lua_State* L);

// Raises a Lua error "<message> (<file:line>)". Never returns.
[[noreturn]] void raise(lua_State* L, const std::string& message);

// Formats a number for messages: integers without a fraction, others with %.9g.
std::string format_number(double v);

// Readable one-line/multi-line rendering of the value at idx (tables sorted, nested,
// cycles marked), as the console prints it.
std::string repr(lua_State* L, int idx, int max_depth = 4);

// Argument helpers raising errors that name the function and argument.
double check_finite(lua_State* L, int idx, const char* what);
std::string check_string(lua_State* L, int idx, const char* what);

// Reads {x, y, z} (or {x=, y=, z=}) at idx into out. Raises on anything else.
struct Vec3 {
  double x, y, z;
};
Vec3 check_vec3(lua_State* L, int idx, const char* what);
void push_vec3(lua_State* L, double x, double y, double z);

// Sorted string keys of the table at idx (for error messages and completion).
std::vector<std::string> string_keys(lua_State* L, int idx);

template <lua_CFunction F>
int guarded(lua_State* L) {
  // Errors raised by lua_error inside F pass through (they are Lua's own exception type);
  // only foreign C++ exceptions are translated. The message is copied out of the
  // exception before raising, because raising unwinds this frame.
  std::string message;
  try {
    return F(L);
  } catch (const orrery::Error& e) {
    message = e.what();
  } catch (const orrery::ContractError& e) {
    message = e.what();
  } catch (const std::bad_alloc&) {
    message = "out of memory";
  } catch (const std::exception& e) {
    message = std::string("internal error: ") + e.what();
  }
  raise(L, message);
}

}  // namespace orrery::scripting::lua
