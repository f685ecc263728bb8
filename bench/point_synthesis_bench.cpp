// Point synthesis (point_synthesis.h): one value straight from the coefficients at a random point,
// at icosahedron level 10 (10,485,762 vertices, 20,971,520 faces), with every gamma and with the
// gammas beyond a cut level dropped (a server's /v1/elevation?max_error=E).
//
//   build/release/bench/spherelet_point_synthesis_bench --benchmark_format=json
//
// Names: point/<basis>/icosahedron/10/cut:<c>. items_per_second counts queries; the counters
// lambdas_per_query and coefficients_per_query are the (vertex or face, level) values computed
// and the coefficients read per query, table_MB the forest's tables (point synthesis adds none).

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "spherelet/core/point_synthesis.h"

namespace spherelet {
namespace {

constexpr ShapeKind kShape = ShapeKind::kIcosahedron;
constexpr int kLevel = 10;

const GeodesicForest& forest() {
  static const GeodesicForest f(kShape, kLevel);
  return f;
}

// The transform of one basis at a time: its filters cost memory too.
const WaveletTransform& transform(Basis basis) {
  static std::unique_ptr<WaveletTransform> t;
  if (!t || t->basis() != basis) {
    t.reset();
    t = make_transform(forest(), basis);
  }
  return *t;
}

FlatVector<double> random_coefficients(size_t n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  FlatVector<double> c(n);
  for (double& x : c) x = u(rng);
  return c;
}

// Uniform on the sphere.
std::vector<LatLon> random_points(size_t n) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> z(-1, 1), lon(-180, 180);
  std::vector<LatLon> p(n);
  for (auto& q : p) q = {std::asin(z(rng)) * 180 / M_PI, lon(rng)};
  return p;
}

void run_point(benchmark::State& state, Basis basis, int cut) {
  const WaveletTransform& t = transform(basis);
  static FlatVector<double> c;
  if (c.size() != t.coefficient_count(kLevel)) c = random_coefficients(t.coefficient_count(kLevel));
  const DenseCoefficients source(t, c);
  const std::vector<LatLon> points = random_points(4096);
  PointSynthesisCount count;
  size_t i = 0, queries = 0;
  for (auto _ : state) {
    const auto v = synthesise_at(t, source, points[i], cut, &count);
    benchmark::DoNotOptimize(v);
    i = (i + 1) % points.size();
    ++queries;
  }
  state.SetItemsProcessed(static_cast<int64_t>(queries));
  const double n = static_cast<double>(queries);
  state.counters["lambdas_per_query"] = static_cast<double>(count.lambdas) / n;
  state.counters["coefficients_per_query"] = static_cast<double>(count.coefficients) / n;
  state.counters["table_MB"] = static_cast<double>(forest().memory_bytes()) / 1e6;
}

void register_all() {
  for (Basis basis :
       {Basis::kLiftedButterfly, Basis::kButterfly, Basis::kLiftedLinear, Basis::kLiftedBioHaar}) {
    for (int cut : {kLevel, 6}) {
      const std::string name = "point/" + std::string(basis_name(basis)) + "/" +
                               std::string(shape_name(kShape)) + "/" + std::to_string(kLevel) +
                               "/cut:" + std::to_string(cut);
      benchmark::RegisterBenchmark(name.c_str(), run_point, basis, cut)
          ->Unit(benchmark::kMicrosecond);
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
