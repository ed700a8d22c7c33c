#include "orrery/core/schedule.h"

#include <algorithm>
#include <chrono>

#include "orrery/core/engine.h"
#include "orrery/core/error.h"
#include "orrery/core/frame_stats.h"

namespace orrery {

void Schedule::add(std::string name, RunIf run_if, SystemFn fn) {
  if (contains(name)) throw ContractError("schedule: system '" + name + "' already exists");
  systems_.push_back(Entry{std::move(name), std::move(run_if), std::move(fn)});
}

void Schedule::add_before(const std::string& before, std::string name, RunIf run_if,
                          SystemFn fn) {
  if (contains(name)) throw ContractError("schedule: system '" + name + "' already exists");
  auto it = std::find_if(systems_.begin(), systems_.end(),
                         [&](const Entry& e) { return e.name == before; });
  if (it == systems_.end())
    throw ContractError("schedule: no system '" + before + "' to insert '" + name + "' before");
  systems_.insert(it, Entry{std::move(name), std::move(run_if), std::move(fn)});
}

bool Schedule::contains(const std::string& name) const {
  return std::any_of(systems_.begin(), systems_.end(),
                     [&](const Entry& e) { return e.name == name; });
}

void Schedule::remove(const std::string& name) {
  std::erase_if(systems_, [&](const Entry& e) { return e.name == name; });
}

std::vector<std::string> Schedule::names() const {
  std::vector<std::string> out;
  for (const auto& e : systems_) out.push_back(e.name);
  return out;
}

void Schedule::invalidate(const std::string& name) {
  for (auto& e : systems_)
    if (e.name == name) e.forced = true;
}

void Schedule::run(Engine& engine, FrameStats& stats, double dt_s) {
  using clock = std::chrono::steady_clock;
  for (auto& e : systems_) {
    SystemContext ctx{engine, stats, e.last_run, dt_s};
    std::string reason = e.forced ? std::string() : (e.run_if ? e.run_if(ctx) : std::string());
    if (!reason.empty()) {
      stats.systems_skipped.push_back(e.name);
      stats.skip_reasons[e.name] = reason;
      continue;
    }
    e.forced = false;
    auto t0 = clock::now();
    e.fn(ctx);
    stats.times_ms[e.name] += std::chrono::duration<double, std::milli>(clock::now() - t0).count();
    stats.systems_run.push_back(e.name);
    // Everything this system saw or wrote carries a tick <= last_run; advancing the clock
    // makes every later write (other systems, the host, a script) newer than that.
    e.last_run = engine.registry().tick();
    engine.registry().advance_tick();
  }
}

}  // namespace orrery
