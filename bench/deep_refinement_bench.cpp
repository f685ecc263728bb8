// The deep-refinement oracle on ETOPO5 (section 5.1, Figure 11 middle): the paper explores the
// expansion from the tetrahedron to level 10 with the lifted Butterfly basis and reports
// "a threshold of 2^-9 ... resulted in 4 616 coefficients and consumed a total of 27MB (including
// 10MB for the original data set). Lowering the threshold to 2^-10 yielded 10 287 coefficients and
// required 43MB". Beside each oracle run, the perfect oracle (the dense expansion to the same
// level, thresholded) for the curves that Figure 11 calls identical.
//
// A plain program (not Google Benchmark): bench/run-deep-refinement.sh builds and runs it.
//
//   deep_refinement_bench [--level L] [--shape S] [--basis B] [--exponents 9,10] [--no-dense]
//                         [--lifting-depth D] [--raster NAME]
//
// Memory: the oracle's own accounting (DeepRefinementStats::peak_bytes) and the process's peak
// resident set during the oracle (VmHWM, reset before each run through /proc/self/clear_refs),
// which includes the 10' raster as the paper's figure includes its data set.

#include <malloc.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "spherelet/core/deep_refinement.h"
#include "spherelet/core/sparse_on_dense.h"
#include "spherelet/core/threshold.h"
#include "spherelet/core/wavelet_transform.h"
#include "spherelet/ingest/raster.h"
#include "spherelet/ingest/raster_sampler.h"

namespace {

using namespace spherelet;

// VmHWM / VmRSS of this process in MiB, from /proc/self/status.
double status_mib(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) == 0) return std::atof(line.c_str() + std::string(key).size()) / 1024;
  }
  return 0;
}

void reset_peak() {
  malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";  // VmHWM := VmRSS (Linux >= 4.0)
}

struct Args {
  int level = 10;
  ShapeKind shape = ShapeKind::kTetrahedron;
  Basis basis = Basis::kLiftedButterfly;
  std::vector<int> exponents = {9, 10};
  bool dense = true;
  int lifting_depth = 2;
  std::string raster = "NETCDF:\"/usr/share/ferret-vis/data/etopo5.cdf\":ROSE";
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(k + " needs a value");
      return argv[++i];
    };
    if (k == "--level") {
      a.level = std::stoi(value());
    } else if (k == "--shape") {
      const auto s = parse_shape(value());
      if (!s) throw std::invalid_argument("unknown shape");
      a.shape = *s;
    } else if (k == "--basis") {
      const auto b = parse_basis(value());
      if (!b) throw std::invalid_argument("unknown basis");
      a.basis = *b;
    } else if (k == "--exponents") {
      a.exponents.clear();
      const std::string list = value();
      for (size_t p = 0; p < list.size();) {
        const size_t q = list.find(',', p);
        a.exponents.push_back(std::stoi(list.substr(p, q - p)));
        p = q == std::string::npos ? list.size() : q + 1;
      }
    } else if (k == "--no-dense") {
      a.dense = false;
    } else if (k == "--lifting-depth") {
      a.lifting_depth = std::stoi(value());
    } else if (k == "--raster") {
      a.raster = value();
    } else {
      throw std::invalid_argument("unknown option " + k);
    }
  }
  return a;
}

int run(const Args& a) {
  std::string error;
  auto full = ingest::load_raster(a.raster, &error);
  if (!full) throw std::runtime_error(error);
  // As experiments/earth.cpp and the paper: ETOPO5 halved to 10 arc minutes.
  auto raster = std::make_unique<ingest::Raster>(ingest::halve_resolution(*full));
  full.reset();
  const ingest::RasterSampler sampler(*raster);
  if (!sampler.global()) throw std::runtime_error("the raster does not cover the sphere");
  const SphereFunction f = [&sampler](const Vec3& p) { return *sampler.at(to_lat_lon(p)); };
  double lo = raster->values[0], hi = lo;
  for (double v : raster->values) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  const double range = hi - lo;  // section 5's max f - min f
  reset_peak();
  const double baseline = status_mib("VmRSS:");
  std::printf("# %s, %dx%d after halving, range %.0f m; %s to level %d, %s; RSS before: %.1f MiB\n",
              a.raster.c_str(), raster->width, raster->height, range,
              std::string(shape_name(a.shape)).c_str(), a.level,
              std::string(basis_name(a.basis)).c_str(), baseline);

  const DeepRefinementOptions base{a.shape, a.basis, a.level, 0, range, a.lifting_depth};
  std::vector<double> thresholds;
  for (int e : a.exponents) thresholds.push_back(std::ldexp(1.0, -e));
  // One oracle at a time, its peak resident set measured alone; errors afterwards, on a dense
  // forest of the same level (not counted in the memory).
  std::vector<DeepRefinement> runs;
  std::vector<double> seconds, peak_rss;
  for (double eps : thresholds) {
    reset_peak();
    const double before = status_mib("VmRSS:");  // the data and the earlier runs' results
    DeepRefinementOptions o = base;
    o.threshold = eps;
    const auto start = std::chrono::steady_clock::now();
    runs.push_back(deep_refinement(o, f));
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    peak_rss.push_back(status_mib("VmHWM:") - before);
  }
  const GeodesicForest dense(a.shape, a.level);
  const bool faces = is_face_basis(a.basis);
  const FlatVector<double> samples =
      faces ? sample_faces(dense, a.level, f) : sample_vertices(dense, a.level, f);
  const FlatVector<double> weights =
      faces ? face_areas(dense, a.level) : vertex_areas(dense, a.level);
  std::printf("%-9s %12s %12s %12s %12s %12s %12s %9s\n", "threshold", "coefficients",
              "relative_l1", "oracle_MiB", "RSS_peak_MiB", "subdivided", "visited", "seconds");
  for (size_t i = 0; i < runs.size(); ++i) {
    const DeepRefinementStats& s = runs[i].stats;
    const FlatVector<double> g =
        synthesise_on_dense(*runs[i].transform, runs[i].coefficients, dense);
    std::printf("2^-%-6d %12zu %12.5f %12.2f %12.1f %12zu %12llu %9.2f\n", a.exponents[i],
                runs[i].count.kept, error_norms(samples, g, weights).relative_l1,
                static_cast<double>(s.peak_bytes) / (1 << 20), peak_rss[i],
                s.kept + s.restriction_added + s.lifting_added,
                static_cast<unsigned long long>(s.visited), seconds[i]);
  }
  std::printf(
      "# oracle_MiB: its own accounting; RSS_peak_MiB: the growth of the process's peak "
      "resident set during the run (it held %.1f MiB before, with the data); subdivided: "
      "triangles kept by the search, added for the restriction and for the lifting "
      "depth\n",
      baseline);
  if (!a.dense) return 0;
  // The perfect oracle of section 4.3 at the same level and thresholds.
  const auto t = make_transform(dense, a.basis);
  FlatVector<double> analysed = samples;
  t->analyse(analysed, a.level);
  const Thresholder thresholder(*t, a.level);
  std::printf("# the perfect oracle: dense expansion to level %d (%.0f MiB of forest)\n", a.level,
              static_cast<double>(dense.memory_bytes()) / (1 << 20));
  std::printf("%-9s %12s %12s\n", "threshold", "coefficients", "relative_l1");
  for (size_t i = 0; i < thresholds.size(); ++i) {
    FlatVector<double> c = analysed;
    const size_t kept = thresholder.apply(c, thresholds[i], range).kept;
    t->synthesise(c, 0, a.level);
    std::printf("2^-%-6d %12zu %12.5f\n", a.exponents[i], kept,
                error_norms(samples, c, weights).relative_l1);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "deep_refinement_bench: %s\n", e.what());
    return 1;
  }
}
