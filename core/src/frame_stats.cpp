#include "orrery/core/frame_stats.h"

#include <algorithm>

namespace orrery {

static bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}
bool FrameStats::ran(const std::string& system) const { return contains(systems_run, system); }
bool FrameStats::skipped(const std::string& system) const {
  return contains(systems_skipped, system);
}
bool FrameStats::recomputed(const std::string& table) const {
  return contains(tables_recomputed, table);
}

}  // namespace orrery
