#pragma once
// An explicit ordered schedule of systems. Each system has a cheap run_if that decides
// from change ticks (and the scene's needs) whether it has work; skipped systems cost
// one predicate call and are recorded with their reason.
#include <functional>
#include <string>
#include <vector>

#include "orrery/core/entity.h"

namespace orrery {

class Engine;
struct FrameStats;

struct SystemContext {
  Engine& engine;
  FrameStats& stats;
  Tick last_run;  // tick at which this system last ran (0 = never)
  double dt_s;
};

// run_if returns empty string to run, or the reason to skip ("inputs unchanged", ...).
using RunIf = std::function<std::string(const SystemContext&)>;
using SystemFn = std::function<void(SystemContext&)>;

class Schedule {
 public:
  // Appends a system; names must be unique. Systems run in insertion order unless
  // placed with add_before.
  void add(std::string name, RunIf run_if, SystemFn fn);
  void add_before(const std::string& before, std::string name, RunIf run_if, SystemFn fn);
  bool contains(const std::string& name) const;
  void remove(const std::string& name);
  std::vector<std::string> names() const;

  // Runs one frame: for each system, run_if, then fn; records in stats.
  void run(Engine& engine, FrameStats& stats, double dt_s);
  // Forces the named system to run on the next frame regardless of run_if.
  void invalidate(const std::string& name);

 private:
  struct Entry {
    std::string name;
    RunIf run_if;
    SystemFn fn;
    Tick last_run = 0;
    bool forced = false;
  };
  std::vector<Entry> systems_;
};

}  // namespace orrery
