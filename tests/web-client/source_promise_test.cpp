// The promise against the source, end to end (docs/design.md, "The error bound"): a forest built
// from a real raster, the service's region for a box at max_error E, the client core holding those
// patches, and what it draws (its flat triangles) at every sample of the raster inside the box,
// read here straight through GDAL, and at every vertex it draws inside the box, against the
// raster's bilinear surface computed here: within max(E, T) of the source.

#include <gdal_priv.h>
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
#include "spherelet/core/sphere.h"
#include "spherelet/ingest/raster.h"
#include "spherelet/ingest/raster_sampler.h"
#include "spherelet/ingest/raster_samples.h"
#include "spherelet/service/forest_service.h"
#include "spherelet/store/forest_builder.h"

namespace spherelet::client {
namespace {

namespace fs = std::filesystem;

// The raster as GDAL reads it, nothing of spherelet's ingest: sample centres from the
// geotransform, rows and columns as stored (a repeated 360-degree column included).
struct Grid {
  int width = 0, height = 0;
  double gt[6] = {};
  std::vector<double> value;
  double lon(int col) const { return gt[0] + (col + 0.5) * gt[1]; }
  double lat(int row) const { return gt[3] + (row + 0.5) * gt[5]; }
  double at(int row, int col) const { return value[static_cast<size_t>(row) * width + col]; }

  // Bilinear between the four samples around (lat, lon), longitudes wrapping; nullopt beyond the
  // outermost rows (the poles' caps, where the build's sampler blends in each pole's mean).
  std::optional<double> bilinear(LatLon p) const {
    const double y = (p.lat - lat(0)) / gt[5];
    if (y < 0 || y > height - 1) return std::nullopt;
    const int columns = std::abs(lon(width - 1) - lon(0) - 360) < gt[1] / 2 ? width - 1 : width;
    double x = std::fmod((p.lon - lon(0)) / gt[1], columns);
    if (x < 0) x += columns;
    const int r = std::min(static_cast<int>(y), height - 2), c = static_cast<int>(x) % columns;
    const double fy = y - r, fx = x - std::floor(x);
    const int c1 = (c + 1) % columns;
    return (1 - fy) * ((1 - fx) * at(r, c) + fx * at(r, c1)) +
           fy * ((1 - fx) * at(r + 1, c) + fx * at(r + 1, c1));
  }
};

Grid read_with_gdal(const std::string& name) {
  GDALAllRegister();
  std::unique_ptr<GDALDataset> d(static_cast<GDALDataset*>(GDALOpen(name.c_str(), GA_ReadOnly)));
  EXPECT_TRUE(d) << name;
  Grid g;
  g.width = d->GetRasterXSize();
  g.height = d->GetRasterYSize();
  EXPECT_EQ(d->GetGeoTransform(g.gt), CE_None);
  g.value.resize(static_cast<size_t>(g.width) * g.height);
  EXPECT_EQ(d->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, g.width, g.height, g.value.data(), g.width,
                                          g.height, GDT_Float64, 0, 0),
            CE_None);
  return g;
}

struct Served {
  std::unique_ptr<ForestService> service;
  Grid grid;
};

// The forest spherelet build makes of `raster` (its bounds measured at the raster's samples).
Served serve(const std::string& raster, int level, int band, const std::string& file) {
  std::string error;
  const auto r = ingest::load_raster(raster, &error);
  EXPECT_TRUE(r) << error;
  const ingest::RasterSampler sampler(*r);
  const ingest::RasterSamples samples(*r);
  BuildOptions o;
  o.level = level;
  o.band = band;
  o.source = r->description;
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
  return {h.shape, h.basis, h.level, h.band, h.quantum, h.root_lambda, h.lifting};
}

// The mesh's triangles by one-degree latitude/longitude cells, each in every cell its corners'
// box meets, widened by its own size (great-circle edges bulge towards the poles), across the
// antimeridian by wrapping and to the pole for a triangle holding one: the test's own point
// location in what the client draws.
class MeshIndex {
 public:
  MeshIndex(const Mesh& mesh, const SparseForest& forest) : mesh_(mesh), forest_(forest) {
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
  Vec3 corner(uint32_t i, int k) const { return forest_.position(mesh_.indices[i + k]); }
  bool contains(uint32_t i, const Vec3& q) const {
    const Vec3 a = corner(i, 0), b = corner(i, 1), c = corner(i, 2);
    const double wa = triple(q, b, c), wb = triple(q, c, a), wc = triple(q, a, b);
    const double sum = wa + wb + wc;
    return sum > 0 && wa >= -1e-12 * sum && wb >= -1e-12 * sum && wc >= -1e-12 * sum;
  }

  const Mesh& mesh_;
  const SparseForest& forest_;
  std::vector<std::vector<uint32_t>> cells_;
};

struct Worst {
  double sample = 0, vertex = 0;
  size_t samples = 0, vertices = 0;
};

// What a client holding region(box, E) draws, against the source in the box.
Worst drawn_against_source(const Served& s, const LatLonBox& box, double e) {
  ClientCore core(info_of(s.service->header()));
  std::string error;
  for (TriangleId t : s.service->region(box, e)) {
    const auto p = s.service->patch(t);
    EXPECT_TRUE(p);
    EXPECT_TRUE(core.apply_patch({t, p->first_level, p->last_level, p->coefficient_count,
                                  s.service->header().quantum, p->coefficients},
                                 &error))
        << error;
  }
  const Mesh& mesh = core.synthesise();
  const MeshIndex index(mesh, core.forest());
  Worst w;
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
    const LatLon p = to_lat_lon(core.forest().position(v));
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

void expect_promise(const Served& s, std::initializer_list<double> bounds) {
  const double t = s.service->header().tolerance;
  ASSERT_TRUE(s.service->header().bounds_against_source());
  ASSERT_GT(t, 0);
  for (const LatLonBox& box : kBoxes) {
    for (double e : bounds) {
      const double promised = std::max(e, t);
      const Worst w = drawn_against_source(s, box, promised);
      EXPECT_GT(w.samples, 0u);
      EXPECT_GT(w.vertices, 0u);
      EXPECT_LE(w.sample, promised)
          << "at samples, box " << box.west << "," << box.south << " E " << promised;
      EXPECT_LE(w.vertex, promised)
          << "at vertices, box " << box.west << "," << box.south << " E " << promised;
    }
  }
  // The whole globe at a coarse bound.
  const Worst w = drawn_against_source(s, {-180, -90, 180, 90}, std::max(20000.0, t));
  EXPECT_LE(w.sample, std::max(20000.0, t));
  EXPECT_EQ(w.samples, s.grid.value.size());
}

// etopo60 (one degree) on a small forest: level 7, band 2.
TEST(SourcePromise, Etopo60AtLevel7HoldsAtEverySampleAndVertexInTheBox) {
  const Served s = serve("NETCDF:\"/usr/share/ferret-vis/data/etopo60.cdf\":ROSE", 7, 2,
                         "spherelet-promise-etopo60.forest");
  expect_promise(s, {0, 200, 1000, 5000});
}

// The served configuration: level 10, band 3 (patch levels 0, 1, 4, 7), on etopo20 (20').
TEST(SourcePromise, Etopo20AtTheServedConfigurationHoldsAtEverySampleAndVertexInTheBox) {
  const Served s = serve("NETCDF:\"/usr/share/ferret-vis/data/etopo20.cdf\":ROSE", 10, 3,
                         "spherelet-promise-etopo20.forest");
  EXPECT_EQ(s.service->patch_levels(), (std::vector<int>{0, 1, 4, 7}));
  expect_promise(s, {0, 100, 2000});
}

}  // namespace
}  // namespace spherelet::client
