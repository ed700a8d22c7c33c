#include "lua_util.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <set>

namespace orrery::scripting::lua {

std::string where(lua_State* L) {
  lua_Debug ar;
  // Innermost Lua function that is not the API's own Lua half (chunk "=[orrery]").
  for (int level = 0; lua_getstack(L, level, &ar); ++level) {
    if (!lua_getinfo(L, "Sl", &ar)) break;
    if (ar.currentline > 0 && std::strcmp(ar.short_src, "[orrery]") != 0)
      return std::string(ar.short_src) + ":" + std::to_string(ar.currentline);
  }
  return "";  // only the API's own frames (e.g. after a tail call)
}

void raise(lua_State* L, const std::string& message) {
  std::string w = where(L);
  std::string full = w.empty() ? message : message + " (" + w + ")";
  lua_pushlstring(L, full.data(), full.size());
  lua_error(L);
  std::terminate();  // lua_error never returns
}

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.9g", v);
  }
  return buf;
}

namespace {

bool is_identifier(const std::string& s) {
  static const std::set<std::string> reserved = {
      "and", "break", "do", "else", "elseif", "end", "false", "for", "function", "goto", "if",
      "in", "local", "nil", "not", "or", "repeat", "return", "then", "true", "until", "while"};
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return !reserved.count(s);
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 32 || c == 127) {
          char b[8];
          std::snprintf(b, sizeof b, "\\%d", c);
          out += b;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

std::string scalar(lua_State* L, int idx) {
  switch (lua_type(L, idx)) {
    case LUA_TNIL: return "nil";
    case LUA_TBOOLEAN: return lua_toboolean(L, idx) ? "true" : "false";
    case LUA_TNUMBER:
      if (lua_isinteger(L, idx)) return std::to_string(lua_tointeger(L, idx));
      {
        double v = lua_tonumber(L, idx);
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.14g", v);
        std::string s = buf;
        // Keep floats recognisable as floats, as Lua itself prints them.
        if (std::isfinite(v) && s.find_first_of(".eEn") == std::string::npos) s += ".0";
        return s;
      }
    case LUA_TSTRING: {
      std::size_t n = 0;
      const char* p = lua_tolstring(L, idx, &n);
      return quote(std::string(p, n));
    }
    default: {
      // Userdata and others: __tostring if there is one, else Lua's own rendering.
      const char* s = luaL_tolstring(L, idx, nullptr);
      std::string out = s ? s : "?";
      lua_pop(L, 1);
      return out;
    }
  }
}

struct Printer {
  lua_State* L;
  int max_depth;
  std::vector<const void*> open;  // tables being printed (cycle detection)

  std::string value(int idx, int depth, int indent) {
    idx = lua_absindex(L, idx);
    if (lua_type(L, idx) != LUA_TTABLE || luaL_getmetafield(L, idx, "__tostring") != LUA_TNIL) {
      if (lua_type(L, idx) == LUA_TTABLE) lua_pop(L, 1);  // the __tostring metafield
      return scalar(L, idx);
    }
    const void* p = lua_topointer(L, idx);
    if (std::find(open.begin(), open.end(), p) != open.end()) return "<cycle>";
    if (depth >= max_depth) return "{...}";
    if (!lua_checkstack(L, 8)) return "{...}";
    open.push_back(p);

    // Array part first, in order; then the other keys sorted by their rendering.
    lua_Integer n = static_cast<lua_Integer>(lua_rawlen(L, idx));
    std::vector<std::string> items;
    for (lua_Integer i = 1; i <= n; ++i) {
      lua_rawgeti(L, idx, i);
      items.push_back(value(-1, depth + 1, indent + 2));
      lua_pop(L, 1);
    }
    std::vector<std::pair<std::string, std::string>> keyed;
    lua_pushnil(L);
    while (lua_next(L, idx)) {
      bool in_array = lua_isinteger(L, -2) && lua_tointeger(L, -2) >= 1 && lua_tointeger(L, -2) <= n;
      if (!in_array) {
        std::string key;
        if (lua_type(L, -2) == LUA_TSTRING) {
          std::size_t len = 0;
          const char* k = lua_tolstring(L, -2, &len);
          std::string ks(k, len);
          key = is_identifier(ks) ? ks : "[" + quote(ks) + "]";
        } else {
          key = "[" + scalar(L, -2) + "]";
        }
        keyed.emplace_back(key, value(-1, depth + 1, indent + 2));
      }
      lua_pop(L, 1);
    }
    open.pop_back();
    std::sort(keyed.begin(), keyed.end());
    for (auto& [k, v] : keyed) items.push_back(k + " = " + v);
    if (items.empty()) return "{}";
    std::size_t total = 0;
    bool multiline_item = false;
    for (auto& s : items) {
      total += s.size() + 2;
      multiline_item = multiline_item || s.find('\n') != std::string::npos;
    }
    std::string out;
    if (total + indent <= 78 && !multiline_item) {
      out = "{";
      for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
      return out + "}";
    }
    std::string pad(indent + 2, ' ');
    out = "{\n";
    for (auto& s : items) out += pad + s + ",\n";
    return out + std::string(indent, ' ') + "}";
  }
};

}  // namespace

std::string repr(lua_State* L, int idx, int max_depth) {
  Printer p{L, max_depth, {}};
  return p.value(idx, 0, 0);
}

double check_finite(lua_State* L, int idx, const char* what) {
  int isnum = 0;
  double v = lua_tonumberx(L, idx, &isnum);
  if (!isnum || lua_type(L, idx) != LUA_TNUMBER)
    raise(L, std::string(what) + " must be a number, got " + luaL_typename(L, idx));
  if (!std::isfinite(v)) raise(L, std::string(what) + " = " + format_number(v) + " is not finite");
  return v;
}

std::string check_string(lua_State* L, int idx, const char* what) {
  if (lua_type(L, idx) != LUA_TSTRING)
    raise(L, std::string(what) + " must be a string, got " + luaL_typename(L, idx));
  std::size_t n = 0;
  const char* s = lua_tolstring(L, idx, &n);
  return std::string(s, n);
}

Vec3 check_vec3(lua_State* L, int idx, const char* what) {
  idx = lua_absindex(L, idx);
  if (!lua_istable(L, idx))
    raise(L, std::string(what) + " must be a table {x, y, z}, got " + luaL_typename(L, idx));
  double v[3];
  const char* names[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    if (lua_rawgeti(L, idx, i + 1) == LUA_TNIL) {
      lua_pop(L, 1);
      lua_getfield(L, idx, names[i]);
    }
    std::string field = std::string(what) + "[" + std::to_string(i + 1) + "]";
    v[i] = check_finite(L, -1, field.c_str());
    lua_pop(L, 1);
  }
  return {v[0], v[1], v[2]};
}

void push_vec3(lua_State* L, double x, double y, double z) {
  lua_createtable(L, 3, 0);
  lua_pushnumber(L, x);
  lua_rawseti(L, -2, 1);
  lua_pushnumber(L, y);
  lua_rawseti(L, -2, 2);
  lua_pushnumber(L, z);
  lua_rawseti(L, -2, 3);
}

std::vector<std::string> string_keys(lua_State* L, int idx) {
  idx = lua_absindex(L, idx);
  std::vector<std::string> out;
  if (!lua_istable(L, idx)) return out;
  lua_pushnil(L);
  while (lua_next(L, idx)) {
    if (lua_type(L, -2) == LUA_TSTRING) out.emplace_back(lua_tostring(L, -2));
    lua_pop(L, 1);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace orrery::scripting::lua
