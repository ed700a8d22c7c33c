// The API's object types: their property tables (one per type: validation, help and
// completion come from them) and their C methods.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <glm/geometric.hpp>

#include "bindings.h"
#include "host_impl.h"
#include "lua_util.h"
#include "orrery/atmosphere/atmosphere_system.h"
#include "orrery/atmosphere/quality.h"
#include "orrery/core/components.h"
#include "orrery/core/geo.h"
#include "orrery/core/hash.h"
#include "orrery/scene/scene.h"
#include "orrery/terrain/gltf_export.h"
#include "orrery/terrain/terrain_system.h"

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

// The active planet's ground height at (lat, lon): its terrain's, or 0 without one.
double ground_height_m(Engine& engine, double lat_deg, double lon_deg) {
  Entity p = scene::active_planet(engine);
  if (!p.valid() || !engine.registry().has<terrain::TerrainComponent>(p)) return 0.0;
  return engine.service<terrain::TerrainService>().height_at(engine, p, lat_deg, lon_deg);
}

ObjectType make_camera_type() {
  using P = scene::CameraPose;
  ObjectType t;
  t.name = "camera";
  t.doc = "a camera over the active planet; the newest camera is the active one";
  t.properties = {
      pose_property<&P::lat_deg>("lat_deg", "deg", scene::camera_range::lat_deg.min, scene::camera_range::lat_deg.max, "latitude of the camera"),
      pose_property<&P::lon_deg>("lon_deg", "deg", scene::camera_range::lon_deg.min, scene::camera_range::lon_deg.max, "longitude, east positive"),
      pose_property<&P::alt_m>("alt_m", "m", scene::camera_range::alt_m.min, scene::camera_range::alt_m.max,
                               "altitude above the reference radius (sea level, areoid)"),
      pose_property<&P::heading_deg>("heading_deg", "deg", scene::camera_range::heading_deg.min,
                                     scene::camera_range::heading_deg.max,
                                     "view direction clockwise from north (90 = east)"),
      pose_property<&P::pitch_deg>("pitch_deg", "deg", scene::camera_range::pitch_deg.min,
                                   scene::camera_range::pitch_deg.max,
                                   "view direction above the local horizontal (+90 = zenith)"),
      pose_property<&P::fov_deg>("fov_deg", "deg", scene::camera_range::fov_deg.min, scene::camera_range::fov_deg.max, "vertical field of view"),
  };
  // Above the ground: alt_m less the terrain's height under the camera (TerrainService::
  // height_at, the exact surface); a planet without terrain has its ground at the
  // reference radius. Writing keeps lat/lon and sets alt_m.
  Property agl;
  agl.name = "alt_agl_m";
  agl.unit = "m";
  agl.min = 0;
  agl.max = scene::camera_range::alt_m.max;
  agl.doc = "altitude above the ground under the camera (alt_m is above the reference radius)";
  agl.get = [](lua_State* L, Entity e) {
    Engine& engine = engine_of(L);
    scene::CameraPose pose = scene::camera_pose(engine, e);
    lua_pushnumber(L, pose.alt_m - ground_height_m(engine, pose.lat_deg, pose.lon_deg));
  };
  agl.set = [](lua_State* L, Entity e, int idx) {
    Engine& engine = engine_of(L);
    scene::CameraPose pose = scene::camera_pose(engine, e);
    pose.alt_m = lua_tonumber(L, idx) + ground_height_m(engine, pose.lat_deg, pose.lon_deg);
    scene::set_camera_pose(engine, e, pose);
  };
  t.properties.insert(t.properties.begin() + 3, agl);  // beside alt_m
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
    auto lla = geo::lat_lon_alt_from_position(p, scene::reference_radius(engine));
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

}  // namespace

void sun_zenith_azimuth(Engine& engine, double& zenith, double& azimuth) {
  glm::dvec3 d = engine.registry().get<Sun>(scene::sun(engine)).direction;
  double heading = 0, pitch = 0;
  heading_pitch_of(sun_reference_point(engine), d, heading, pitch);
  zenith = 90.0 - pitch;
  azimuth = heading < 0 ? heading + 360.0 : heading;
}

namespace {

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
Property settings_number(const char* name, const char* unit, double lo, double hi, const char* doc) {
  Property p;
  p.name = name;
  p.unit = unit;
  p.min = lo;
  p.max = hi;
  p.doc = doc;
  p.type = PropType::number;
  p.get = [](lua_State* L, Entity) { lua_pushnumber(L, engine_of(L).settings().*Field); };
  p.set = [](lua_State* L, Entity, int idx) {
    T v = static_cast<T>(lua_tonumber(L, idx));
    engine_of(L).patch_settings([&](SceneSettings& s) { s.*Field = v; });
  };
  return p;
}

// The atmosphere's quality settings (atmosphere/quality.h) are checked on write with the
// builder's own rule (atmosphere::set_quality), so a script hears of a bad size at the
// line that set it, not as a black sky later.
void write_quality(lua_State* L, const atmosphere::AtmosphereQuality& q, const std::string& what) {
  try {
    atmosphere::set_quality(engine_of(L), q, what);
  } catch (const Error& e) {
    lua::raise(L, e.what());
  }
}

template <int atmosphere::AtmosphereQuality::*Field>
Property table_size(const char* name, const char* doc) {
  Property p;
  p.name = name;
  p.min = atmosphere::kMinTableSize;
  p.max = atmosphere::kMaxTableSize;
  p.doc = doc;
  p.type = PropType::integer;
  p.get = [](lua_State* L, Entity) { lua_pushinteger(L, atmosphere::quality(engine_of(L)).*Field); };
  p.set = [field = std::string(name)](lua_State* L, Entity, int idx) {
    atmosphere::AtmosphereQuality q = atmosphere::quality(engine_of(L));
    q.*Field = static_cast<int>(lua_tointeger(L, idx));
    write_quality(L, q, "settings." + field + " = " + std::to_string(q.*Field));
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
      settings_number<double, &SceneSettings::exposure_adaptation_s>(
          "exposure_adaptation_s", "s", 0, 60,
          "auto exposure's time constant in simulation time (0: adapts at once)"),
      settings_number<double, &SceneSettings::terrain_pixel_error>(
          "terrain_pixel_error", "px", 0.05, 100, "terrain LOD screen-space error"),
      table_size<&atmosphere::AtmosphereQuality::table_size_h>("table_size_h", "scattering table: heights"),
      table_size<&atmosphere::AtmosphereQuality::table_size_s>("table_size_s", "scattering table: sun angles"),
      table_size<&atmosphere::AtmosphereQuality::table_size_v>("table_size_v", "scattering table: view angles"),
  };
  Property eq8;
  eq8.name = "eq8";
  eq8.type = PropType::choice;
  eq8.choices = {atmosphere::to_string(atmosphere::Eq8Form::paper), atmosphere::to_string(atmosphere::Eq8Form::corrected)};
  eq8.doc = "the paper's Eq. 8 as printed, or corrected";
  eq8.get = [](lua_State* L, Entity) { lua_pushstring(L, atmosphere::to_string(atmosphere::quality(engine_of(L)).eq8)); };
  eq8.set = [](lua_State* L, Entity, int idx) {
    atmosphere::AtmosphereQuality q = atmosphere::quality(engine_of(L));
    q.eq8 = std::string(lua_tostring(L, idx)) == "paper" ? atmosphere::Eq8Form::paper : atmosphere::Eq8Form::corrected;
    write_quality(L, q, std::string("settings.eq8 = \"") + lua_tostring(L, idx) + "\"");
  };
  Property par = eq8;
  par.name = "parameterisation";
  par.choices = {atmosphere::to_string(atmosphere::Parameterisation::paper),
                 atmosphere::to_string(atmosphere::Parameterisation::improved)};
  par.doc = "table parameterisation: the paper's, or the improved one";
  par.get = [](lua_State* L, Entity) {
    lua_pushstring(L, atmosphere::to_string(atmosphere::quality(engine_of(L)).parameterisation));
  };
  par.set = [](lua_State* L, Entity, int idx) {
    atmosphere::AtmosphereQuality q = atmosphere::quality(engine_of(L));
    q.parameterisation = std::string(lua_tostring(L, idx)) == "paper" ? atmosphere::Parameterisation::paper
                                                                       : atmosphere::Parameterisation::improved;
    write_quality(L, q, std::string("settings.parameterisation = \"") + lua_tostring(L, idx) + "\"");
  };
  // The renderer's atmosphere method and the lut method's multiple scattering, live (the
  // viewer's and the console's renderers follow them; `orrery render --method` overrides).
  Property method;
  method.name = "atmosphere_method";
  method.type = PropType::choice;
  method.choices = {"lut", "tables", "raymarch-fragment", "raymarch-vertex", "none"};
  method.doc = "how the atmosphere is drawn: lut (per-frame sky view, multiple scattering), tables (the paper's), "
               "raymarch-fragment, raymarch-vertex, none; recomputes no table";
  method.get = [](lua_State* L, Entity) { lua_pushstring(L, engine_of(L).settings().atmosphere_method.c_str()); };
  method.set = [](lua_State* L, Entity, int idx) {
    std::string v = lua_tostring(L, idx);
    engine_of(L).patch_settings([&](SceneSettings& s) { s.atmosphere_method = v; });
  };
  Property multiple;
  multiple.name = "multiple_scattering";
  multiple.type = PropType::boolean;
  multiple.doc = "the lut method's multiple scattering (Hillaire 2020); only atmosphere_method = \"lut\" has it";
  multiple.get = [](lua_State* L, Entity) { lua_pushboolean(L, engine_of(L).settings().multiple_scattering); };
  multiple.set = [](lua_State* L, Entity, int idx) {
    bool v = lua_toboolean(L, idx);
    const std::string& m = engine_of(L).settings().atmosphere_method;
    if (v && m != "lut")
      lua::raise(L, "settings.multiple_scattering = true: the " + m +
                        " method has single scattering only (set orrery.settings.atmosphere_method = \"lut\" first)");
    engine_of(L).patch_settings([&](SceneSettings& s) { s.multiple_scattering = v; });
  };
  Property shape;
  shape.name = "multiple_scattering_shape";
  shape.type = PropType::boolean;
  shape.doc = "the lut method's multiple scattering with its second order's angular shape (true), or Hillaire's "
              "isotropic closure (false: faster, 1-2 % less exact on Earth); recomputes no table";
  shape.get = [](lua_State* L, Entity) { lua_pushboolean(L, engine_of(L).settings().multiple_scattering_shape); };
  shape.set = [](lua_State* L, Entity, int idx) {
    bool v = lua_toboolean(L, idx);
    engine_of(L).patch_settings([&](SceneSettings& s) { s.multiple_scattering_shape = v; });
  };
  Property auto_exposure;
  auto_exposure.name = "auto_exposure";
  auto_exposure.type = PropType::boolean;
  auto_exposure.doc = "exposure from the frame's mean luminance, adapting over exposure_adaptation_s "
                      "(exposure is then unused); off headless, on in the viewer";
  auto_exposure.get = [](lua_State* L, Entity) { lua_pushboolean(L, engine_of(L).settings().auto_exposure); };
  auto_exposure.set = [](lua_State* L, Entity, int idx) {
    bool v = lua_toboolean(L, idx);
    engine_of(L).patch_settings([&](SceneSettings& s) { s.auto_exposure = v; });
  };
  t.properties.push_back(auto_exposure);
  t.properties.push_back(eq8);
  t.properties.push_back(par);
  t.properties.push_back(method);
  t.properties.push_back(multiple);
  t.properties.push_back(shape);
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
    hash_vector(h, pt->phase->rgba);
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

// Scripts read data files only from the data path (unless --allow-io): a name is looked
// up there, and an absolute or "../" name must resolve inside one of its directories, so
// that a script cannot probe the file system through the messages.
void check_data_file(lua_State* L, const std::string& what, const std::string& name) {
  if (name.find('\0') != std::string::npos) lua::raise(L, what + ": the file name contains a NUL byte");
  if (name.empty() || host_of(L).options.allow_io) return;
  namespace fs = std::filesystem;
  fs::path p(name);
  bool escapes = p.is_absolute();
  for (const auto& part : p) escapes = escapes || part == "..";
  if (!escapes) return;
  std::error_code ec;
  fs::path target = fs::weakly_canonical(p.is_absolute() ? p : fs::absolute(p), ec);
  const DataPath& dp = engine_of(L).data_path();
  for (const auto& dir : dp.directories()) {
    fs::path base = fs::weakly_canonical(dir, ec);
    auto [b, t] = std::mismatch(base.begin(), base.end(), target.begin(), target.end());
    if (b == base.end() && p.is_absolute()) return;
  }
  lua::raise(L, what + " = '" + name + "' is outside the data path (" + dp.describe() +
                    "); scripts read data files only there unless run with --allow-io");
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
  p.set = [field = std::string(name)](lua_State* L, Entity e, int idx) {
    std::size_t len = 0;
    const char* s = lua_tolstring(L, idx, &len);
    std::string v(s, len);
    check_data_file(L, "terrain." + field, v);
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
               {"height_at", "terrain:height_at(lat_deg, lon_deg)",
                "height of the ground above the reference radius (m): the exact surface, every detail octave "
                "(the drawn mesh is within the LOD's pixel error of it)"},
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

int terrain_height_at(lua_State* L) {
  Handle& self = check_handle(L, 1, terrain_type(), "terrain:height_at: self");
  double lat = lua::check_finite(L, 2, "terrain:height_at(lat_deg, lon_deg): lat_deg");
  double lon = lua::check_finite(L, 3, "terrain:height_at(lat_deg, lon_deg): lon_deg");
  Engine& engine = engine_of(L);
  lua_pushnumber(L, engine.service<terrain::TerrainService>().height_at(engine, self.entity, lat, lon));
  return 1;
}

int terrain_export_gltf(lua_State* L) {
  ScriptHost::Impl& h = host_of(L);
  Handle& self = check_handle(L, 1, terrain_type(), "terrain:export_gltf: self");
  if (!lua_istable(L, 2))
    lua::raise(L, "terrain:export_gltf: expected {lat_deg =, lon_deg =, size_m =, spacing_m = or pixel_error =, "
                  "skirts =, out =}");
  terrain::GltfExportOptions o;
  o.sources = terrain_of(h.engine, self.entity).sources;
  // The ranges are terrain::validate's (one range per option, ExportNaming::lua below).
  struct Num {
    const char* name;
    double* field;
  };
  const Num nums[] = {{terrain::kExportLat.lua_name, &o.lat_deg},
                      {terrain::kExportLon.lua_name, &o.lon_deg},
                      {terrain::kExportSize.lua_name, &o.size_m},
                      {terrain::kExportSpacing.lua_name, &o.spacing_m},
                      {terrain::kExportPixelError.lua_name, &o.pixel_error}};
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
      *n.field = lua::check_finite(L, -1, what.c_str());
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
  terrain::validate(o, terrain::ExportNaming::lua);
  terrain::export_gltf(o, h.engine.data_path());  // charged to the budget like Lua time
  h.after_engine_work(L);
  lua_pushstring(L, o.out.string().c_str());
  return 1;
}

}  // namespace

void register_object_types(lua_State* L) {
  register_type(L, planet_type(), {{"activate", lua::guarded<planet_activate>},
                                   {"destroy", lua::guarded<entity_destroy>}});
  register_type(L, camera_type(), {{"activate", lua::guarded<camera_activate>},
                                   {"destroy", lua::guarded<entity_destroy>}});
  register_type(L, sun_type(), {});
  register_type(L, settings_type(), {});
  register_type(L, terrain_type(), {{"export_gltf", lua::guarded<terrain_export_gltf>},
                                    {"height_at", lua::guarded<terrain_height_at>}});
}

}  // namespace orrery::scripting
