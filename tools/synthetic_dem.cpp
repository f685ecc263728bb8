// spherelet-synthetic-dem: deterministic synthetic DEMs of any size for tests and benchmarks
// (issue 18, "Data for tests and benchmarks"): ETOPO5 (or any raster GDAL reads) sampled
// bilinearly, plus seeded fractal detail from its own resolution down to the output's, written
// as a tiled, compressed GeoTIFF strip by strip (memory follows one strip of 512 rows, not the
// raster). No high-resolution DEM can be downloaded here; these stand in for GEBCO (15"), SRTM
// and Copernicus tiles (1") and MOLA (Mars) in the benchmarks, and every file name says
// "synthetic".
//
// The detail: octaves of 3-D value noise on the unit sphere (so it is isotropic and continuous
// across the antimeridian and the poles), wavelengths halving from 18.5 km (twice ETOPO5's
// spacing) to twice the output's, each octave's amplitude sigma0 (lambda / 18.5 km)^H. With the
// default Hurst exponent H = 0.5 a profile's power spectrum falls as k^-(1 + 2H) = k^-2 (2-D:
// k^-(2 + 2H) = k^-3), the slope measured for the earth's land relief at these scales (Turcotte,
// "Fractals and chaos in geology and geophysics", 1997, chapter 7); sigma0 = 150 m.

#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "spherelet/core/parallel.h"
#include "spherelet/core/sphere.h"
#include "spherelet/ingest/body.h"
#include "spherelet/ingest/raster.h"
#include "spherelet/ingest/raster_sampler.h"

namespace {

using spherelet::LatLon;
using spherelet::Vec3;

constexpr const char* kEtopo5 = "NETCDF:\"/usr/share/ferret-vis/data/etopo5.cdf\":ROSE";
constexpr double kBaseWavelength = 18'520;  // metres: twice ETOPO5's 5' spacing
constexpr int kStripRows = 512;             // = the GeoTIFF's block size

struct Options {
  std::string out, base = kEtopo5, body = "earth", type = "Int16", compress = "DEFLATE";
  int width = 4320, height = 2160;
  std::vector<double> bbox = {-180, -90, 180, 90};
  uint64_t seed = 1;
  double hurst = 0.5, sigma0 = 150;
  bool overviews = false;
};

// SplitMix64's finaliser: a well-mixed 64-bit hash of a lattice point and the octave's seed.
uint64_t mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

double lattice(int64_t x, int64_t y, int64_t z, uint64_t seed) {
  const uint64_t h = mix(seed ^ mix(static_cast<uint64_t>(x) ^
                                    mix(static_cast<uint64_t>(y) ^ mix(static_cast<uint64_t>(z)))));
  return static_cast<double>(h >> 11) * 0x1.0p-52 - 1;  // uniform in [-1, 1)
}

double fade(double t) {
  return t * t * t * (t * (t * 6 - 15) + 10);
}

// Value noise at p (lattice units): the lattice's values blended by the quintic fade.
double value_noise(const Vec3& p, uint64_t seed) {
  const double fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
  const auto x = static_cast<int64_t>(fx), y = static_cast<int64_t>(fy),
             z = static_cast<int64_t>(fz);
  const double u = fade(p.x - fx), v = fade(p.y - fy), w = fade(p.z - fz);
  double acc[2];
  for (int k = 0; k < 2; ++k) {
    const double a = std::lerp(lattice(x, y, z + k, seed), lattice(x + 1, y, z + k, seed), u);
    const double b =
        std::lerp(lattice(x, y + 1, z + k, seed), lattice(x + 1, y + 1, z + k, seed), u);
    acc[k] = std::lerp(a, b, v);
  }
  return std::lerp(acc[0], acc[1], w);
}

struct Detail {
  std::vector<double> frequency, amplitude;  // per octave: lattice cells per radius, metres
  uint64_t seed;
  Detail(const Options& o, double radius, double spacing) : seed(o.seed) {
    for (double lambda = kBaseWavelength; lambda >= 2 * spacing; lambda /= 2) {
      frequency.push_back(radius / lambda);
      amplitude.push_back(o.sigma0 * std::pow(lambda / kBaseWavelength, o.hurst));
    }
  }
  double at(const Vec3& p) const {
    double sum = 0;
    for (size_t i = 0; i < frequency.size(); ++i) {
      sum += amplitude[i] * value_noise(p * frequency[i], mix(seed + i));
    }
    return sum;
  }
};

const char* crs_of(const std::string& body) {
  if (body == "earth") return "EPSG:4326";
  if (body == "mars") return "+proj=longlat +R=3396190 +no_defs +type=crs";  // MOLA's sphere
  if (body == "moon") return "+proj=longlat +R=1737400 +no_defs +type=crs";  // LOLA's sphere
  throw CLI::ValidationError("--body", "earth, mars or moon, not '" + body + "'");
}

GDALDataset* create(const Options& o) {
  GDALAllRegister();
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  char** opts = nullptr;
  opts = CSLSetNameValue(opts, "TILED", "YES");
  opts = CSLSetNameValue(opts, "BLOCKXSIZE", "512");
  opts = CSLSetNameValue(opts, "BLOCKYSIZE", "512");
  opts = CSLSetNameValue(opts, "COMPRESS", o.compress.c_str());
  opts = CSLSetNameValue(opts, "PREDICTOR", o.type == "Int16" ? "2" : "3");
  opts = CSLSetNameValue(opts, "BIGTIFF", "IF_SAFER");
  const GDALDataType type = o.type == "Int16" ? GDT_Int16 : GDT_Float32;
  const std::string tmp = o.out + ".tmp";
  GDALDataset* ds = gtiff->Create(tmp.c_str(), o.width, o.height, 1, type, opts);
  CSLDestroy(opts);
  if (ds == nullptr) throw std::runtime_error("cannot create " + tmp + ": " + CPLGetLastErrorMsg());
  const double dx = (o.bbox[2] - o.bbox[0]) / o.width, dy = (o.bbox[3] - o.bbox[1]) / o.height;
  double gt[6] = {o.bbox[0], dx, 0, o.bbox[3], 0, -dy};
  ds->SetGeoTransform(gt);
  OGRSpatialReference srs;
  if (srs.SetFromUserInput(crs_of(o.body)) != OGRERR_NONE || ds->SetSpatialRef(&srs) != CE_None) {
    GDALClose(GDALDataset::ToHandle(ds));
    std::remove(tmp.c_str());
    throw std::runtime_error(std::string("cannot give ") + tmp + " the CRS of " + o.body);
  }
  GDALRasterBand* band = ds->GetRasterBand(1);
  band->SetUnitType("m");
  ds->SetMetadataItem("SPHERELET_SYNTHETIC",
                      ("ETOPO5-based synthetic DEM, seed " + std::to_string(o.seed) + ", H " +
                       std::to_string(o.hurst) + ": not real data")
                          .c_str());
  return ds;
}

// "NN % (ETA Ns)": on a terminal rewritten in place, piped one line each 5 %.
class Progress {
 public:
  explicit Progress(int total) : total_(total), tty_(isatty(STDERR_FILENO) != 0) {}
  void step(int done) {
    const int percent = static_cast<int>(100.0 * done / total_);
    if (!tty_ && percent < last_ + 5 && done != total_) return;
    last_ = percent;
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = done > 0 ? s * (total_ - done) / done : 0;
    std::fprintf(stderr, "%swriting: %3d %% (%.0f s, about %.0f s left)%s", tty_ ? "\r" : "",
                 percent, s, eta, tty_ ? "" : "\n");
    if (tty_ && done == total_) std::fprintf(stderr, "\n");
  }

 private:
  int total_, last_ = -5;
  bool tty_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

void write_strips(const Options& o, const spherelet::ingest::RasterSampler& sampler,
                  const Detail& detail, GDALDataset* ds);

void run(const Options& o) {
  if (o.out.find("synthetic") == std::string::npos) {
    throw CLI::ValidationError("--out", "the file's name must say 'synthetic' (issue 18)");
  }
  if (o.bbox.size() != 4 || !(o.bbox[0] < o.bbox[2]) || !(o.bbox[1] < o.bbox[3]) ||
      o.bbox[0] < -180 || o.bbox[2] > 180 || o.bbox[1] < -90 || o.bbox[3] > 90) {
    throw CLI::ValidationError("--bbox", "west,south,east,north within -180..180, -90..90");
  }
  std::string error;
  const auto base = spherelet::ingest::load_raster(o.base, &error);
  if (!base) throw std::runtime_error(error);
  const spherelet::ingest::RasterSampler sampler(*base);
  const double radius = o.body == "mars" ? 3396190 : o.body == "moon" ? 1737400 : 6371008.8;
  const double dy = (o.bbox[3] - o.bbox[1]) / o.height;
  const Detail detail(o, radius, dy * std::numbers::pi / 180 * radius);
  GDALDataset* ds = create(o);
  try {
    write_strips(o, sampler, detail, ds);
  } catch (...) {
    // Nothing half-written is left under either name.
    GDALClose(GDALDataset::ToHandle(ds));
    std::remove((o.out + ".tmp").c_str());
    throw;
  }
  GDALClose(GDALDataset::ToHandle(ds));
  if (std::rename((o.out + ".tmp").c_str(), o.out.c_str()) != 0) {
    throw std::runtime_error("cannot rename " + o.out + ".tmp to " + o.out);
  }
  std::printf("wrote %s: %d x %d %s on %s, %zu octaves of detail (H %.2f, seed %llu)\n",
              o.out.c_str(), o.width, o.height, o.type.c_str(), o.body.c_str(),
              detail.frequency.size(), o.hurst, static_cast<unsigned long long>(o.seed));
}

// The raster strip by strip (rows in parallel within one), then the overviews if asked.
void write_strips(const Options& o, const spherelet::ingest::RasterSampler& sampler,
                  const Detail& detail, GDALDataset* ds) {
  const double dy = (o.bbox[3] - o.bbox[1]) / o.height;
  std::vector<float> strip;
  Progress progress(o.height);
  const double dx = (o.bbox[2] - o.bbox[0]) / o.width;
  for (int row0 = 0; row0 < o.height; row0 += kStripRows) {
    const int rows = std::min(kStripRows, o.height - row0);
    strip.assign(static_cast<size_t>(rows) * o.width, 0);
    spherelet::parallel_for(static_cast<size_t>(rows), [&](size_t begin, size_t end) {
      for (size_t r = begin; r < end; ++r) {
        const double lat = o.bbox[3] - (row0 + static_cast<double>(r) + 0.5) * dy;
        for (int c = 0; c < o.width; ++c) {
          const LatLon at{lat, o.bbox[0] + (c + 0.5) * dx};
          const double v = sampler.at(at).value_or(0) + detail.at(spherelet::to_unit_vector(at));
          strip[r * o.width + c] = static_cast<float>(o.type == "Int16" ? std::round(v) : v);
        }
      }
    });
    if (ds->GetRasterBand(1)->RasterIO(GF_Write, 0, row0, o.width, rows, strip.data(), o.width,
                                       rows, GDT_Float32, 0, 0, nullptr) != CE_None) {
      throw std::runtime_error(std::string("writing failed: ") + CPLGetLastErrorMsg());
    }
    progress.step(row0 + rows);
  }
  if (o.overviews) {
    const int levels[] = {2, 4, 8, 16, 32, 64};
    if (ds->BuildOverviews("AVERAGE", 6, levels, 0, nullptr, nullptr, nullptr) != CE_None) {
      throw std::runtime_error(std::string("building overviews failed: ") + CPLGetLastErrorMsg());
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Deterministic synthetic DEMs (ETOPO5 + seeded fractal detail) as GeoTIFF"};
  Options o;
  app.add_option("--out", o.out, "GeoTIFF to write (its name must say 'synthetic')")->required();
  app.add_option("--width", o.width, "Columns")
      ->check(CLI::Range(2, 1 << 20))
      ->capture_default_str();
  app.add_option("--height", o.height, "Rows")
      ->check(CLI::Range(2, 1 << 20))
      ->capture_default_str();
  app.add_option("--bbox", o.bbox, "west,south,east,north in degrees (default: the globe)")
      ->delimiter(',')
      ->expected(4);
  app.add_option("--body", o.body, "earth, mars (MOLA's 3,396,190 m sphere) or moon")
      ->capture_default_str();
  app.add_option("--base", o.base, "The raster under the detail (default: ETOPO5)");
  app.add_option("--seed", o.seed, "Seed of the detail")->capture_default_str();
  app.add_option("--hurst", o.hurst, "Hurst exponent H: profile spectrum k^-(1+2H)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--sigma", o.sigma0, "Detail amplitude at 18.5 km, metres")->capture_default_str();
  app.add_option("--type", o.type, "Int16 or Float32")
      ->check(CLI::IsMember({"Int16", "Float32"}))
      ->capture_default_str();
  app.add_option("--compress", o.compress, "GeoTIFF compression (DEFLATE, ZSTD, LZW, NONE)")
      ->check(CLI::IsMember({"DEFLATE", "ZSTD", "LZW", "NONE"}))
      ->capture_default_str();
  app.add_flag("--overviews", o.overviews, "Also write overviews (2x to 64x, averaged)");
  try {
    app.parse(argc, argv);
    run(o);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "spherelet-synthetic-dem: %s\n", e.what());
    return 1;
  }
  return 0;
}
