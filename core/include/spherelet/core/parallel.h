#pragma once

// Splitting a loop over the machine's cores. The builder's stages (sampling, areas, stencils,
// bounds) are loops whose iterations write disjoint outputs, so they split into contiguous
// ranges with no locking; results do not depend on how many workers ran, which keeps a build's
// file byte-identical from machine to machine.

#include <cstddef>
#include <functional>
#include <vector>

namespace spherelet {

// The workers parallel_for uses: the hardware's threads, at least 1 and at most 8 (the stages
// are memory-bound well before that).
unsigned worker_count();

// Calls body(begin, end) on disjoint contiguous ranges that cover [0, n) in order, one range per
// worker, each on its own thread (the caller's included). Loops shorter than `grain` per worker
// run on the caller's thread alone, as does everything where no thread can be started (a
// WebAssembly build without threads). The first exception a range throws is rethrown here after
// every range has finished.
void parallel_for(size_t n, const std::function<void(size_t begin, size_t end)>& body,
                  size_t grain = size_t{1} << 15);

// Runs the tasks at the same time, one per worker at most (tasks beyond the workers wait for a
// free one, in order); rethrows the first exception once all have finished.
void run_concurrently(const std::vector<std::function<void()>>& tasks);

}  // namespace spherelet
