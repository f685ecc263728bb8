// Analysis and synthesis of every basis at the paper's Table 2 size (tetrahedron to level 9:
// 2^19 + 2 vertices, 2^20 faces) and at icosahedron level 10, beside a memory-bandwidth
// reference: one streaming read+write pass over the same coefficient array per level.
//
//   build/release/bench/spherelet_transform_bench --benchmark_format=json
//
// Names: analysis/<basis>/<shape>/<level>, synthesis/<basis>/<shape>/<level>,
// bandwidth/<shape>/<level>, setup/<shape>/<level> (building the forest). items_per_second counts
// the coefficients of the finest level.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "spherelet/core/quadrature.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {
namespace {

// One forest alive at a time: the icosahedron at level 10 alone takes about 1 GB.
const GeodesicForest& forest_for(ShapeKind shape, int level) {
  static std::unique_ptr<GeodesicForest> forest;
  if (!forest || forest->shape_kind() != shape || forest->level() != level) {
    forest.reset();
    forest = std::make_unique<GeodesicForest>(shape, level);
  }
  return *forest;
}

FlatVector<double> smooth_samples(size_t n) {
  FlatVector<double> c(n);
  for (size_t i = 0; i < n; ++i) c[i] = std::sin(0.001 * static_cast<double>(i));
  return c;
}

void run_transform(benchmark::State& state, ShapeKind shape, int level, Basis basis,
                   bool analysis) {
  const GeodesicForest& forest = forest_for(shape, level);
  const auto t = make_transform(forest, basis);
  const FlatVector<double> input = smooth_samples(t->coefficient_count(level));
  FlatVector<double> c = input;
  for (auto _ : state) {
    // Start every run from the same samples: transforming a transform's output again and again
    // drifts into denormal numbers, which would time the FPU's slow path instead of the codec.
    state.PauseTiming();
    std::copy(input.begin(), input.end(), c.begin());
    state.ResumeTiming();
    if (analysis) {
      t->analyse(c, level);
    } else {
      t->synthesise(c, 0, level);
    }
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(c.size()));
  state.counters["coefficients"] = static_cast<double>(c.size());
}

// Building the forest: vertices, faces, neighbours and stencils of every level.
void run_setup(benchmark::State& state, ShapeKind shape, int level) {
  size_t bytes = 0;
  for (auto _ : state) {
    const GeodesicForest forest(shape, level);
    bytes = forest.memory_bytes();
    benchmark::DoNotOptimize(forest.positions().data());
  }
  state.counters["table_MB"] = static_cast<double>(bytes) / 1e6;
}

// The reference: per level, read and write every coefficient new at that level once.
void run_bandwidth(benchmark::State& state, ShapeKind shape, int level) {
  const GeodesicForest& forest = forest_for(shape, level);
  FlatVector<double> c = smooth_samples(forest.vertex_count(level));
  for (auto _ : state) {
    for (int j = level - 1; j >= 0; --j) {
      double* p = c.data();
      const uint32_t end = forest.vertex_count(j + 1);
      for (uint32_t m = forest.vertex_count(j); m < end; ++m) p[m] = 0.5 * p[m] + 0.25;
    }
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(c.size()));
}

void register_all() {
  const std::pair<ShapeKind, int> sizes[] = {{ShapeKind::kTetrahedron, 9},
                                             {ShapeKind::kIcosahedron, 10}};
  for (const auto& [shape, level] : sizes) {
    const std::string where = "/" + std::string(shape_name(shape)) + "/" + std::to_string(level);
    benchmark::RegisterBenchmark(("setup" + where).c_str(), run_setup, shape, level)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations(3);
    benchmark::RegisterBenchmark(("bandwidth" + where).c_str(), run_bandwidth, shape, level)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    for (Basis basis : all_bases()) {
      // The Lazy wavelet computes nothing in this layout (section 3.3): there is nothing to time,
      // and an empty timed region would make the harness repeat the untimed reset forever.
      if (basis == Basis::kLazy) continue;
      const std::string name = std::string(basis_name(basis)) + where;
      for (bool analysis : {true, false}) {
        benchmark::RegisterBenchmark(((analysis ? "analysis/" : "synthesis/") + name).c_str(),
                                     run_transform, shape, level, basis, analysis)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
      }
    }
  }
}

}  // namespace
}  // namespace spherelet

int main(int argc, char** argv) {
  spherelet::register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
