#include "planet_atmosphere.h"

#include "orrery/core/components.h"

namespace orrery::scripting {

namespace {
// TODO(atmosphere): replace with atmosphere::AtmosphereComponent once it lands, so the
// atmosphere system reads what scripts write.
struct ScriptedAtmosphere {
  atmosphere::AtmosphereParameters params;
};
}  // namespace

atmosphere::AtmosphereParameters planet_atmosphere(const Engine& engine, Entity planet) {
  const Registry& reg = engine.registry();
  if (const auto* a = reg.try_get<ScriptedAtmosphere>(planet)) return a->params;
  const Planet& p = reg.get<Planet>(planet);
  return atmosphere::is_preset(p.preset) ? atmosphere::preset(p.preset) : atmosphere::AtmosphereParameters{};
}

void set_planet_atmosphere(Engine& engine, Entity planet, const atmosphere::AtmosphereParameters& params) {
  Registry& reg = engine.registry();
  if (reg.has<ScriptedAtmosphere>(planet)) {
    reg.patch<ScriptedAtmosphere>(planet, [&](ScriptedAtmosphere& a) { a.params = params; });
  } else {
    reg.emplace<ScriptedAtmosphere>(planet, ScriptedAtmosphere{params});
  }
}

}  // namespace orrery::scripting
