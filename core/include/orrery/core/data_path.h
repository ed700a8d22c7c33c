#pragma once
// The data search path. Orrery reads ../shared/data (and Debian's packaged datasets)
// in place; it never copies them. Order: directories added by the host (CLI
// --data-path), then ORRERY_DATA_PATH (colon-separated), then the compiled-in default.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace orrery {

class DataPath {
 public:
  DataPath();  // reads ORRERY_DATA_PATH and the compiled-in default
  void prepend(const std::filesystem::path& dir);
  const std::vector<std::filesystem::path>& directories() const { return dirs_; }
  // First existing file of that name in the search path; absolute paths are returned
  // as they are when they exist.
  std::optional<std::filesystem::path> find(const std::string& name) const;
  // Same, but throws orrery::Error naming the file and every directory searched.
  std::filesystem::path require(const std::string& name) const;
  std::string describe() const;

 private:
  std::vector<std::filesystem::path> dirs_;
};

}  // namespace orrery
