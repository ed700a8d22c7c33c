#pragma once
// `orrery view`: a GLFW window over the engine with a Dear ImGui overlay (console,
// parameter panel, stats, progress). The viewer is just a host: it owns the loop and feeds
// the engine (update, then draw); the library never polls the OS.
#include <filesystem>
#include <functional>
#include <string>

namespace orrery {
class Engine;
}

namespace orrery::viewer {

struct ViewerOptions {
  std::string planet = "earth";          // preset of the first planet
  std::filesystem::path script;          // Lua scenario, played in real time
  std::filesystem::path commands;        // input script: one console line per frame (tests)
  std::filesystem::path out_dir = ".";   // screenshots and relative script output
  int width = 1280, height = 720;
  int max_frames = 0;                    // 0 = until the window closes (or :quit)
  bool fixed_step = false;               // simulation steps 1/30 s per frame (tests)
  bool multiple_scattering_shape = false;  // SceneSettings::multiple_scattering_shape at start
                                           // (off: the frame rate first; --ms-shape on)
  std::function<void(Engine&)> configure_engine;  // called first on the viewer's engine
};

// Runs the window until closed; returns the process exit status.
int run_viewer(const ViewerOptions& options);

}  // namespace orrery::viewer
