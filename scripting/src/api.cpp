// The `orrery` table: planet, preset, camera, sun, settings, render, step, stats, help,
// wait, spawn, path (the last few from the prelude). Names are fixed by issue 6.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <glm/geometric.hpp>

#include "bindings.h"
#include "host_impl.h"
#include "lua_util.h"
#include "orrery/atmosphere/atmosphere_system.h"
#include "orrery/atmosphere/parameters.h"
#include "orrery/core/hash.h"
#include "orrery/core/components.h"
#include "orrery/core/geo.h"
#include "orrery/core/image.h"
#include "orrery/render/renderer.h"
#include "orrery/render/scene.h"
#include "orrery/terrain/gltf_export.h"
#include "orrery/terrain/terrain_system.h"
#include "planet_atmosphere.h"

namespace orrery::scripting {

namespace {

Engine& engine_of(lua_State* L) { return host_of(L).engine; }

// --- camera -----------------------------------------------------------------------------

template <double scene::CameraPose::*Field>
Property pose_property(const char* name, const char* unit, double lo, double hi, const char* doc) {
  Property p;
  p.name = name;
  p.unit = unit;
  p.min = lo;
  p.max = hi;
  p.doc = doc;
  p.get = [](lua_State* L, Entity e) {
    double v = scene::camera_pose(engine_of(L), e).*Field;
    lua_pushnumber(L, std::fabs(v) < 1e-9 ? 0.0 : v);  // no -1e-14 noise from the round trip
  };
  p.set = [](lua_State* L, Entity e, int idx) {
    Engine& engine = engine_of(L);
    scene::CameraPose pose = scene::camera_pose(engine, e);
    pose.*Field = lua_tonumber(L, idx);
    scene::set_camera_pose(engine, e, pose);
  };
  return p;
}

// Heading/pitch of a world direction at position p (degrees).
void heading_pitch_of(const glm::dvec3& p, const glm::dvec3& dir, double& heading, double& pitch) {
  geo::Enu f = geo::enu_at(p);
  glm::dvec3 d = glm::normalize(dir);
  pitch = geo::rad_to_deg(std::asin(std::clamp(glm::dot(d, f.up), -1.0, 1.0)));
  heading = geo::rad_to_deg(std::atan2(glm::dot(d, f.east), glm::dot(d, f.north)));
}

double active_radius(const Engine& engine) {
  Entity p = scene::active_planet(engine);
  return p.valid() ? engine.registry().get<Planet>(p).reference_radius_m : 6360e3;
}

ObjectType make_camera_type() {
  using P = scene::CameraPose;
  ObjectType t;
  t.name = "camera";
  t.doc = "a camera over the active planet; the newest camera is the active one";
  t.properties = {
      pose_property<&P::lat_deg>("lat_deg", "deg", -90, 90, "latitude of the camera"),
      pose_property<&P::lon_deg>("lon_deg", "deg", -360, 360, "longitude, east positive"),
      pose_property<&P::alt_m>("alt_m", "m", -1e5, 1e12,
                               "altitude above the reference radius (sea level, areoid)"),
      pose_property<&P::heading_deg>("heading_deg", "deg", -360, 360,
                                     "view direction clockwise from north (90 = east)"),
      pose_property<&P::pitch_deg>("pitch_deg", "deg", -90, 90,
                                   "view direction above the local horizontal (+90 = zenith)"),
      pose_property<&P::fov_deg>("fov_deg", "deg", 0.01, 179, "vertical field of view"),
  };
  Property pos;
  pos.name = "position";
  pos.type = PropType::vec3;
  pos.unit = "m";
  pos.doc = "position in the planet-centred frame (+Z north pole, +X lat 0 lon 0)";
  pos.get = [](lua_State* L, Entity e) {
    glm::dvec3 p = engine_of(L).registry().get<Transform>(e).position_m;
    lua::push_vec3(L, p.x, p.y, p.z);
  };
  pos.set = [](lua_State* L, Entity e, int idx) {
    Engine& engine = engine_of(L);
    lua::Vec3 v = lua::check_vec3(L, idx, "camera.position");
    glm::dvec3 p{v.x, v.y, v.z};
    if (glm::length(p) == 0) lua::raise(L, "camera.position = {0, 0, 0} is the planet's centre");
    // Keep the world view direction: recompute heading and pitch at the new place.
    const Transform& tr = engine.registry().get<Transform>(e);
    glm::dvec3 fwd = tr.orientation * glm::dvec3(0, 0, -1);
    scene::CameraPose pose = scene::camera_pose(engine, e);
    auto lla = geo::lat_lon_alt_from_position(p, active_radius(engine));
    pose.lat_deg = geo::rad_to_deg(lla.lat_rad);
    pose.lon_deg = geo::rad_to_deg(lla.lon_rad);
    pose.alt_m = lla.alt_m;
    heading_pitch_of(p, fwd, pose.heading_deg, pose.pitch_deg);
    scene::set_camera_pose(engine, e, pose);
  };
  Property look;
  look.name = "look_at";
  look.type = PropType::vec3;
  look.unit = "m";
  look.doc = "point to look at (planet-centred frame); reading gives the point 1 km ahead";
  look.get = [](lua_State* L, Entity e) {
    const Transform& tr = engine_of(L).registry().get<Transform>(e);
    glm::dvec3 p = tr.position_m + 1000.0 * (tr.orientation * glm::dvec3(0, 0, -1));
    lua::push_vec3(L, p.x, p.y, p.z);
  };
  look.set = [](lua_State* L, Entity e, int idx) {
    Engine& engine = engine_of(L);
    lua::Vec3 v = lua::check_vec3(L, idx, "camera.look_at");
    glm::dvec3 pos = engine.registry().get<Transform>(e).position_m;
    glm::dvec3 d = glm::dvec3{v.x, v.y, v.z} - pos;
    if (!(glm::length(d) > 0)) lua::raise(L, "camera.look_at equals the camera's position");
    scene::CameraPose pose = scene::camera_pose(engine, e);
    heading_pitch_of(pos, d, pose.heading_deg, pose.pitch_deg);
    scene::set_camera_pose(engine, e, pose);
  };
  Property active;
  active.name = "active";
  active.type = PropType::boolean;
  active.writable = false;
  active.doc = "whether this is the camera that renders (cam:activate() picks it)";
  active.get = [](lua_State* L, Entity e) {
    lua_pushboolean(L, scene::active_camera(engine_of(L)) == e);
  };
  t.properties.push_back(pos);
  t.properties.push_back(look);
  t.properties.push_back(active);
  t.methods = {
      {"activate", "cam:activate()", "makes this the active camera"},
      {"destroy", "cam:destroy()", "removes the camera; the handle becomes stale"},
      {"set", "cam:set{field = value, ...}", "writes several fields, each validated"},
      {"fly", "cam:fly(keyframes [, {ease = true}])",
       "flies through keyframes {t = s, lat_deg, lon_deg, alt_m, heading_deg, pitch_deg, fov_deg}"
       " in simulation time: smooth on the sphere and in altitude, easing in and out"},
  };
  return t;
}

// --- sun --------------------------------------------------------------------------------

glm::dvec3 sun_reference_point(Engine& engine) {
  Entity cam = scene::active_camera(engine);
  glm::dvec3 at = cam.valid() ? engine.registry().get<Transform>(cam).position_m : glm::dvec3(1, 0, 0);
  return glm::length(at) > 0 ? at : glm::dvec3(1, 0, 0);
}

void sun_zenith_azimuth(Engine& engine, double& zenith, double& azimuth) {
  glm::dvec3 d = engine.registry().get<Sun>(scene::sun(engine)).direction;
  double heading = 0, pitch = 0;
  heading_pitch_of(sun_reference_point(engine), d, heading, pitch);
  zenith = 90.0 - pitch;
  azimuth = heading < 0 ? heading + 360.0 : heading;
}

ObjectType make_sun_type() {
  ObjectType t;
  t.name = "sun";
  t.doc = "the sun (one per engine); changing it recomputes no table";
  Property zen;
  zen.name = "zenith_deg";
  zen.unit = "deg";
  zen.min = 0;
  zen.max = 180;
  zen.doc = "angle from the zenith at the active camera's ground point";
  zen.get = [](lua_State* L, Entity) {
    double z, a;
    sun_zenith_azimuth(engine_of(L), z, a);
    lua_pushnumber(L, z);
  };
  zen.set = [](lua_State* L, Entity, int idx) {
    double z, a;
    sun_zenith_azimuth(engine_of(L), z, a);
    scene::set_sun_zenith_azimuth(engine_of(L), lua_tonumber(L, idx), a);
  };
  Property az = zen;
  az.name = "azimuth_deg";
  az.min = -360;
  az.max = 360;
  az.doc = "azimuth clockwise from north at the active camera's ground point";
  az.get = [](lua_State* L, Entity) {
    double z, a;
    sun_zenith_azimuth(engine_of(L), z, a);
    lua_pushnumber(L, a);
  };
  az.set = [](lua_State* L, Entity, int idx) {
    double z, a;
    sun_zenith_azimuth(engine_of(L), z, a);
    scene::set_sun_zenith_azimuth(engine_of(L), z, lua_tonumber(L, idx));
  };
  Property dir;
  dir.name = "direction";
  dir.type = PropType::vec3;
  dir.doc = "unit vector towards the sun, planet-centred frame (normalised on write)";
  dir.get = [](lua_State* L, Entity e) {
    glm::dvec3 d = engine_of(L).registry().get<Sun>(e).direction;
    lua::push_vec3(L, d.x, d.y, d.z);
  };
  dir.set = [](lua_State* L, Entity, int idx) {
    lua::Vec3 v = lua::check_vec3(L, idx, "sun.direction");
    glm::dvec3 d{v.x, v.y, v.z};
    if (!(glm::length(d) > 0)) lua::raise(L, "sun.direction = {0, 0, 0} has no direction");
    scene::set_sun_direction(engine_of(L), d);
  };
  t.properties = {zen, az, dir};
  t.methods = {
      {"set", "sun:set{field = value, ...}", "writes several fields, each validated"},
      {"animate", "sun:animate{to = {zenith_deg =, azimuth_deg =}, duration_s = s [, from = {...}]}",
       "moves the sun in simulation time, easing in and out (a sunrise)"},
  };
  return t;
}

// --- settings ---------------------------------------------------------------------------

template <class T, T SceneSettings::*Field>
Property settings_number(const char* name, const char* unit, double lo, double hi, const char* doc,
                         bool integer = false) {
  Property p;
  p.name = name;
  p.unit = unit;
  p.min = lo;
  p.max = hi;
  p.doc = doc;
  p.type = integer ? PropType::integer : PropType::number;
  p.get = [](lua_State* L, Entity) {
    if constexpr (std::is_integral_v<T>) {
      lua_pushinteger(L, engine_of(L).settings().*Field);
    } else {
      lua_pushnumber(L, engine_of(L).settings().*Field);
    }
  };
  p.set = [](lua_State* L, Entity, int idx) {
    T v = static_cast<T>(lua_tonumber(L, idx));
    engine_of(L).patch_settings([&](SceneSettings& s) { s.*Field = v; });
  };
  return p;
}

ObjectType make_settings_type() {
  ObjectType t;
  t.name = "settings";
  t.doc = "scene settings (orrery.settings); exposure is render-time only";
  t.properties = {
      settings_number<double, &SceneSettings::exposure>("exposure", "", 1e-6, 1e6,
                                                       "exposure before tone mapping; recomputes no table"),
      settings_number<double, &SceneSettings::terrain_pixel_error>(
          "terrain_pixel_error", "px", 0.05, 100, "terrain LOD screen-space error"),
      settings_number<int, &SceneSettings::table_size_h>("table_size_h", "", 2, 1024,
                                                         "scattering table: heights", true),
      settings_number<int, &SceneSettings::table_size_s>("table_size_s", "", 2, 1024,
                                                         "scattering table: sun angles", true),
      settings_number<int, &SceneSettings::table_size_v>("table_size_v", "", 2, 1024,
                                                         "scattering table: view angles", true),
  };
  Property eq8;
  eq8.name = "eq8";
  eq8.type = PropType::choice;
  eq8.choices = {"paper", "corrected"};
  eq8.doc = "the paper's Eq. 8 as printed, or corrected";
  eq8.get = [](lua_State* L, Entity) {
    lua_pushstring(L, engine_of(L).settings().eq8 == Eq8Variant::paper ? "paper" : "corrected");
  };
  eq8.set = [](lua_State* L, Entity, int idx) {
    Eq8Variant v = std::string(lua_tostring(L, idx)) == "paper" ? Eq8Variant::paper : Eq8Variant::corrected;
    engine_of(L).patch_settings([&](SceneSettings& s) { s.eq8 = v; });
  };
  Property par = eq8;
  par.name = "parameterisation";
  par.choices = {"paper", "improved"};
  par.doc = "table parameterisation: the paper's, or the improved one";
  par.get = [](lua_State* L, Entity) {
    lua_pushstring(L, engine_of(L).settings().parameterisation == TableParameterisation::paper ? "paper"
                                                                                              : "improved");
  };
  par.set = [](lua_State* L, Entity, int idx) {
    auto v = std::string(lua_tostring(L, idx)) == "paper" ? TableParameterisation::paper
                                                          : TableParameterisation::improved;
    engine_of(L).patch_settings([&](SceneSettings& s) { s.parameterisation = v; });
  };
  t.properties.push_back(eq8);
  t.properties.push_back(par);
  t.methods = {{"set", "orrery.settings:set{field = value, ...}", "writes several fields"}};
  return t;
}

// --- planet -----------------------------------------------------------------------------

std::string hex(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

template <class V>
void hash_vector(Hasher& h, const V& v) {
  h.bytes(v.data(), v.size() * sizeof(v[0]));
}

// Generations count rebuilds; the checksum is of the bytes, so a test can tell that
// skipped work really did not happen (not only that a counter says so).
void push_planet_tables(lua_State* L, Entity e) {
  const auto* service = engine_of(L).try_service<atmosphere::AtmosphereTables>();
  const atmosphere::PlanetTables* pt = service ? service->find(e) : nullptr;
  if (!pt) {
    lua_pushnil(L);
    return;
  }
  auto entry = [&](const char* name, std::uint64_t generation, std::uint64_t key, std::uint64_t checksum) {
    lua_createtable(L, 0, 3);
    lua_pushinteger(L, static_cast<lua_Integer>(generation));
    lua_setfield(L, -2, "generation");
    lua_pushstring(L, hex(key).c_str());
    lua_setfield(L, -2, "key");
    lua_pushstring(L, hex(checksum).c_str());
    lua_setfield(L, -2, "checksum");
    lua_setfield(L, -2, name);
  };
  lua_createtable(L, 0, 3);
  if (pt->transmittance) {
    Hasher h;
    hash_vector(h, pt->transmittance->rgba);
    entry("transmittance", pt->transmittance_generation, pt->transmittance->key, h.digest());
  }
  if (pt->scattering) {
    Hasher h;
    hash_vector(h, pt->scattering->rayleigh_rgba);
    hash_vector(h, pt->scattering->mie_rgba);
    entry("scattering", pt->scattering_generation, pt->scattering->key, h.digest());
  }
  if (pt->phase) {
    Hasher h;
    hash_vector(h, pt->phase->rg);
    entry("phase", pt->phase_generation, pt->phase->key, h.digest());
  }
}

ObjectType make_planet_type() {
  ObjectType t;
  t.name = "planet";
  t.doc = "a planet with its atmosphere and terrain; the first one is the active planet";
  Property name;
  name.name = "name";
  name.type = PropType::string;
  name.writable = false;
  name.doc = "unique name: the preset's, \"earth#2\" for a second one, or the table's name";
  name.get = [](lua_State* L, Entity e) {
    lua_pushstring(L, engine_of(L).registry().get<Planet>(e).name.c_str());
  };
  Property preset = name;
  preset.name = "preset";
  preset.doc = "preset it was made from";
  preset.get = [](lua_State* L, Entity e) {
    lua_pushstring(L, engine_of(L).registry().get<Planet>(e).preset.c_str());
  };
  Property radius = name;
  radius.name = "radius_m";
  radius.type = PropType::number;
  radius.unit = "m";
  radius.doc = "reference radius (sea level, areoid): alt_m is measured from here";
  radius.get = [](lua_State* L, Entity e) {
    lua_pushnumber(L, engine_of(L).registry().get<Planet>(e).reference_radius_m);
  };
  Property atmo;
  atmo.name = "atmosphere";
  atmo.type = PropType::object;
  atmo.doc = "live view of the atmosphere parameters (help(planet.atmosphere)); "
             "assign a table to replace them";
  atmo.get = [](lua_State* L, Entity e) { push_atmosphere_view(L, e); };
  atmo.set = [](lua_State* L, Entity e, int idx) { assign_atmosphere(L, e, idx); };
  Property terrain;
  terrain.name = "terrain";
  terrain.type = PropType::object;
  terrain.writable = false;
  terrain.doc = "elevation and colour sources, pixel error; terrain:export_gltf{...}";
  terrain.get = [](lua_State* L, Entity e) { push_handle(L, e, terrain_type()); };
  Property active;
  active.name = "active";
  active.type = PropType::boolean;
  active.writable = false;
  active.doc = "whether this planet is the one rendered";
  active.get = [](lua_State* L, Entity e) { lua_pushboolean(L, scene::active_planet(engine_of(L)) == e); };
  Property tables;
  tables.name = "tables";
  tables.type = PropType::object;
  tables.writable = false;
  tables.doc = "the planet's precomputed tables: {transmittance =, scattering =, phase =}, each "
               "{generation =, key =, checksum =} (nil before the first frame)";
  tables.get = [](lua_State* L, Entity e) { push_planet_tables(L, e); };
  t.properties = {name, preset, radius, atmo, terrain, active, tables};
  t.methods = {
      {"activate", "planet:activate()", "makes this the active planet"},
      {"destroy", "planet:destroy()", "removes the planet; the handle becomes stale"},
      {"set", "planet:set{atmosphere = ...}", "writes several fields"},
  };
  return t;
}

// The planet's TerrainComponent, created from its preset on first write.
const terrain::TerrainComponent& terrain_of(Engine& engine, Entity planet) {
  Registry& reg = engine.registry();
  if (!reg.has<terrain::TerrainComponent>(planet))
    reg.emplace<terrain::TerrainComponent>(planet, terrain::terrain_preset(reg.get<Planet>(planet).preset));
  return reg.get<terrain::TerrainComponent>(planet);
}

template <class Fn>
void patch_terrain(Engine& engine, Entity planet, Fn&& fn) {
  terrain_of(engine, planet);
  engine.registry().patch<terrain::TerrainComponent>(planet, std::forward<Fn>(fn));
}

template <std::string terrain::TerrainSources::*Field>
Property terrain_string(const char* name, const char* doc) {
  Property p;
  p.name = name;
  p.type = PropType::string;
  p.doc = doc;
  p.get = [](lua_State* L, Entity e) {
    lua_pushstring(L, (terrain_of(engine_of(L), e).sources.*Field).c_str());
  };
  p.set = [](lua_State* L, Entity e, int idx) {
    std::string v = lua_tostring(L, idx);
    patch_terrain(engine_of(L), e, [&](terrain::TerrainComponent& t) { t.sources.*Field = v; });
  };
  return p;
}

ObjectType make_terrain_type() {
  ObjectType t;
  t.name = "terrain";
  t.doc = "a planet's terrain: elevation and colour sources, pixel error";
  Property pe;
  pe.name = "pixel_error";
  pe.unit = "px";
  pe.min = 0.05;
  pe.max = 100;
  pe.doc = "screen-space error of the LOD (default: orrery.settings.terrain_pixel_error)";
  pe.get = [](lua_State* L, Entity e) {
    double v = terrain_of(engine_of(L), e).lod.pixel_error;
    lua_pushnumber(L, v >= 0 ? v : engine_of(L).settings().terrain_pixel_error);
  };
  pe.set = [](lua_State* L, Entity e, int idx) {
    double v = lua_tonumber(L, idx);
    patch_terrain(engine_of(L), e, [&](terrain::TerrainComponent& c) { c.lod.pixel_error = v; });
  };
  Property detail;
  detail.name = "procedural_detail";
  detail.type = PropType::boolean;
  detail.doc = "fBm detail below the data's resolution";
  detail.get = [](lua_State* L, Entity e) {
    lua_pushboolean(L, terrain_of(engine_of(L), e).sources.procedural_detail);
  };
  detail.set = [](lua_State* L, Entity e, int idx) {
    bool v = lua_toboolean(L, idx);
    patch_terrain(engine_of(L), e, [&](terrain::TerrainComponent& c) { c.sources.procedural_detail = v; });
  };
  t.properties = {
      terrain_string<&terrain::TerrainSources::dem_path>(
          "elevation", "elevation source: a DEM file (.png, .img, .cdf/.nc); \"\" = the preset's data"),
      terrain_string<&terrain::TerrainSources::albedo_path>(
          "colour", "colour source: an RGB image; \"\" = the preset's colour map"),
      pe, detail};
  t.methods = {{"export_gltf",
                "terrain:export_gltf{lat_deg =, lon_deg =, size_m =, spacing_m = or pixel_error =, "
                "skirts = false, out = \"patch.glb\"}",
                "writes a terrain patch as binary glTF (same options as orrery export-gltf)"},
               {"set", "terrain:set{field = value, ...}", "writes several fields"}};
  return t;
}

}  // namespace

const ObjectType& planet_type() {
  static const ObjectType t = make_planet_type();
  return t;
}
const ObjectType& camera_type() {
  static const ObjectType t = make_camera_type();
  return t;
}
const ObjectType& sun_type() {
  static const ObjectType t = make_sun_type();
  return t;
}
const ObjectType& settings_type() {
  static const ObjectType t = make_settings_type();
  return t;
}
const ObjectType& terrain_type() {
  static const ObjectType t = make_terrain_type();
  return t;
}

namespace {

// --- methods ----------------------------------------------------------------------------

int camera_activate(lua_State* L) {
  Handle& h = check_handle(L, 1, camera_type(), "cam:activate: self");
  scene::set_active_camera(engine_of(L), h.entity);
  lua_settop(L, 1);
  return 1;
}

int planet_activate(lua_State* L) {
  Handle& h = check_handle(L, 1, planet_type(), "planet:activate: self");
  scene::set_active_planet(engine_of(L), h.entity);
  lua_settop(L, 1);
  return 1;
}

int entity_destroy(lua_State* L) {
  Handle* h = to_handle(L, 1);
  if (!h) lua::raise(L, "destroy: call it as object:destroy()");
  check_handle(L, 1, *h->type, "destroy: self");
  engine_of(L).registry().destroy(h->entity);
  return 0;
}

int terrain_export_gltf(lua_State* L) {
  ScriptHost::Impl& h = host_of(L);
  Handle& self = check_handle(L, 1, terrain_type(), "terrain:export_gltf: self");
  if (!lua_istable(L, 2))
    lua::raise(L, "terrain:export_gltf: expected {lat_deg =, lon_deg =, size_m =, spacing_m = or pixel_error =, "
                  "skirts =, out =}");
  terrain::GltfExportOptions o;
  o.sources = terrain_of(h.engine, self.entity).sources;
  struct Num {
    const char* name;
    double* field;
    double lo, hi;
  };
  const Num nums[] = {{"lat_deg", &o.lat_deg, -90, 90},         {"lon_deg", &o.lon_deg, -360, 360},
                      {"size_m", &o.size_m, 1, 1e7},            {"spacing_m", &o.spacing_m, 0, 1e6},
                      {"pixel_error", &o.pixel_error, 0, 1000}};
  for (const auto& key : lua::string_keys(L, 2)) {
    bool known = key == "skirts" || key == "out";
    for (const auto& n : nums) known = known || key == n.name;
    if (!known)
      lua::raise(L, "terrain:export_gltf: unknown option '" + key +
                        "'; options: lat_deg, lon_deg, size_m, spacing_m, pixel_error, skirts, out");
  }
  for (const auto& n : nums) {
    if (lua_getfield(L, 2, n.name) != LUA_TNIL) {
      std::string what = std::string("terrain:export_gltf: ") + n.name;
      double v = lua::check_finite(L, -1, what.c_str());
      if (v < n.lo || v > n.hi)
        lua::raise(L, what + " = " + lua::format_number(v) + " is outside [" + lua::format_number(n.lo) + ", " +
                          lua::format_number(n.hi) + "]");
      *n.field = v;
    }
    lua_pop(L, 1);
  }
  if (o.spacing_m > 0 && o.pixel_error > 0)
    lua::raise(L, "terrain:export_gltf: give spacing_m or pixel_error, not both");
  if (lua_getfield(L, 2, "skirts") != LUA_TNIL) {
    if (!lua_isboolean(L, -1)) lua::raise(L, "terrain:export_gltf: skirts must be true or false");
    o.skirts = lua_toboolean(L, -1);
  }
  lua_pop(L, 1);
  std::string out = "patch.glb";
  if (lua_getfield(L, 2, "out") != LUA_TNIL) out = lua::check_string(L, -1, "terrain:export_gltf: out");
  lua_pop(L, 1);
  o.out = h.output_path(out, "terrain:export_gltf: out");
  terrain::validate(o);
  {
    BudgetPause pause(h);
    terrain::export_gltf(o, h.engine.data_path());
  }
  lua_pushstring(L, o.out.string().c_str());
  return 1;
}

// --- functions --------------------------------------------------------------------------

int api_planet(lua_State* L) {
  Engine& engine = engine_of(L);
  if (lua_type(L, 1) == LUA_TSTRING) {
    Entity e = scene::create_planet(engine, lua_tostring(L, 1));
    ensure_planet_atmosphere(engine, e);
    push_handle(L, e, planet_type());
    return 1;
  }
  if (!lua_istable(L, 1))
    lua::raise(L, std::string("orrery.planet: expected \"earth\", \"earth-paper\", \"mars\" or a table "
                              "{name =, preset =, atmosphere =, terrain =}, got ") +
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
    if (taken) lua::raise(L, "orrery.planet: name = \"" + name + "\" is already used by another planet");
  }
  lua_pop(L, 1);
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
                        "'; fields: lat_deg, lon_deg, alt_m, heading_deg, pitch_deg, fov_deg, position, look_at");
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
    for (const char* k : {"lat_deg", "lon_deg", "alt_m", "heading_deg", "pitch_deg"}) {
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
    e = scene::create_camera(engine, pose);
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
  lua_createtable(L, 0, 16);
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
  h.engine.update(dt);  // counted in the budget, so an endless step loop is stopped too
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
  {
    BudgetPause pause(h);
    h.render_frame(w, ht, path, 0.0);
  }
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
      {"planet", "orrery.planet(\"earth\" | \"earth-paper\" | \"mars\" | {name =, preset =, atmosphere =, terrain =})",
       "creates a planet; the first one is the active planet"},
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
    for (const auto& fi : atmosphere::field_infos())
      if (fi.name == aq || fi.name == q)
        return fi.name + ": [" + lua::format_number(fi.min_value) + ", " + lua::format_number(fi.max_value) +
               "] " + fi.unit + (fi.rgb ? " (r, g, b)" : "") + "\n  " + fi.doc + "\n";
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
  host_of(L).engine.update(lua_tonumber(L, 1));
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

  register_type(L, planet_type(), {{"activate", lua::guarded<planet_activate>},
                                   {"destroy", lua::guarded<entity_destroy>}});
  register_type(L, camera_type(), {{"activate", lua::guarded<camera_activate>},
                                   {"destroy", lua::guarded<entity_destroy>}});
  register_type(L, sun_type(), {});
  register_type(L, settings_type(), {});
  register_type(L, terrain_type(), {{"export_gltf", lua::guarded<terrain_export_gltf>}});
  register_atmosphere_view(L);

  lua_newtable(L);  // orrery
  set_function(L, "planet", lua::guarded<api_planet>, "planet");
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
