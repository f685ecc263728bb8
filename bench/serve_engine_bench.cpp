// The serving engine (forest_service.h, store_synthesis.h) on a real forest file, without HTTP:
// what /v1/region's first byte and whole stream cost in selection, and /v1/elevation from the
// store alone against the dense synthesis it replaces (the peer, same forest, same points).
//
//   build/release/bench/spherelet_serve_engine_bench FOREST [google-benchmark flags]
//
// FOREST: e.g. the ETOPO5 icosahedron level-10 forest of `spherelet build --basis butterfly`.
// Names: region/first_level (RegionWalk's first non-empty level: what the first chunk waits for),
// region/all (ForestService::region: every level), elevation/store/cut:C and
// elevation/dense/cut:C (items_per_second counts queries). The dense peer builds the level-L
// forest, transform and coefficients once (about 1.3 GB at level 10), as ForestService did.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "spherelet/core/point_synthesis.h"
#include "spherelet/core/wavelet_transform.h"
#include "spherelet/service/forest_service.h"
#include "spherelet/store/forest_builder.h"
#include "spherelet/store/store_synthesis.h"

namespace spherelet {
namespace {

std::string g_path;

const ForestService& service() {
  static std::unique_ptr<ForestService> s = [] {
    std::string error;
    auto opened = ForestService::open(g_path, &error);
    if (!opened) {
      std::fprintf(stderr, "%s\n", error.c_str());
      std::exit(1);
    }
    return opened;
  }();
  return *s;
}

// The 10 x 10 degree box of bench/run-serve-vs-nginx.sh (the Himalaya), at E = 50 m.
constexpr LatLonBox kBox{80, 20, 90, 30};
constexpr double kError = 50;

void region_first_level(benchmark::State& state) {
  size_t n = 0;
  for (auto _ : state) {
    RegionWalk walk(service(), kBox, kError);
    std::vector<TriangleId> ids;
    walk.next(ids);
    n = ids.size();
    benchmark::DoNotOptimize(ids.data());
  }
  state.counters["patches"] = static_cast<double>(n);
}
BENCHMARK(region_first_level)->Name("region/first_level")->Unit(benchmark::kMicrosecond);

void region_all(benchmark::State& state) {
  size_t n = 0;
  for (auto _ : state) {
    const auto ids = service().region(kBox, kError);
    n = ids.size();
    benchmark::DoNotOptimize(ids.data());
  }
  state.counters["patches"] = static_cast<double>(n);
}
BENCHMARK(region_all)->Name("region/all")->Unit(benchmark::kMillisecond);

std::vector<LatLon> points() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> lat(-90, 90), lon(-180, 180);
  std::vector<LatLon> p(4096);
  for (LatLon& q : p) q = {lat(rng), lon(rng)};
  return p;
}

void elevation_store(benchmark::State& state) {
  static const StoreSynthesis s(service().store());
  const auto p = points();
  const int cut = static_cast<int>(state.range(0));
  size_t i = 0;
  const size_t before = s.gammas().decoded_count();
  for (auto _ : state) benchmark::DoNotOptimize(s.value_at(p[i++ % p.size()], cut));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  // Patches decoded per point (misses of the bounded cache): random points share few.
  state.counters["decoded"] = static_cast<double>(s.gammas().decoded_count() - before) /
                              static_cast<double>(state.iterations());
}

struct Dense {
  std::unique_ptr<GeodesicForest> forest;
  std::unique_ptr<WaveletTransform> transform;
  FlatVector<double> c;
  std::unique_ptr<DenseCoefficients> source;
};

void elevation_dense(benchmark::State& state) {
  static const Dense d = [] {
    Dense out;
    const ForestHeader& h = service().header();
    out.forest = std::make_unique<GeodesicForest>(h.shape, h.level);
    out.transform = make_transform(*out.forest, h.basis, h.lifting);
    std::string error;
    if (!load_coefficients(service().store(), *out.forest, out.c, &error)) std::exit(1);
    out.source = std::make_unique<DenseCoefficients>(*out.transform, out.c);
    return out;
  }();
  const auto p = points();
  const int cut = static_cast<int>(state.range(0));
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(synthesise_at(*d.transform, *d.source, p[i++ % p.size()], cut));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

}  // namespace
}  // namespace spherelet

int main(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') {
    std::fprintf(stderr, "usage: %s FOREST [benchmark flags]\n", argv[0]);
    return 2;
  }
  spherelet::g_path = argv[1];
  const int level = spherelet::service().header().level;
  // Store first: the dense peer's tables are built only when its benchmarks run. Lifted bases
  // with the paper's rule have no store synthesis (store_synthesis.h): regions only.
  const auto& header = spherelet::service().header();
  if (spherelet::StoreSynthesis::supports(header.basis, header.lifting)) {
    for (int cut : {4, level}) {
      benchmark::RegisterBenchmark(("elevation/store/cut:" + std::to_string(cut)).c_str(),
                                   spherelet::elevation_store)
          ->Arg(cut)
          ->Unit(benchmark::kMicrosecond);
    }
    for (int cut : {4, level}) {
      benchmark::RegisterBenchmark(("elevation/dense/cut:" + std::to_string(cut)).c_str(),
                                   spherelet::elevation_dense)
          ->Arg(cut)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  argv[1] = argv[0];
  int n = argc - 1;
  benchmark::Initialize(&n, argv + 1);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
