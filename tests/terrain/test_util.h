#pragma once
#include <unistd.h>

#include <filesystem>
#include <string>

inline std::filesystem::path terrain_temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("orrery_test_terrain_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}
