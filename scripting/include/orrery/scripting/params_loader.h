#pragma once
// Loads atmosphere parameter files (Lua tables, schema in docs/atmosphere.md) in a
// sandboxed Lua state (no io, os, package, require, load, dofile). Errors are
// orrery::Error with file:line: "atmosphere.mie.g = 1.2 is outside [-0.999, 0.999]
// (scripts/mars.lua:12)".
#include <filesystem>
#include <string>

#include "orrery/atmosphere/parameters.h"

namespace orrery::scripting {

struct LoadedParams {
  atmosphere::AtmosphereParameters params;
  atmosphere::FieldSources sources;  // dotted field name -> "file:line"
  std::string base;                  // preset it started from ("" if none)
};

// A file path, or a preset name ("earth", "earth-paper", "mars"). Validates.
LoadedParams load_atmosphere_params(const std::string& file_or_preset);
// Lua source text; chunk_name appears in messages (usually the file name).
LoadedParams load_atmosphere_params_from_string(const std::string& source,
                                                const std::string& chunk_name);

}  // namespace orrery::scripting
