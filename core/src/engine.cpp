#include "orrery/core/engine.h"

#include <chrono>

namespace orrery {

Engine::Engine() {
  settings_ = registry_.create();
  registry_.emplace<SceneSettings>(settings_, SceneSettings{});
}

Engine::~Engine() = default;

const FrameStats& Engine::update(double dt_s) {
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  sim_time_s_ += dt_s;
  current_.frame = frame_;
  current_.sim_time_s = sim_time_s_;
  schedule_.run(*this, current_, dt_s);
  current_.frame_ms += std::chrono::duration<double, std::milli>(clock::now() - t0).count();
  last_ = std::move(current_);
  current_ = FrameStats{};
  ++frame_;
  return last_;
}

}  // namespace orrery
