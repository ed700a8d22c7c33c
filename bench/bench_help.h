#pragma once
// `--help` / `-h` for every benchmark: the usage on stdout and exit 0, before any option is
// parsed (so that it never reads as an option missing its value, or as a planet's name).
#include <cstdio>
#include <cstdlib>
#include <string>

namespace orrery::bench {

inline void exit_if_help(int argc, char** argv, const char* usage) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("%s\n", usage);
      std::exit(0);
    }
  }
}

// A whole decimal integer in [lo, hi], or nothing.
inline bool parse_int(const std::string& v, long lo, long hi, long& out) {
  char* end = nullptr;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || n < lo || n > hi) return false;
  out = n;
  return true;
}

}  // namespace orrery::bench
