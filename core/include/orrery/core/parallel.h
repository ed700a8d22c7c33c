#pragma once
// parallel_for over [0, n) on `threads` worker threads (0 = all hardware threads).
// Work is split into contiguous chunks; results must not depend on the thread count
// (each index writes its own outputs), which keeps tables byte-identical for 1, 2, 8.
#include <cstddef>
#include <functional>

namespace orrery {

unsigned hardware_threads();
void parallel_for(std::size_t n, unsigned threads, const std::function<void(std::size_t)>& fn);

// Progress callback: fraction done in [0,1]; return false to cancel.
using ProgressFn = std::function<bool(double fraction)>;

}  // namespace orrery
