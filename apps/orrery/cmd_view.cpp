// orrery view: the interactive viewer (needs a display; under Xvfb on headless machines).
#include <cstdio>

#include "command.h"
#include "orrery/core/engine.h"
#include "orrery/core/planets.h"
#include "viewer/viewer.h"

namespace orrery::cli {
namespace {

const char* kUsage =
    "usage: orrery view [SCRIPT.lua] [--planet earth|earth-paper|mars] [--width W --height H]\n"
    "                   [--out DIR] [--commands FILE] [--frames N] [--fixed-step]\n"
    "                   [--ms-shape on|off]\n"
    "Opens a window over the engine with a console, a parameter panel and stats.\n"
    "SCRIPT.lua plays in real time (pause and step from the Stats window or the console).\n"
    "--commands FILE feeds one console line per frame, as if typed (':' lines are viewer\n"
    "commands, ':help' lists them); --frames N closes after N frames; --out DIR receives\n"
    "screenshots (F12, the Screenshot button or ':screenshot FILE.png').\n"
    "--data-path DIR searches DIR first for data files.\n"
    "--ms-shape on|off: the lut method's multiple scattering with its second order's angular\n"
    "shape (on: as orrery render and orrery eval, within ~2 % of the Monte Carlo on Earth) or\n"
    "Hillaire's isotropic closure (off, the default here: ~10 % faster from orbit on llvmpipe,\n"
    "1-2 % less exact).\n";

int run_view(const std::vector<std::string>& argv) {
  Args args(argv, {"planet", "width", "height", "out", "commands", "frames", "ms-shape"}, {"fixed-step"}, 1);
  if (args.help()) {
    std::fputs(kUsage, stdout);
    return kOk;
  }
  viewer::ViewerOptions o;
  o.planet = args.value_or("planet", "earth");
  if (!planets::is_preset(o.planet))
    throw UsageError{"--planet '" + o.planet + "' is not one of " + planets::preset_list()};
  o.width = static_cast<int>(args.integer("width", 1280, 64, 16384));
  o.height = static_cast<int>(args.integer("height", 720, 64, 16384));
  o.out_dir = args.value_or("out", ".");
  o.commands = args.value_or("commands", "");
  o.max_frames = static_cast<int>(args.integer("frames", 0, 0, 100000000));
  o.fixed_step = args.flag("fixed-step");
  const std::string ms_shape = args.value_or("ms-shape", "off");  // the frame rate first
  if (ms_shape != "on" && ms_shape != "off")
    throw UsageError{"--ms-shape '" + ms_shape + "' is not one of on, off"};
  o.multiple_scattering_shape = ms_shape == "on";
  if (!args.positional().empty()) o.script = args.positional()[0];
  o.configure_engine = [&args](Engine& engine) {  // the window shows table progress itself
    apply_data_path(args, engine.data_path());
    install_log_sink(engine.logger());
  };
  return viewer::run_viewer(o);
}

CommandRegistrar reg{{"view", "interactive viewer window (console, parameters, stats)", kUsage, run_view}};

}  // namespace
}  // namespace orrery::cli
