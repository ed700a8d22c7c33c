#pragma once
// Shared options of the render benchmarks: --out DIR --frames K --width W --height H,
// --scene NAME (only that scene, for a bench that sets accepts_scene) and named integer extras. Exits with status 2 and a message on anything else.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "../bench_help.h"

namespace orrery::bench {

struct BenchArgs {
  std::filesystem::path out = "bench_out";
  int frames = 5, width = 800, height = 600;
  std::string scene;          // empty: every scene
  bool accepts_scene = false;  // set by a bench that has several scenes (else --scene is an error)
  std::map<std::string, int> extra;  // name (without --) -> value, defaults preset by the caller

  void parse(int argc, char** argv) {
    std::string usage = std::string("usage: ") + argv[0] + " [--out DIR] [--frames K] [--width W] [--height H]";
    if (accepts_scene) usage += " [--scene NAME]";
    for (const auto& [name, value] : extra) usage += " [--" + name + " N]";
    usage += "\n  (integers in [1, 100000]; defaults: --out " + out.string() + " --frames " + std::to_string(frames) +
             " --width " + std::to_string(width) + " --height " + std::to_string(height) + ")";
    exit_if_help(argc, argv, usage.c_str());
    for (int i = 1; i < argc; i += 2) {
      std::string a = argv[i];
      if (i + 1 >= argc) fail("option " + a + " needs a value");
      std::string v = argv[i + 1];
      if (a == "--out") out = v;
      else if (a == "--frames") frames = positive(a, v);
      else if (a == "--width") width = positive(a, v);
      else if (a == "--height") height = positive(a, v);
      else if (a == "--scene" && accepts_scene) scene = v;
      else if (a.rfind("--", 0) == 0 && extra.count(a.substr(2))) extra[a.substr(2)] = positive(a, v);
      else fail("unknown option " + a);
    }
  }

  // Whether a bench runs the scene called name (every scene without --scene).
  bool wants(const std::string& name) const { return scene.empty() || scene == name; }

 private:
  [[noreturn]] static void fail(const std::string& m) {
    std::fprintf(stderr, "%s\n", m.c_str());
    std::exit(2);
  }
  static int positive(const std::string& name, const std::string& v) {
    long n = 0;
    if (!parse_int(v, 1, 100000, n)) fail(name + " = '" + v + "' is not an integer in [1, 100000]");
    return static_cast<int>(n);
  }
};

}  // namespace orrery::bench
