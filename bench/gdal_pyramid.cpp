// Issue 17's pyramid comparison: the Terrarium tiles of zooms 0..Z made by GDAL (the raster warped
// to each Web Mercator tile, bilinear, as gdalwarp -t_srs EPSG:3857 -te ... -ts 256 256 does, then
// written by GDAL's PNG driver, as gdal_translate does) against spherelet's on demand
// (tile_grid at the server's error, then the server's PNG encoder), on the same tiles: CPU time,
// bytes, and each tile's error against the source raster's bilinear surface at the pixel centres
// (read here through GDAL; the Terrarium values decoded from the codes written).
//
//   build/ci/bench/spherelet_gdal_pyramid ETOPO5.cdf FOREST MAX_ZOOM SAMPLE > pyramid.json
//
// Zooms with more than SAMPLE tiles are measured on SAMPLE tiles drawn at random (seeded); the
// totals scale those zooms' means by their tile counts (the JSON says which zooms were sampled).

#include <gdal_priv.h>
#include <gdal_utils.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "spherelet/server/terrain_png.h"
#include "spherelet/service/elevation_grid.h"
#include "spherelet/service/forest_service.h"

namespace spherelet {
namespace {

constexpr int kPixels = 256;
constexpr double kHalfWorld = 20037508.342789244;  // EPSG:3857's x at 180 E

double cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

// ETOPO5 as Ferret ships it: 4320 x 2161 nodes, longitudes 0..359.92, latitudes -90..90.
struct Source {
  int width = 0, height = 0;
  std::vector<float> rows;  // north to south, west (180 W) to east
  double at(int r, int c) const {
    return rows[size_t(r) * width + size_t((c % width + width) % width)];
  }
  // The bilinear surface between the nodes, at (lat, lon) in degrees.
  double bilinear(double lat, double lon) const {
    const double step = 360.0 / width;
    const double x = (lon + 180) / step, y = std::clamp((90 - lat) / step, 0.0, height - 1.0);
    const int c = static_cast<int>(std::floor(x)), r = std::min(static_cast<int>(y), height - 2);
    const double fx = x - c, fy = y - r;
    return (1 - fy) * ((1 - fx) * at(r, c) + fx * at(r, c + 1)) +
           fy * ((1 - fx) * at(r + 1, c) + fx * at(r + 1, c + 1));
  }
};

Source read_source(const std::string& path) {
  auto* d =
      static_cast<GDALDataset*>(GDALOpen(("NETCDF:\"" + path + "\":ROSE").c_str(), GA_ReadOnly));
  if (d == nullptr) std::exit(1);
  Source s;
  const int w = d->GetRasterXSize(), h = d->GetRasterYSize();
  std::vector<float> raw(size_t(w) * h);
  if (d->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, w, h, raw.data(), w, h, GDT_Float32, 0, 0) !=
      CE_None) {
    std::exit(1);
  }
  double gt[6];
  d->GetGeoTransform(gt);
  const bool south_up = gt[5] > 0;
  GDALClose(d);
  s.width = w;
  s.height = h;
  s.rows.resize(raw.size());
  for (int r = 0; r < h; ++r) {
    const int from = south_up ? h - 1 - r : r;
    for (int c = 0; c < w; ++c) s.rows[size_t(r) * w + c] = raw[size_t(from) * w + (c + w / 2) % w];
  }
  return s;
}

// The source as a georeferenced in-memory raster for the warper: pixel-is-area cells centred on
// the nodes, EPSG:4326, with kWrap columns repeated beyond each side so that tiles at the
// antimeridian have their neighbours (the warper does not wrap a raster around the globe).
constexpr int kWrap = 16;

GDALDataset* source_dataset(const Source& s) {
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  const int w = s.width + 2 * kWrap;
  GDALDataset* d = mem->Create("", w, s.height, 1, GDT_Float32, nullptr);
  const double step = 360.0 / s.width;
  double gt[6] = {-180 - (kWrap + 0.5) * step, step, 0, 90 + step / 2, 0, -step};
  d->SetGeoTransform(gt);
  OGRSpatialReference srs;
  srs.importFromEPSG(4326);
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  d->SetSpatialRef(&srs);
  std::vector<float> wrapped(size_t(w) * s.height);
  for (int r = 0; r < s.height; ++r) {
    for (int c = 0; c < w; ++c) wrapped[size_t(r) * w + c] = static_cast<float>(s.at(r, c - kWrap));
  }
  if (d->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, w, s.height, wrapped.data(), w, s.height,
                                    GDT_Float32, 0, 0) != CE_None) {
    std::exit(1);
  }
  return d;
}

std::vector<uint8_t> terrarium_rgb(const std::vector<double>& v) {
  std::vector<uint8_t> rgb(v.size() * 3);
  for (size_t i = 0; i < v.size(); ++i) {
    const auto n =
        static_cast<uint32_t>(std::clamp(std::round((v[i] + 32768) * 256), 0.0, 16777215.0));
    rgb[3 * i] = uint8_t(n >> 16);
    rgb[3 * i + 1] = uint8_t(n >> 8);
    rgb[3 * i + 2] = uint8_t(n);
  }
  return rgb;
}

double decoded(const std::vector<double>& v, size_t i) {
  return std::clamp(std::round((v[i] + 32768) * 256), 0.0, 16777215.0) / 256 - 32768;
}

struct Made {
  std::vector<double> values;
  size_t bytes = 0;
  double bound = 0;
};

// gdalwarp to the tile, then gdal_translate to PNG, in-process.
Made gdal_tile(GDALDataset* src, const TileAddress& t) {
  const double size = 2 * kHalfWorld / std::ldexp(1.0, t.z);
  const double west = -kHalfWorld + t.x * size, north = kHalfWorld - t.y * size;
  const std::vector<std::string> args = {"-of",
                                         "MEM",
                                         "-t_srs",
                                         "EPSG:3857",
                                         "-te",
                                         std::to_string(west),
                                         std::to_string(north - size),
                                         std::to_string(west + size),
                                         std::to_string(north),
                                         "-ts",
                                         "256",
                                         "256",
                                         "-r",
                                         "bilinear"};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  GDALWarpAppOptions* o = GDALWarpAppOptionsNew(argv.data(), nullptr);
  GDALDatasetH s = src;
  int error = 0;
  auto* out = static_cast<GDALDataset*>(GDALWarp("", nullptr, 1, &s, o, &error));
  GDALWarpAppOptionsFree(o);
  Made m;
  std::vector<float> f(kPixels * kPixels);
  if (out == nullptr || out->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, kPixels, kPixels, f.data(),
                                                        kPixels, kPixels, GDT_Float32, 0, 0)) {
    std::exit(1);
  }
  GDALClose(out);
  m.values.assign(f.begin(), f.end());
  const std::vector<uint8_t> rgb = terrarium_rgb(m.values);
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  GDALDataset* rgb_ds = mem->Create("", kPixels, kPixels, 3, GDT_Byte, nullptr);
  int bands[3] = {1, 2, 3};
  if (rgb_ds->RasterIO(GF_Write, 0, 0, kPixels, kPixels, const_cast<uint8_t*>(rgb.data()), kPixels,
                       kPixels, GDT_Byte, 3, bands, 3, 3 * kPixels, 1, nullptr) != CE_None) {
    std::exit(1);
  }
  GDALDriver* png = GetGDALDriverManager()->GetDriverByName("PNG");
  GDALClose(png->CreateCopy("/vsimem/tile.png", rgb_ds, FALSE, nullptr, nullptr, nullptr));
  GDALClose(rgb_ds);
  vsi_l_offset length = 0;
  VSIGetMemFileBuffer("/vsimem/tile.png", &length, FALSE);
  m.bytes = static_cast<size_t>(length);
  VSIUnlink("/vsimem/tile.png");
  return m;
}

Made spherelet_tile(const ForestService& service, const TileAddress& t) {
  const auto enc = server::TerrainEncoding::kTerrarium;
  const double e = std::max(tile_max_error(t, kPixels), 2 * server::encoding_error(enc));
  ElevationGrid g = tile_grid(service, t, kPixels, e);
  const auto png = server::encode_terrain_png(g.values, g.width, g.height, enc);
  return {std::move(g.values), png.bytes.size(),
          g.bound + server::encoding_error(enc) + png.clamped};
}

// The largest and the mean |decoded pixel - source| at the pixel centres.
std::pair<double, double> errors(const Source& s, const TileAddress& t,
                                 const std::vector<double>& v) {
  double worst = 0, sum = 0;
  const double n = std::ldexp(1.0, t.z);
  for (int r = 0; r < kPixels; ++r) {
    const double y = std::numbers::pi * (1 - 2 * (t.y + (r + 0.5) / kPixels) / n);
    const double lat = std::atan(std::sinh(y)) * 180 / std::numbers::pi;
    for (int c = 0; c < kPixels; ++c) {
      const double lon = (t.x + (c + 0.5) / kPixels) / n * 360 - 180;
      const double d = std::abs(decoded(v, size_t(r) * kPixels + c) - s.bilinear(lat, lon));
      worst = std::max(worst, d);
      sum += d;
    }
  }
  return {worst, sum / (kPixels * kPixels)};
}

}  // namespace
}  // namespace spherelet

int main(int argc, char** argv) {
  using namespace spherelet;
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s ETOPO5.cdf FOREST MAX_ZOOM SAMPLE\n", argv[0]);
    return 2;
  }
  GDALAllRegister();
  CPLSetConfigOption("GDAL_NUM_THREADS", "1");
  // PROJ refuses the poles' rows in Web Mercator (they are outside it), once per warp; the warps
  // that fail outright end the run above.
  CPLPushErrorHandler(CPLQuietErrorHandler);
  const Source source = read_source(argv[1]);
  GDALDataset* src = source_dataset(source);
  std::string error;
  const auto service = ForestService::open(argv[2], &error);
  if (!service) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  service->prepare();
  const int top = std::atoi(argv[3]);
  const size_t sample = std::strtoul(argv[4], nullptr, 10);
  std::mt19937_64 rng(17);
  std::printf("{\"zooms\": [\n");
  for (int z = 0; z <= top; ++z) {
    const uint64_t n = uint64_t{1} << z, count = n * n;
    std::vector<TileAddress> tiles;
    if (count <= sample) {
      for (uint64_t k = 0; k < count; ++k) tiles.push_back({z, uint32_t(k % n), uint32_t(k / n)});
    } else {
      std::uniform_int_distribution<uint64_t> pick(0, count - 1);
      for (size_t k = 0; k < sample; ++k) {
        const uint64_t i = pick(rng);
        tiles.push_back({z, uint32_t(i % n), uint32_t(i / n)});
      }
    }
    double g_ms = 0, s_ms = 0, g_worst = 0, s_worst = 0, g_mean = 0, s_mean = 0, s_bound = 0;
    size_t g_bytes = 0, s_bytes = 0;
    for (const TileAddress& t : tiles) {
      double t0 = cpu_ms();
      const Made g = gdal_tile(src, t);
      double t1 = cpu_ms();
      const Made s = spherelet_tile(*service, t);
      double t2 = cpu_ms();
      g_ms += t1 - t0;
      s_ms += t2 - t1;
      g_bytes += g.bytes;
      s_bytes += s.bytes;
      const auto [gw, gm] = errors(source, t, g.values);
      const auto [sw, sm] = errors(source, t, s.values);
      g_worst = std::max(g_worst, gw);
      s_worst = std::max(s_worst, sw);
      g_mean += gm;
      s_mean += sm;
      s_bound = std::max(s_bound, s.bound);
    }
    const double k = static_cast<double>(tiles.size());
    std::printf(
        "  {\"z\": %d, \"tiles\": %llu, \"measured\": %zu, \"gdal_ms\": %.3f, "
        "\"spherelet_ms\": %.3f, \"gdal_bytes\": %.1f, \"spherelet_bytes\": %.1f, "
        "\"gdal_max_error\": %.2f, \"spherelet_max_error\": %.2f, \"gdal_mean_error\": %.3f, "
        "\"spherelet_mean_error\": %.3f, \"spherelet_max_bound\": %.2f}%s\n",
        z, static_cast<unsigned long long>(count), tiles.size(), g_ms / k, s_ms / k,
        static_cast<double>(g_bytes) / k, static_cast<double>(s_bytes) / k, g_worst, s_worst,
        g_mean / k, s_mean / k, s_bound, z < top ? "," : "");
    std::fflush(stdout);
  }
  std::printf("]}\n");
  GDALClose(src);
  return 0;
}
