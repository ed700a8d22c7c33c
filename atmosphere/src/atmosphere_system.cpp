#include "orrery/atmosphere/atmosphere_system.h"

#include <vector>

#include "orrery/core/components.h"
#include "orrery/core/error.h"

namespace orrery::atmosphere {

namespace {
bool same_spec(const TableSpec& a, const TableSpec& b) {
  const auto& x = a.sizes;
  const auto& y = b.sizes;
  return x.transmittance_mu == y.transmittance_mu && x.transmittance_h == y.transmittance_h &&
         x.scattering_h == y.scattering_h && x.scattering_s == y.scattering_s &&
         x.scattering_v == y.scattering_v && x.phase == y.phase &&
         a.parameterisation == b.parameterisation && a.samples == b.samples &&
         a.transmittance_samples == b.transmittance_samples;
}
}  // namespace

const PlanetTables* AtmosphereTables::find(Entity planet) const {
  auto it = planets_.find(planet);
  return it == planets_.end() ? nullptr : &it->second;
}

TableSpec AtmosphereTables::spec_for(const SceneSettings& settings) const {
  TableSpec spec;
  spec.sizes.scattering_h = settings.table_size_h;
  spec.sizes.scattering_s = settings.table_size_s;
  spec.sizes.scattering_v = settings.table_size_v;
  spec.sizes.transmittance_mu = transmittance_mu;
  spec.sizes.transmittance_h = transmittance_h;
  spec.sizes.phase = phase_size;
  spec.parameterisation = settings.parameterisation == TableParameterisation::paper
                              ? Parameterisation::paper
                              : Parameterisation::improved;
  spec.samples = samples;
  spec.transmittance_samples = std::max(samples, 32);
  spec.threads = threads;
  return spec;
}

bool AtmosphereTables::spec_changed(const SceneSettings& settings) const {
  return !last_spec_ || !same_spec(*last_spec_, spec_for(settings));
}

void AtmosphereTables::update(Engine& engine, FrameStats& stats) {
  Registry& reg = engine.registry();
  const TableSpec spec = spec_for(engine.settings());
  last_spec_ = spec;
  std::optional<TableCache> cache;
  if (cache_dir) cache.emplace(*cache_dir);

  std::vector<Entity> alive;
  reg.each<AtmosphereComponent>([&](Entity e, const AtmosphereComponent&) { alive.push_back(e); });
  // Planets whose component went away (or emptied) lose their tables.
  std::erase_if(planets_, [&](const auto& kv) {
    const auto* c = reg.try_get<AtmosphereComponent>(kv.first);
    return !c || c->params.empty();
  });
  for (Entity e : alive) {
    const AtmosphereParameters& params = reg.get<AtmosphereComponent>(e).params;
    if (params.empty()) continue;  // no atmosphere: no tables
    const Planet* planet = reg.try_get<Planet>(e);
    std::string name = planet && !planet->name.empty() ? planet->name
                                                       : "entity" + std::to_string(e.index);
    try {
      validate(params);
      PlanetTables& pt = planets_[e];
      pt.planet_name = name;
      const std::uint64_t tk = transmittance_key(params, spec);
      const std::uint64_t sk = scattering_key(params, spec);
      const std::uint64_t pk = phase_key(params, spec);
      if (!pt.transmittance || pt.transmittance->key != tk) {
        std::optional<TransmittanceTable> t;
        if (cache) t = cache->load_transmittance(tk);
        if (!t) {
          t = build_transmittance(params, spec, progress);
          if (cache) cache->store(*t);
        }
        pt.transmittance = std::make_shared<const TransmittanceTable>(std::move(*t));
        ++pt.transmittance_generation;
        stats.tables_recomputed.push_back(name + "/transmittance");
      }
      if (!pt.scattering || pt.scattering->key != sk) {
        std::optional<ScatteringTable> s;
        if (cache) s = cache->load_scattering(sk);
        if (!s) {
          s = build_scattering(params, spec, *pt.transmittance, progress);
          if (cache) cache->store(*s);
        }
        pt.scattering = std::make_shared<const ScatteringTable>(std::move(*s));
        ++pt.scattering_generation;
        stats.tables_recomputed.push_back(name + "/scattering");
      }
      if (!pt.phase || pt.phase->key != pk) {
        std::optional<PhaseTable> ph;
        if (cache) ph = cache->load_phase(pk);
        if (!ph) {
          ph = build_phase(params, spec);
          if (cache) cache->store(*ph);
        }
        pt.phase = std::make_shared<const PhaseTable>(std::move(*ph));
        ++pt.phase_generation;
        stats.tables_recomputed.push_back(name + "/phase");
      }
      pt.table_set.params = params;
      pt.table_set.spec = spec;
      pt.table_set.transmittance = pt.transmittance;
      pt.table_set.scattering = pt.scattering;
      pt.table_set.phase = pt.phase;
    } catch (const Error& err) {
      engine.logger().error("atmosphere: planet '" + name + "': " + err.what());
      planets_.erase(e);
    }
  }
  stats.add("atmosphere.planets_with_tables", static_cast<std::int64_t>(planets_.size()));
}

void register_systems(Engine& engine) {
  engine.service<AtmosphereTables>();
  engine.schedule().add(
      "atmosphere",
      [](const SystemContext& ctx) -> std::string {
        const Registry& reg = ctx.engine.registry();
        if (reg.any_changed_since<AtmosphereComponent>(ctx.last_run)) return "";
        const auto* service = ctx.engine.try_service<AtmosphereTables>();
        if (service && reg.count<AtmosphereComponent>() > 0 &&
            service->spec_changed(ctx.engine.settings()))
          return "";
        return "no AtmosphereComponent or table setting changed";
      },
      [](SystemContext& ctx) { ctx.engine.service<AtmosphereTables>().update(ctx.engine, ctx.stats); });
}

}  // namespace orrery::atmosphere
