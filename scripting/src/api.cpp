// The `orrery` table: planet, preset, camera, sun, settings, render, step, stats, help,
// wait, spawn, path (the last few from the prelude). Names are fixed by issue 6.
#include <cmath>
#include <cstring>

#include "bindings.h"
#include "host_impl.h"
#include "lua_util.h"
#include "orrery/atmosphere/parameters.h"
#include "orrery/core/components.h"
#include "orrery/render/renderer.h"
#include "orrery/scene/scene.h"
#include "orrery/terrain/terrain_system.h"
#include "planet_atmosphere.h"

namespace orrery::scripting {

namespace {

Engine& engine_of(lua_State* L) { return host_of(L).engine; }

// --- functions --------------------------------------------------------------------------

// The planets in creation order (entity order is creation order for live entities).
std::vector<Entity> planets_of(Engine& engine) {
  std::vector<Entity> out;
  engine.registry().each<Planet>([&](Entity e, const Planet&) { out.push_back(e); });
  return out;
}

Entity planet_named(Engine& engine, const std::string& name) {
  Entity found = null_entity;
  engine.registry().each<Planet>([&](Entity e, const Planet& p) {
    if (p.name == name && !found.valid()) found = e;
  });
  return found;
}

std::string planet_names(Engine& engine) {
  std::string s;
  for (Entity e : planets_of(engine)) s += (s.empty() ? "" : ", ") + engine.registry().get<Planet>(e).name;
  return s.empty() ? "none yet" : s;
}

int api_planet(lua_State* L) {
  Engine& engine = engine_of(L);
  if (lua_isnoneornil(L, 1)) {  // orrery.planet(): the active planet (what is on screen)
    Entity p = scene::active_planet(engine);
    if (!p.valid())
      lua::raise(L, "orrery.planet(): there is no planet yet; create one with orrery.planet(\"earth\")");
    push_handle(L, p, planet_type());
    return 1;
  }
  if (lua_type(L, 1) == LUA_TSTRING) {
    // By name: the planet of that name if there is one, else a new one from the preset of
    // that name (named after it), so orrery.planet("earth") is always the same planet.
    std::string name = lua_tostring(L, 1);
    Entity e = planet_named(engine, name);
    if (!e.valid()) {
      if (!atmosphere::is_preset(name)) {
        std::string presets;
        for (const auto& n : atmosphere::preset_names()) presets += (presets.empty() ? "" : ", ") + n;
        lua::raise(L, "orrery.planet: no planet named \"" + name + "\" and no preset of that name; planets: " +
                          planet_names(engine) + "; presets: " + presets);
      }
      e = scene::create_planet(engine, name);
      engine.registry().patch<Planet>(e, [&](Planet& p) { p.name = name; });
      ensure_planet_atmosphere(engine, e);
    }
    push_handle(L, e, planet_type());
    return 1;
  }
  if (!lua_istable(L, 1))
    lua::raise(L, std::string("orrery.planet: expected a planet or preset name (\"earth\", \"earth-paper\", "
                              "\"mars\"), a table {name =, preset =, atmosphere =, terrain =} or nothing, got ") +
                      luaL_typename(L, 1));
  for (const auto& key : lua::string_keys(L, 1)) {
    if (key != "name" && key != "preset" && key != "atmosphere" && key != "terrain")
      lua::raise(L, "orrery.planet: unknown field '" + key + "'; fields: name, preset, atmosphere, terrain");
  }
  std::string preset = "earth";
  if (lua_getfield(L, 1, "preset") != LUA_TNIL) preset = lua::check_string(L, -1, "orrery.planet: preset");
  lua_pop(L, 1);
  std::string name;
  if (lua_getfield(L, 1, "name") != LUA_TNIL) {
    name = lua::check_string(L, -1, "orrery.planet: name");
    if (name.empty() || name.find('/') != std::string::npos)
      lua::raise(L, "orrery.planet: name = \"" + name + "\" must be non-empty and contain no '/'");
    bool taken = false;
    engine.registry().each<Planet>([&](Entity, const Planet& p) { taken = taken || p.name == name; });
    if (taken)
      lua::raise(L, "orrery.planet: name = \"" + name + "\" is already used by another planet (planets: " +
                        planet_names(engine) + "); orrery.planet(\"" + name + "\") returns it");
  }
  lua_pop(L, 1);
  if (!atmosphere::is_preset(preset)) {
    std::string presets;
    for (const auto& n : atmosphere::preset_names()) presets += (presets.empty() ? "" : ", ") + n;
    lua::raise(L, "orrery.planet: preset = \"" + preset + "\" is not a preset; valid: " + presets);
  }
  Entity e = scene::create_planet(engine, preset);
  ensure_planet_atmosphere(engine, e);
  if (!name.empty()) engine.registry().patch<Planet>(e, [&](Planet& p) { p.name = name; });
  if (lua_getfield(L, 1, "atmosphere") != LUA_TNIL) assign_atmosphere(L, e, lua_gettop(L));
  lua_pop(L, 1);
  if (lua_getfield(L, 1, "terrain") != LUA_TNIL) {
    push_handle(L, e, terrain_type());
    set_fields(L, e, terrain_type(), -2);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  push_handle(L, e, planet_type());
  return 1;
}

int api_planets(lua_State* L) {
  Engine& engine = engine_of(L);
  auto all = planets_of(engine);
  lua_createtable(L, static_cast<int>(all.size()), 0);
  for (std::size_t i = 0; i < all.size(); ++i) {
    push_handle(L, all[i], planet_type());
    lua_rawseti(L, -2, static_cast<lua_Integer>(i + 1));
  }
  return 1;
}

int api_preset(lua_State* L) {
  std::string name = lua::check_string(L, 1, "orrery.preset: name");
  if (!atmosphere::is_preset(name)) {
    std::string valid;
    for (const auto& n : atmosphere::preset_names()) valid += (valid.empty() ? "" : ", ") + n;
    lua::raise(L, "orrery.preset: '" + name + "' is not a preset; valid: " + valid);
  }
  lua_createtable(L, 0, 3);
  lua_pushstring(L, name.c_str());
  lua_setfield(L, -2, "name");
  push_preset_atmosphere(L, name);
  lua_setfield(L, -2, "atmosphere");
  terrain::TerrainComponent tc = terrain::terrain_preset(name);
  lua_createtable(L, 0, 4);
  lua_pushstring(L, tc.sources.dem_path.c_str());
  lua_setfield(L, -2, "elevation");
  lua_pushstring(L, tc.sources.albedo_path.c_str());
  lua_setfield(L, -2, "colour");
  lua_pushnumber(L, tc.lod.pixel_error >= 0 ? tc.lod.pixel_error : engine_of(L).settings().terrain_pixel_error);
  lua_setfield(L, -2, "pixel_error");
  lua_pushboolean(L, tc.sources.procedural_detail);
  lua_setfield(L, -2, "procedural_detail");
  lua_setfield(L, -2, "terrain");
  return 1;
}

int api_camera(lua_State* L) {
  Engine& engine = engine_of(L);
  const ObjectType& t = camera_type();
  if (lua_isnoneornil(L, 1)) {
    Entity c = scene::active_camera(engine);
    if (!c.valid()) lua::raise(L, "orrery.camera(): there is no camera yet; create one with orrery.camera{...}");
    push_handle(L, c, t);
    return 1;
  }
  if (!lua_istable(L, 1)) lua::raise(L, std::string("orrery.camera: expected a table, got ") + luaL_typename(L, 1));
  for (const auto& key : lua::string_keys(L, 1))
    if (!t.find(key) || key == "active")
      lua::raise(L, "orrery.camera: unknown field '" + key +
                        "'; fields: lat_deg, lon_deg, alt_m, alt_agl_m, heading_deg, pitch_deg, fov_deg, position, look_at");
  bool has_position = lua_getfield(L, 1, "position") != LUA_TNIL;
  lua_pop(L, 1);
  Entity e;
  if (has_position) {
    lua_getfield(L, 1, "position");
    lua::Vec3 p = lua::check_vec3(L, -1, "orrery.camera: position");
    lua_pop(L, 1);
    glm::dvec3 pos{p.x, p.y, p.z};
    if (glm::length(pos) == 0) lua::raise(L, "orrery.camera: position = {0, 0, 0} is the planet's centre");
    glm::dvec3 target = glm::dvec3(0.0);  // default: look at the planet's centre
    if (lua_getfield(L, 1, "look_at") != LUA_TNIL) {
      lua::Vec3 q = lua::check_vec3(L, -1, "orrery.camera: look_at");
      target = {q.x, q.y, q.z};
    }
    lua_pop(L, 1);
    double fov = 60;
    if (lua_getfield(L, 1, "fov_deg") != LUA_TNIL) {
      validate(L, "camera", *t.find("fov_deg"), -1);
      fov = lua_tonumber(L, -1);
    }
    lua_pop(L, 1);
    for (const char* k : {"lat_deg", "lon_deg", "alt_m", "alt_agl_m", "heading_deg", "pitch_deg"}) {
      if (lua_getfield(L, 1, k) != LUA_TNIL)
        lua::raise(L, std::string("orrery.camera: give either position/look_at or lat_deg/lon_deg/alt_m/"
                                  "heading_deg/pitch_deg, not both (") + k + ")");
      lua_pop(L, 1);
    }
    e = scene::create_camera_look_at(engine, pos, target, fov);
  } else {
    if (lua_getfield(L, 1, "look_at") != LUA_TNIL) lua::raise(L, "orrery.camera: look_at needs position");
    lua_pop(L, 1);
    scene::CameraPose pose;
    struct F {
      const char* name;
      double scene::CameraPose::*field;
    };
    for (F f : {F{"lat_deg", &scene::CameraPose::lat_deg}, F{"lon_deg", &scene::CameraPose::lon_deg},
                F{"alt_m", &scene::CameraPose::alt_m}, F{"heading_deg", &scene::CameraPose::heading_deg},
                F{"pitch_deg", &scene::CameraPose::pitch_deg}, F{"fov_deg", &scene::CameraPose::fov_deg}}) {
      if (lua_getfield(L, 1, f.name) != LUA_TNIL) {
        validate(L, "camera", *t.find(f.name), -1);
        pose.*f.field = lua_tonumber(L, -1);
      }
      lua_pop(L, 1);
    }
    const bool agl = lua_getfield(L, 1, "alt_agl_m") != LUA_TNIL;
    if (agl) {
      if (lua_getfield(L, 1, "alt_m") != LUA_TNIL)
        lua::raise(L, "orrery.camera: give alt_m (above the reference radius) or alt_agl_m (above the ground), not both");
      lua_pop(L, 1);
      validate(L, "camera", *t.find("alt_agl_m"), -1);
    }
    e = scene::create_camera(engine, pose);
    if (agl) t.find("alt_agl_m")->set(L, e, lua_gettop(L));  // at the pose's lat/lon
    lua_pop(L, 1);
  }
  push_handle(L, e, t);
  return 1;
}

int api_sun(lua_State* L) {
  Engine& engine = engine_of(L);
  Entity s = scene::sun(engine);
  if (!lua_isnoneornil(L, 1)) {
    if (!lua_istable(L, 1)) lua::raise(L, std::string("orrery.sun: expected a table, got ") + luaL_typename(L, 1));
    const ObjectType& t = sun_type();
    bool has_dir = lua_getfield(L, 1, "direction") != LUA_TNIL;
    lua_pop(L, 1);
    bool has_angles = false;
    for (const char* k : {"zenith_deg", "azimuth_deg"}) {
      bool present = lua_getfield(L, 1, k) != LUA_TNIL;
      has_angles = has_angles || present;
      lua_pop(L, 1);
    }
    if (has_dir && has_angles)
      lua::raise(L, "orrery.sun: give either direction or zenith_deg/azimuth_deg, not both");
    if (has_angles) {
      // Both at once, so a missing one keeps its current value rather than drifting.
      double z = 0, a = 0;
      sun_zenith_azimuth(engine, z, a);
      for (const auto& key : lua::string_keys(L, 1))
        if (key != "zenith_deg" && key != "azimuth_deg")
          lua::raise(L, "orrery.sun: unknown field '" + key + "'; fields: zenith_deg, azimuth_deg, direction");
      if (lua_getfield(L, 1, "zenith_deg") != LUA_TNIL) {
        validate(L, "sun", *t.find("zenith_deg"), -1);
        z = lua_tonumber(L, -1);
      }
      lua_pop(L, 1);
      if (lua_getfield(L, 1, "azimuth_deg") != LUA_TNIL) {
        validate(L, "sun", *t.find("azimuth_deg"), -1);
        a = lua_tonumber(L, -1);
      }
      lua_pop(L, 1);
      scene::set_sun_zenith_azimuth(engine, z, a);
    } else {
      set_fields(L, s, t, 1);
    }
  }
  push_handle(L, s, sun_type());
  return 1;
}

void push_string_list(lua_State* L, const std::vector<std::string>& v) {
  lua_createtable(L, static_cast<int>(v.size()), 0);
  for (std::size_t i = 0; i < v.size(); ++i) {
    lua_pushstring(L, v[i].c_str());
    lua_rawseti(L, -2, static_cast<lua_Integer>(i + 1));
  }
}

void push_stats(lua_State* L) {
  ScriptHost::Impl& h = host_of(L);
  const FrameStats& s = h.engine.last_stats();
  lua_createtable(L, 0, 17);
  lua_pushinteger(L, static_cast<lua_Integer>(s.frame));
  lua_setfield(L, -2, "frame");
  lua_pushnumber(L, s.sim_time_s);
  lua_setfield(L, -2, "sim_time_s");
  push_string_list(L, s.systems_run);
  lua_setfield(L, -2, "systems_run");
  push_string_list(L, s.systems_skipped);
  lua_setfield(L, -2, "systems_skipped");
  push_string_list(L, s.tables_recomputed);
  lua_setfield(L, -2, "tables_recomputed");
  push_string_list(L, s.passes_run);
  lua_setfield(L, -2, "passes_run");
  lua_newtable(L);
  for (const auto& [k, v] : s.skip_reasons) {
    lua_pushstring(L, v.c_str());
    lua_setfield(L, -2, k.c_str());
  }
  lua_setfield(L, -2, "skip_reasons");
  lua_newtable(L);
  for (const auto& [k, v] : s.pass_reasons) {  // which passes and effects ran, and why not
    lua_pushstring(L, v.c_str());
    lua_setfield(L, -2, k.c_str());
  }
  lua_setfield(L, -2, "pass_reasons");
  lua_newtable(L);
  for (const auto& [k, v] : s.counters) {
    lua_pushinteger(L, v);
    lua_setfield(L, -2, k.c_str());
  }
  lua_setfield(L, -2, "counters");
  lua_newtable(L);
  for (const auto& [k, v] : s.times_ms) {
    lua_pushnumber(L, v);
    lua_setfield(L, -2, k.c_str());
  }
  lua_setfield(L, -2, "times_ms");
  lua_pushinteger(L, static_cast<lua_Integer>(s.triangles));
  lua_setfield(L, -2, "triangles");
  lua_pushinteger(L, static_cast<lua_Integer>(s.draw_calls));
  lua_setfield(L, -2, "draw_calls");
  lua_pushnumber(L, s.frame_ms);
  lua_setfield(L, -2, "frame_ms");
  // The backend's own count (not the stats counter), so tests can check skipped work.
  lua_pushinteger(L, h.renderer ? static_cast<lua_Integer>(h.renderer->backend_draw_calls()) : 0);
  lua_setfield(L, -2, "backend_draw_calls");
}

int api_stats(lua_State* L) {
  push_stats(L);
  return 1;
}

int api_step(lua_State* L) {
  ScriptHost::Impl& h = host_of(L);
  double dt = 1.0 / h.options.fps;
  if (!lua_isnoneornil(L, 1)) {
    dt = lua::check_finite(L, 1, "orrery.step: dt_s");
    if (dt < 0 || dt > 86400)
      lua::raise(L, "orrery.step: dt_s = " + lua::format_number(dt) + " is outside [0, 86400] s");
  }
  h.engine_work(L, [&] { h.engine.update(dt); });  // counted in the budget: an endless step loop stops
  push_stats(L);
  return 1;
}

int api_render(lua_State* L) {
  ScriptHost::Impl& h = host_of(L);
  int w = h.options.default_width, ht = h.options.default_height;
  std::string out;
  if (!lua_isnoneornil(L, 1)) {
    if (!lua_istable(L, 1))
      lua::raise(L, std::string("orrery.render: expected {width, height, out = \"file.png\"}, got ") +
                        luaL_typename(L, 1));
    for (const auto& key : lua::string_keys(L, 1))
      if (key != "width" && key != "height" && key != "out")
        lua::raise(L, "orrery.render: unknown field '" + key + "'; fields: width, height, out");
    auto dim = [&](const char* name, int pos, int& v) {
      if (lua_getfield(L, 1, name) == LUA_TNIL) {
        lua_pop(L, 1);
        lua_rawgeti(L, 1, pos);
      }
      if (!lua_isnil(L, -1)) {
        std::string what = std::string("orrery.render: ") + name;
        double d = lua::check_finite(L, -1, what.c_str());
        if (d != std::floor(d) || d < 1 || d > 16384)
          lua::raise(L, what + " = " + lua::format_number(d) + " is outside [1, 16384] pixels");
        v = static_cast<int>(d);
      }
      lua_pop(L, 1);
    };
    dim("width", 1, w);
    dim("height", 2, ht);
    if (lua_getfield(L, 1, "out") != LUA_TNIL) out = lua::check_string(L, -1, "orrery.render: out");
    lua_pop(L, 1);
  }
  std::filesystem::path path;
  if (!out.empty()) path = h.output_path(out, "orrery.render: out");
  h.engine_work(L, [&] { h.render_frame(w, ht, path, 0.0); });  // charged to the budget like Lua time
  if (out.empty()) {
    push_stats(L);
  } else {
    lua_pushstring(L, path.string().c_str());
  }
  return 1;
}

// --- help -------------------------------------------------------------------------------

struct FunctionDoc {
  const char* name;
  const char* signature;
  const char* doc;
};

const std::vector<FunctionDoc>& function_docs() {
  static const std::vector<FunctionDoc> docs = {
      {"planet", "orrery.planet(name) | orrery.planet{preset =, name =, atmosphere =, terrain =} | orrery.planet()",
       "orrery.planet(\"earth\") returns the planet named \"earth\", creating it from the preset of that\n"
       "      name (earth, earth-paper, mars) when there is none; orrery.planet{...} always creates a new\n"
       "      one (a name in use is an error); orrery.planet() returns the active planet (the one on\n"
       "      screen). The first planet created is the active one"},
      {"planets", "orrery.planets()", "a list of every planet (handles: p.name, p.preset, p.active)"},
      {"preset", "orrery.preset(name)", "a plain table copy {atmosphere = ..., terrain = ...} of a preset"},
      {"camera",
       "orrery.camera{lat_deg =, lon_deg =, alt_m =, heading_deg =, pitch_deg =, fov_deg =} or "
       "orrery.camera{position = {x, y, z}, look_at = {x, y, z}, fov_deg =}",
       "creates a camera and makes it active; orrery.camera() returns the active one"},
      {"sun", "orrery.sun{zenith_deg =, azimuth_deg =} or orrery.sun{direction = {x, y, z}}",
       "sets the sun (angles at the active camera's ground point); returns the sun"},
      {"settings", "orrery.settings.exposure = 10", "scene settings: exposure, table sizes, variants"},
      {"render", "orrery.render{width, height, out = \"file.png\"}",
       "runs one frame and draws it; writes PNG (EXR for .exr) into the output directory"},
      {"step", "orrery.step(dt_s)", "advances simulation time and runs one frame without drawing"},
      {"stats", "orrery.stats()",
       "stats of the last frame: systems_run, systems_skipped, tables_recomputed, triangles, "
       "draw_calls, frame_ms, ..."},
      {"help", "help(x)", "describes any API object, function or field"},
      {"wait", "wait(seconds)", "inside a scenario: yields for that much simulation time"},
      {"spawn", "orrery.spawn(fn, ...)", "starts fn as a scenario task running in simulation time"},
      {"path", "orrery.path(keyframes [, opts])",
       "a camera path; path:at(t) gives the pose at t seconds, path.duration_s its length"},
      {"tween", "orrery.tween(duration_s, fn)", "calls fn(u) every frame with u eased from 0 to 1"},
      {"time", "orrery.time()", "simulation time in seconds"},
  };
  return docs;
}

std::string overview() {
  std::string s =
      "orrery: the scripting API (docs/scripting.md). Everything is in the table `orrery`;\n"
      "help(x) describes an object, function or field, e.g. help(orrery.camera), help(cam),\n"
      "help(earth.atmosphere), help(\"camera.alt_m\").\nfunctions:\n";
  for (const auto& d : function_docs()) s += "  " + std::string(d.signature) + "\n      " + d.doc + "\n";
  s += "objects: planet, camera, sun, settings, terrain, atmosphere\n";
  return s;
}

std::string help_text(lua_State* L, int idx) {
  idx = lua_absindex(L, idx);
  if (lua_isnoneornil(L, idx)) return overview();
  if (Handle* h = to_handle(L, idx)) return h->type->help();
  std::string av = atmosphere_view_help(L, idx);
  if (!av.empty()) return av;
  if (lua_type(L, idx) == LUA_TFUNCTION) {
    lua_getfield(L, LUA_REGISTRYINDEX, "orrery.docs");
    lua_pushvalue(L, idx);
    if (lua_rawget(L, -2) == LUA_TSTRING) {
      std::string s = lua_tostring(L, -1);
      lua_pop(L, 2);
      return s;
    }
    lua_pop(L, 2);
    return "a function (not part of the orrery API; help() lists the API)\n";
  }
  if (lua_type(L, idx) == LUA_TSTRING) {
    std::string q = lua_tostring(L, idx);
    if (q.rfind("orrery.", 0) == 0) q = q.substr(7);
    for (const auto& d : function_docs())
      if (q == d.name) return std::string(d.signature) + "\n  " + d.doc + "\n";
    for (const ObjectType* t : {&planet_type(), &camera_type(), &sun_type(), &settings_type(), &terrain_type()}) {
      if (q == t->name) return t->help();
      if (q.rfind(t->name + ".", 0) == 0) {
        std::string f = q.substr(t->name.size() + 1);
        if (const Property* p = t->find(f))
          return t->name + "." + p->name + ": " + p->range_text() + (p->writable ? "" : " (read-only)") +
                 "\n  " + p->doc + "\n";
        for (const auto& m : t->methods)
          if (m.name == f) return m.signature + "\n  " + m.doc + "\n";
      }
    }
    std::string aq = q.rfind("atmosphere", 0) == 0 ? q : "atmosphere." + q;
    if (std::string h = atmosphere_field_help(aq); !h.empty()) return h;
    return "no help for \"" + q + "\"; help() lists the API\n";
  }
  if (lua_istable(L, idx)) {
    lua_getglobal(L, "orrery");
    bool is_api = lua_rawequal(L, -1, idx);
    lua_pop(L, 1);
    if (is_api) return overview();
  }
  return std::string("a ") + luaL_typename(L, idx) + " value: " + lua::repr(L, idx, 2) + "\n";
}

int api_help_text(lua_State* L) {
  std::string s = help_text(L, 1);
  lua_pushlstring(L, s.data(), s.size());
  return 1;
}

int global_help(lua_State* L) {
  std::string s = help_text(L, 1);
  host_of(L).print(s);
  return 0;
}

// --- internal functions for the prelude ---------------------------------------------------

int internal_sim_time(lua_State* L) {
  lua_pushnumber(L, host_of(L).engine.sim_time_s());
  return 1;
}

int internal_step(lua_State* L) {
  // Counted in the budget (unlike render and export), so wait(1e9) or an endless task
  // stops with the budget error instead of stepping for ever.
  ScriptHost::Impl& h = host_of(L);
  double dt = lua_tonumber(L, 1);
  h.engine_work(L, [&] { h.engine.update(dt); });
  return 0;
}

int internal_raise(lua_State* L) { lua::raise(L, luaL_checkstring(L, 1)); }

int internal_traceback(lua_State* L) {
  lua_State* co = lua_tothread(L, 1);
  const char* msg = lua_tostring(L, 2);
  if (!msg) msg = "(error object is not a string)";
  luaL_traceback(L, co ? co : L, msg, 0);
  return 1;
}

// internal.resume(task, tasks, by_co): resumes task.co once; removes the task from both
// tables when it ends or fails; a failure raises its message with the task's traceback.
int internal_resume(lua_State* L) {
  lua_getfield(L, 1, "co");
  lua_State* co = lua_tothread(L, -1);
  if (!co) return 0;
  int nres = 0;
  int status = lua_resume(co, L, 0, &nres);
  if (status == LUA_YIELD) {
    lua_pop(co, nres);
    return 0;
  }
  std::string error;
  if (status != LUA_OK) {
    const char* m = lua_tostring(co, -1);
    luaL_traceback(L, co, m ? m : "(error object is not a string)", 0);
    error = lua_tostring(L, -1);
    lua_pop(L, 1);
  }
  // Remove: by_co[co] = nil; table.remove(tasks, i) for the task.
  lua_pushvalue(L, 4);
  lua_pushnil(L);
  lua_rawset(L, 3);
  lua_Integer n = static_cast<lua_Integer>(lua_rawlen(L, 2));
  for (lua_Integer i = 1; i <= n; ++i) {
    lua_rawgeti(L, 2, i);
    bool same = lua_rawequal(L, -1, 1);
    lua_pop(L, 1);
    if (!same) continue;
    for (lua_Integer j = i; j < n; ++j) {
      lua_rawgeti(L, 2, j + 1);
      lua_rawseti(L, 2, j);
    }
    lua_pushnil(L);
    lua_rawseti(L, 2, n);
    break;
  }
  if (!error.empty()) {
    lua_pushlstring(L, error.data(), error.size());
    lua_error(L);
  }
  return 0;
}

int internal_methods(lua_State* L) {
  std::string name = luaL_checkstring(L, 1);
  for (const ObjectType* t : {&planet_type(), &camera_type(), &sun_type(), &settings_type(), &terrain_type()})
    if (t->name == name) {
      push_methods_table(L, *t);
      return 1;
    }
  return 0;
}

int internal_fps(lua_State* L) {
  lua_pushnumber(L, host_of(L).options.fps);
  return 1;
}

void set_function(lua_State* L, const char* name, lua_CFunction fn, const char* doc_key = nullptr) {
  lua_pushcfunction(L, fn);
  if (doc_key) {
    for (const auto& d : function_docs())
      if (std::string(d.name) == doc_key) {
        lua_getfield(L, LUA_REGISTRYINDEX, "orrery.docs");
        lua_pushvalue(L, -2);
        std::string s = std::string(d.signature) + "\n  " + d.doc + "\n";
        lua_pushstring(L, s.c_str());
        lua_rawset(L, -3);
        lua_pop(L, 1);
      }
  }
  lua_setfield(L, -2, name);
}

}  // namespace

void install_api(ScriptHost::Impl& h) {
  lua_State* L = h.L;
  lua_newtable(L);
  lua_setfield(L, LUA_REGISTRYINDEX, "orrery.docs");

  register_object_types(L);
  register_atmosphere_view(L);

  lua_newtable(L);  // orrery
  set_function(L, "planet", lua::guarded<api_planet>, "planet");
  set_function(L, "planets", lua::guarded<api_planets>, "planets");
  set_function(L, "preset", lua::guarded<api_preset>, "preset");
  set_function(L, "camera", lua::guarded<api_camera>, "camera");
  set_function(L, "sun", lua::guarded<api_sun>, "sun");
  set_function(L, "render", lua::guarded<api_render>, "render");
  set_function(L, "step", lua::guarded<api_step>, "step");
  set_function(L, "stats", lua::guarded<api_stats>, "stats");
  set_function(L, "help", lua::guarded<api_help_text>, "help");
  push_handle(L, h.engine.settings_entity(), settings_type());
  lua_setfield(L, -2, "settings");
  lua_pushvalue(L, -1);
  lua_setglobal(L, "orrery");

  lua_pushcfunction(L, lua::guarded<global_help>);
  lua_getfield(L, LUA_REGISTRYINDEX, "orrery.docs");
  lua_pushvalue(L, -2);
  lua_pushstring(L, "help(x)\n  describes any API object, function or field; help() lists the API\n");
  lua_rawset(L, -3);
  lua_pop(L, 1);
  lua_setglobal(L, "help");

  // The Lua half: scheduler (wait, spawn), paths, animations. It receives the internal
  // functions and returns the host's entry points.
  if (luaL_loadbufferx(L, prelude_source(), std::strlen(prelude_source()), kPreludeChunk, "t") != LUA_OK)
    lua_error(L);
  lua_pushvalue(L, -2);  // orrery
  lua_newtable(L);       // internal
  const std::pair<const char*, lua_CFunction> internals[] = {
      {"sim_time", internal_sim_time},
      {"step", lua::guarded<internal_step>},
      {"raise", internal_raise},
      {"traceback", internal_traceback},
      {"methods", internal_methods},
      {"resume", internal_resume},
      {"fps", internal_fps},
      {"camera_pose_fields", [](lua_State* s) -> int {
         lua_newtable(s);
         int i = 1;
         for (const char* k : {"lat_deg", "lon_deg", "alt_m", "heading_deg", "pitch_deg", "fov_deg"}) {
           lua_pushstring(s, k);
           lua_rawseti(s, -2, i++);
         }
         return 1;
       }},
  };
  for (const auto& [name, fn] : internals) {
    lua_pushcfunction(L, fn);
    lua_setfield(L, -2, name);
  }
  lua_getfield(L, LUA_REGISTRYINDEX, "orrery.docs");  // docs table for the prelude's functions
  for (const auto& d : function_docs()) {
    lua_pushstring(L, (std::string(d.signature) + "\n  " + d.doc + "\n").c_str());
    lua_setfield(L, -2, d.name);  // by name; the prelude moves them onto its functions
  }
  lua_call(L, 3, 1);
  h.prelude_ref = luaL_ref(L, LUA_REGISTRYINDEX);
  lua_pop(L, 1);  // orrery
}

}  // namespace orrery::scripting
