// Issue 17's speed targets, on a real forest file, without HTTP: a 256 x 256 Terrarium tile
// synthesised (tile_grid at the server's error) and encoded (libpng) along the zoom path to
// Mount Everest, and points in bulk (ForestService::elevations) along a track, in a region and
// scattered over the globe.
//
//   build/ci/bench/spherelet_tile_bench FOREST [google-benchmark flags]
//
// Names: tile/synthesis/z:Z and tile/encode/z:Z (CPU time per tile; each iteration takes the next
// tile east along the path's row, so that no two iterations draw the same tile while the row
// lasts: no tile is cached anywhere), points/{track,region,globe} (items_per_second counts
// points, in batches of 10,000, the server's default limit).

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "spherelet/server/terrain_png.h"
#include "spherelet/service/elevation_grid.h"
#include "spherelet/service/forest_service.h"
#include "spherelet/service/great_circle.h"
#include "spherelet/service/web_mercator.h"

namespace spherelet {
namespace {

std::string g_path;
constexpr int kPixels = 256;
constexpr LatLon kEverest{27.988, 86.925};

const ForestService& service() {
  static std::unique_ptr<ForestService> s = [] {
    std::string error;
    auto opened = ForestService::open(g_path, &error);
    if (!opened) {
      std::fprintf(stderr, "%s\n", error.c_str());
      std::exit(1);
    }
    opened->prepare();  // as spherelet serve does: no table is made inside a measured tile
    return opened;
  }();
  return *s;
}

// The Web Mercator tile of zoom z holding p.
TileAddress tile_of(LatLon p, int z) {
  const double n = std::ldexp(1.0, z);
  const double lat = p.lat * M_PI / 180;
  const double x = (p.lon + 180) / 360 * n;
  const double y = (1 - std::asinh(std::tan(lat)) / M_PI) / 2 * n;
  return {z, static_cast<uint32_t>(x), static_cast<uint32_t>(y)};
}

// The server's error for a Terrarium tile (tile_service.cpp): half a pixel, or the step.
double tile_error(const TileAddress& t) {
  return std::max(tile_max_error(t, kPixels),
                  2 * server::encoding_error(server::TerrainEncoding::kTerrarium));
}

TileAddress along_row(const TileAddress& start, size_t i) {
  TileAddress t = start;
  t.x = static_cast<uint32_t>((start.x + i) % (uint64_t{1} << start.z));
  return t;
}

void tile_synthesis(benchmark::State& state) {
  const TileAddress start = tile_of(kEverest, static_cast<int>(state.range(0)));
  size_t i = 0;
  for (auto _ : state) {
    const TileAddress t = along_row(start, i++);
    benchmark::DoNotOptimize(tile_grid(service(), t, kPixels, tile_error(t)));
  }
}

void tile_encode(benchmark::State& state) {
  const TileAddress t = tile_of(kEverest, static_cast<int>(state.range(0)));
  const ElevationGrid g = tile_grid(service(), t, kPixels, tile_error(t));
  size_t bytes = 0;
  for (auto _ : state) {
    const auto png = server::encode_terrain_png(g.values, g.width, g.height,
                                                server::TerrainEncoding::kTerrarium);
    bytes = png.bytes.size();
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}

constexpr size_t kBatch = 10000;

std::vector<LatLon> track() {  // Lisbon to Moscow, as /v1/profile samples it
  std::vector<LatLon> p;
  for (const PathSample& s : great_circle_samples({{38.72, -9.14}, {55.76, 37.62}}, kBatch)) {
    p.push_back(s.at);
  }
  return p;
}

std::vector<LatLon> random_in(double south, double north, double west, double east) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> lat(south, north), lon(west, east);
  std::vector<LatLon> p(kBatch);
  for (LatLon& q : p) q = {lat(rng), lon(rng)};
  return p;
}

void points(benchmark::State& state, const std::vector<LatLon>& p) {
  for (auto _ : state) benchmark::DoNotOptimize(service().elevations(p, 0));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * p.size()));
}

}  // namespace
}  // namespace spherelet

int main(int argc, char** argv) {
  using namespace spherelet;
  if (argc < 2 || argv[1][0] == '-') {
    std::fprintf(stderr, "usage: %s FOREST [benchmark flags]\n", argv[0]);
    return 2;
  }
  g_path = argv[1];
  const int top = std::min(tile_max_zoom(service(), kPixels), 14);
  for (int z = 0; z <= top; ++z) {
    benchmark::RegisterBenchmark(("tile/synthesis/z:" + std::to_string(z)).c_str(), tile_synthesis)
        ->Arg(z)
        ->Unit(benchmark::kMillisecond);
  }
  for (int z = 0; z <= top; ++z) {
    benchmark::RegisterBenchmark(("tile/encode/z:" + std::to_string(z)).c_str(), tile_encode)
        ->Arg(z)
        ->Unit(benchmark::kMillisecond);
  }
  static const auto on_track = track();
  static const auto in_region = random_in(27, 28, 86, 87);  // a degree square at Everest
  static const auto on_globe = random_in(-90, 90, -180, 180);
  benchmark::RegisterBenchmark("points/track", points, on_track)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("points/region", points, in_region)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("points/globe", points, on_globe)->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
