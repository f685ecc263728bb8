// The promise against the source, end to end (docs/design.md, "The error bound"): a forest built
// from a real raster, the service's region for a box at max_error E, the client core holding those
// patches, and what it draws (its flat triangles) at every sample of the raster inside the box,
// read here straight through GDAL, and at every vertex it draws inside the box, against the
// raster's bilinear surface computed here: within max(E, T) of the source.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "client_core.h"
#include "etopo60_forest.h"
#include "gdal_grid.h"
#include "spherelet/core/sphere.h"
#include "spherelet/ingest/raster.h"
#include "spherelet/ingest/raster_sampler.h"
#include "spherelet/ingest/raster_samples.h"
#include "spherelet/service/forest_service.h"
#include "spherelet/store/forest_builder.h"

namespace spherelet::client {
namespace {

namespace fs = std::filesystem;
using testing_gdal::Grid;
using testing_gdal::read_with_gdal;

struct Served {
  std::unique_ptr<ForestService> service;
  Grid grid;
};

// The forest spherelet build makes of `raster` (its bounds measured at the raster's samples);
// with a tolerance, refined below `level` to it (deep patches).
Served serve(const std::string& raster, int level, int band, const std::string& file,
             double tolerance = 0, Basis basis = BuildOptions{}.basis,
             double quantum = BuildOptions{}.quantum) {
  std::string error;
  const auto r = ingest::load_raster(raster, &error);
  EXPECT_TRUE(r) << error;
  const ingest::RasterSampler sampler(*r);
  const ingest::RasterSamples samples(*r);
  BuildOptions o;
  o.level = level;
  o.band = band;
  o.source = r->description;
  o.tolerance = tolerance;
  o.basis = basis;
  o.quantum = quantum;
  o.max_level = tolerance > 0 ? 14 : 0;
  const BuiltForest built = build_forest(
      o, [&](const Vec3& p) { return *sampler.at(to_lat_lon(p)); }, {}, &samples);
  const std::string path = (fs::temp_directory_path() / file).string();
  EXPECT_TRUE(write_forest(path, built.header, built.patches, &error)) << error;
  Served s{ForestService::open(path, &error), read_with_gdal(raster)};
  EXPECT_TRUE(s.service) << error;
  fs::remove(path);  // mapped: the open service keeps its bytes
  return s;
}

ClientInfo info_of(const ForestHeader& h) {
  return {h.shape,   h.basis,       h.level,   h.band,
          h.quantum, h.root_lambda, h.lifting, h.has_deep_levels() ? h.deep_band : 0};
}

// The mesh's triangles by one-degree latitude/longitude cells, each in every cell its corners'
// box meets, widened by its own size (great-circle edges bulge towards the poles), across the
// antimeridian by wrapping and to the pole for a triangle holding one: the test's own point
// location in what the client draws.
class MeshIndex {
 public:
  explicit MeshIndex(const Mesh& mesh) : mesh_(mesh) {
    cells_.resize(360 * 180);
    for (uint32_t i = 0; i < mesh.indices.size(); i += 3) {
      std::array<LatLon, 3> c;
      double size = 0;
      for (int k = 0; k < 3; ++k) {
        c[k] = to_lat_lon(corner(i, k));
        const double d = dot(corner(i, k), corner(i, (k + 1) % 3));
        size = std::max(size, std::acos(std::clamp(d, -1.0, 1.0)) * 180 / std::numbers::pi);
      }
      double south = std::min({c[0].lat, c[1].lat, c[2].lat}) - size;
      double north = std::max({c[0].lat, c[1].lat, c[2].lat}) + size;
      double west = std::min({c[0].lon, c[1].lon, c[2].lon});
      double east = std::max({c[0].lon, c[1].lon, c[2].lon});
      if (east - west > 180) {  // across the antimeridian: from the eastmost corner round
        west = 1e9;
        east = -1e9;
        for (const LatLon& x : c) {
          const double l = x.lon < 0 ? x.lon + 360 : x.lon;
          west = std::min(west, l);
          east = std::max(east, l);
        }
      }
      const double widen =
          size / std::max(0.01, std::cos(std::max(std::abs(south), std::abs(north)) *
                                         std::numbers::pi / 180));
      west -= widen;
      east += widen;
      for (int pole : {1, -1}) {
        if (contains(i, {0, 0, static_cast<double>(pole)})) {
          (pole > 0 ? north : south) = 90 * pole;
          west = -180;
          east = 180;
        }
      }
      if (east - west >= 360) {
        west = -180;
        east = 179.999;
      }
      for (int la = cell_row(south); la <= cell_row(north); ++la) {
        for (int lo = static_cast<int>(std::floor(west)); lo <= static_cast<int>(std::floor(east));
             ++lo) {
          cells_[static_cast<size_t>(la) * 360 + ((lo % 360 + 360 + 180) % 360)].push_back(i);
        }
      }
    }
  }

  // The flat triangle's value at p, nullopt where no triangle holds p.
  std::optional<double> value_at(LatLon p) const {
    const Vec3 q = to_unit_vector(p);
    const int lo = ((static_cast<int>(std::floor(p.lon)) % 360 + 360 + 180) % 360);
    for (uint32_t i : cells_[static_cast<size_t>(cell_row(p.lat)) * 360 + lo]) {
      if (!contains(i, q)) continue;
      const Vec3 a = corner(i, 0), b = corner(i, 1), c = corner(i, 2);
      const double wa = triple(q, b, c), wb = triple(q, c, a), wc = triple(q, a, b);
      const auto v = [&](int k) { return mesh_.values[mesh_.indices[i + k]]; };
      return (wa * v(0) + wb * v(1) + wc * v(2)) / (wa + wb + wc);
    }
    return std::nullopt;
  }

 private:
  static int cell_row(double lat) {
    return std::clamp(static_cast<int>(std::floor(lat + 90)), 0, 179);
  }
  Vec3 corner(uint32_t i, int k) const {
    const uint32_t v = mesh_.indices[i + k];
    return {mesh_.points[3 * v], mesh_.points[3 * v + 1], mesh_.points[3 * v + 2]};
  }
  bool contains(uint32_t i, const Vec3& q) const {
    const Vec3 a = corner(i, 0), b = corner(i, 1), c = corner(i, 2);
    const double wa = triple(q, b, c), wb = triple(q, c, a), wc = triple(q, a, b);
    const double sum = wa + wb + wc;
    return sum > 0 && wa >= -1e-12 * sum && wb >= -1e-12 * sum && wc >= -1e-12 * sum;
  }

  const Mesh& mesh_;
  std::vector<std::vector<uint32_t>> cells_;
};

struct Worst {
  double sample = 0, vertex = 0;
  size_t samples = 0, vertices = 0;
  size_t deep_patches = 0;  // applied
  int deepest = 0;          // the mesh's deepest drawn level
};

// What a client holding region(box, E) draws (with `deep`, the deep patches too), against the
// source in the box.
Worst drawn_against_source(const Served& s, const LatLonBox& box, double e, bool deep = false) {
  const ForestHeader& h = s.service->header();
  ClientCore core(info_of(h));
  std::string error;
  Worst w;
  for (TriangleId t : s.service->region(box, e, std::nullopt, deep)) {
    if (t.level() >= h.level) {
      const auto d = s.service->deep_patch(t);
      EXPECT_TRUE(d) << t.to_string();
      if (!d) continue;
      EXPECT_TRUE(core.apply_patch({t, t.level() + 1, t.level() + h.deep_band, d->coefficient_count,
                                    h.quantum, d->coefficients, d->mask},
                                   &error))
          << error;
      ++w.deep_patches;
      continue;
    }
    const auto p = s.service->patch(t);
    EXPECT_TRUE(p);
    EXPECT_TRUE(core.apply_patch(
        {t, p->first_level, p->last_level, p->coefficient_count, h.quantum, p->coefficients, {}},
        &error))
        << error;
  }
  const Mesh& mesh = core.synthesise();
  w.deepest = mesh.deepest_level;
  const MeshIndex index(mesh);
  for (int row = 0; row < s.grid.height; ++row) {
    for (int col = 0; col < s.grid.width; ++col) {
      const LatLon p{s.grid.lat(row), std::remainder(s.grid.lon(col), 360.0)};
      if (!box.contains(p)) continue;
      const auto drawn = index.value_at(p);
      EXPECT_TRUE(drawn) << "no triangle drawn at " << p.lat << "," << p.lon;
      if (!drawn) continue;
      w.sample = std::max(w.sample, std::abs(*drawn - s.grid.at(row, col)));
      ++w.samples;
    }
  }
  std::vector<bool> drawn(mesh.values.size(), false);
  for (uint32_t v : mesh.indices) drawn[v] = true;
  for (uint32_t v = 0; v < drawn.size(); ++v) {
    const LatLon p = to_lat_lon(core.position(v));
    if (!drawn[v] || !box.contains(p)) continue;
    if (const auto b = s.grid.bilinear(p)) {
      w.vertex = std::max(w.vertex, std::abs(mesh.values[v] - *b));
      ++w.vertices;
    }
  }
  return w;
}

const LatLonBox kBoxes[] = {
    {80, 25, 95, 35},       // the Himalaya
    {170, -30, -170, -10},  // across the antimeridian
    {-180, 70, 180, 90},    // the north pole
    {-180, -90, 180, -65},  // Antarctica and the south pole
    {-75, -30, -65, -15},   // the Andes
};

void expect_promise(const Served& s, std::initializer_list<double> bounds, bool deep = false) {
  const double t = deep ? s.service->header().tolerance : s.service->header().base_tolerance;
  ASSERT_TRUE(s.service->header().bounds_against_source());
  ASSERT_GT(t, 0);
  for (const LatLonBox& box : kBoxes) {
    for (double e : bounds) {
      const double promised = std::max(e, t);
      EXPECT_EQ(s.service->region_bound(e, deep), promised);
      const Worst w = drawn_against_source(s, box, promised, deep);
      EXPECT_GT(w.samples, 0u);
      EXPECT_GT(w.vertices, 0u);
      EXPECT_LE(w.sample, promised)
          << "at samples, box " << box.west << "," << box.south << " E " << promised;
      EXPECT_LE(w.vertex, promised)
          << "at vertices, box " << box.west << "," << box.south << " E " << promised;
    }
  }
  // The whole globe at a coarse bound.
  const Worst w = drawn_against_source(s, {-180, -90, 180, 90}, std::max(20000.0, t), deep);
  EXPECT_LE(w.sample, std::max(20000.0, t));
  EXPECT_EQ(w.samples, s.grid.value.size());
}

// etopo60 (one degree) on a small forest: level 7, band 2.
TEST(SourcePromise, Etopo60AtLevel7HoldsAtEverySampleAndVertexInTheBox) {
  const Served s = serve("NETCDF:\"/usr/share/ferret-vis/data/etopo60.cdf\":ROSE", 7, 2,
                         "spherelet-promise-etopo60.forest");
  expect_promise(s, {0, 200, 1000, 5000});
}

// Refined below its base level to a tolerance (format version 4): the deep patches in the stream,
// applied by the client below level 5, hold the promise down to the forest's tolerance T, while
// the base alone stops at its own, far coarser, tolerance.
TEST(SourcePromise, DeepPatchesHoldThePromiseDownToTheTolerance) {
  const Served s = serve("NETCDF:\"/usr/share/ferret-vis/data/etopo60.cdf\":ROSE", 5, 2,
                         "spherelet-promise-deep.forest", 20);
  const ForestHeader& h = s.service->header();
  ASSERT_TRUE(h.has_deep_levels());
  EXPECT_LE(h.tolerance, 20.5);  // T plus the deep vertices' rounding
  EXPECT_GT(h.base_tolerance, 5 * h.tolerance);
  expect_promise(s, {0, 60, 400, 3000}, true);
  // Below the base's tolerance the stream reaches below the base level and no coarser bound does.
  const LatLonBox himalaya = kBoxes[0];
  const Worst fine = drawn_against_source(s, himalaya, h.tolerance, true);
  EXPECT_GT(fine.deep_patches, 0u);
  EXPECT_GT(fine.deepest, h.level);
  EXPECT_LE(fine.sample, h.tolerance);
  const Worst coarse = drawn_against_source(s, himalaya, 4 * h.base_tolerance, true);
  EXPECT_EQ(coarse.deep_patches, 0u);
  // Without deep=1 nothing below the base level comes, whatever the bound.
  EXPECT_EQ(drawn_against_source(s, himalaya, 0, false).deep_patches, 0u);
}

// Every vertex basis a forest serves, on etopo60 at level 6: the stop bounds count the vertices a
// client draws (error_bound.h, patch_drawn_bounds), and the promise holds for each prediction and
// lifting rule.
class SourcePromiseBases : public ::testing::TestWithParam<Basis> {};

TEST_P(SourcePromiseBases, RegionHoldsAtEverySampleAndDrawnVertexInTheBox) {
  const Served s =
      serve("NETCDF:\"/usr/share/ferret-vis/data/etopo60.cdf\":ROSE", 6, 2,
            std::string("spherelet-promise-") + std::string(basis_name(GetParam())) + ".forest", 0,
            GetParam());
  expect_promise(s, {300, 2000});
}

INSTANTIATE_TEST_SUITE_P(Bases, SourcePromiseBases,
                         ::testing::Values(Basis::kLinear, Basis::kLiftedLinear, Basis::kQuadratic,
                                           Basis::kLiftedQuadratic, Basis::kButterfly),
                         [](const ::testing::TestParamInfo<Basis>& i) {
                           std::string n(basis_name(i.param));
                           for (char& c : n) c = c == '-' ? '_' : c;
                           return n;
                         });

// A regional forest (format 6) of etopo60's samples over 60.5..109.5 E, 10.5..49.5 N, refined to
// 20 m: the client's regions inside its footprint, and the footprint itself with the samples on
// its edges, hold the promise at every sample (no value invented at the edge, no crack: every
// sample is under a drawn triangle) and at every vertex drawn inside.
TEST(SourcePromise, ARegionalForestHoldsThePromiseUpToItsEdges) {
  BuildOptions o;
  o.level = 5;
  o.band = 2;
  o.tolerance = 20;
  o.max_level = 14;
  const fs::path path = fs::temp_directory_path() / "spherelet-promise-regional.forest";
  write_etopo60_region_forest(o, {60, 10, 110, 50}, path);
  std::string error;
  Served s{ForestService::open(path.string(), &error),
           read_with_gdal("NETCDF:\"/usr/share/ferret-vis/data/etopo60.cdf\":ROSE")};
  fs::remove(path);
  ASSERT_TRUE(s.service) << error;
  const ForestHeader& h = s.service->header();
  ASSERT_TRUE(h.footprint);
  ASSERT_TRUE(h.has_deep_levels());
  for (const LatLonBox& box :
       {*h.footprint, LatLonBox{80, 25, 95, 35}, LatLonBox{100, 40, 109.5, 49.5}}) {
    for (double e : {0.0, 300.0}) {
      const double promised = std::max(e, h.tolerance);
      const Worst w = drawn_against_source(s, box, promised, true);
      EXPECT_GT(w.samples, 0u);
      EXPECT_GT(w.vertices, 0u);
      EXPECT_LE(w.sample, promised) << "box " << box.west << "," << box.south << " E " << e;
      EXPECT_LE(w.vertex, promised) << "box " << box.west << "," << box.south << " E " << e;
    }
  }
}

// The served configuration (cli/serve.cpp): level 10, band 2 (patch levels 0, 2, 4, 6, 8), gammas
// in steps of 16 m, on etopo20 (20').
TEST(SourcePromise, Etopo20AtTheServedConfigurationHoldsAtEverySampleAndVertexInTheBox) {
  const Served s = serve("NETCDF:\"/usr/share/ferret-vis/data/etopo20.cdf\":ROSE", 10, 2,
                         "spherelet-promise-etopo20.forest", 0, BuildOptions{}.basis, 16);
  EXPECT_EQ(s.service->patch_levels(), (std::vector<int>{0, 2, 4, 6, 8}));
  EXPECT_EQ(s.service->header().quantum, 16);
  expect_promise(s, {0, 100, 2000});
}

}  // namespace
}  // namespace spherelet::client
