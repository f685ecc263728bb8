// Fidelity of spherelet's thresholded expansions against the source raster at the raster's own
// samples (issue 8, "Fidelity"): for each basis, expand the raster on the dense forest, then for
// each threshold 2^-i keep the gammas section 5's rule keeps, quantize them to multiples of the
// quantum as `spherelet build` does, synthesise, and measure area-weighted relative l1 and l2 and
// the max error at every raster sample (weights cos latitude, the area a lon/lat sample stands
// for). Bytes are those of the packed quantized gammas (coefficient_codec.h: zero runs and zigzag
// varints, the forest file's own packing) plus 8 per root scaling coefficient.
//
//   spherelet_fidelity_bench [--input RASTER] [--shape S] [--level L] [--quantum Q]
//                            [--exponents 4,6,...] BASIS...
//
// Prints one CSV line per (basis, threshold): basis,shape,level,exponent,coefficients,bytes,
// relative_l1,relative_l2,max_abs,rms.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/coefficient_codec.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/threshold.h"
#include "spherelet/core/wavelet_transform.h"
#include "spherelet/ingest/raster.h"
#include "spherelet/ingest/raster_sampler.h"

namespace spherelet {
namespace {

struct Options {
  std::string input = "NETCDF:\"/usr/share/ferret-vis/data/etopo5.cdf\":ROSE";
  ShapeKind shape = ShapeKind::kIcosahedron;
  int level = 10;
  double quantum = 1;
  std::vector<int> exponents = {4, 6, 8, 10, 12, 14, 16, 18};
  std::vector<Basis> bases;
};

struct Fidelity {
  double relative_l1 = 0, relative_l2 = 0, max_abs = 0, rms = 0;
};

// The synthesis against the raster at every sample, split over the cores by rows (9.3 million
// samples for ETOPO5). Sums per row are accumulated in row order, so the result does not depend on
// the number of threads.
Fidelity fidelity_at_samples(const ingest::Raster& r, const GeodesicForest& forest, Basis basis,
                             std::span<const double> lambda) {
  struct Row {
    double max = 0, sq = 0, abs = 0, ref_abs = 0, ref_sq = 0, w = 0;
  };
  std::vector<Row> rows(static_cast<size_t>(r.height));
  const unsigned workers = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  std::vector<std::thread> threads;
  for (unsigned k = 0; k < workers; ++k) {
    threads.emplace_back([&, k] {
      for (int row = static_cast<int>(k); row < r.height; row += static_cast<int>(workers)) {
        const double lat = r.lat_of_row(row);
        const double w = std::max(0.0, std::cos(lat * M_PI / 180));
        Row& acc = rows[static_cast<size_t>(row)];
        uint32_t hint = 0;
        for (int col = 0; col < r.width; ++col) {
          const LatLon at{lat, r.lon_of_col(col)};
          const auto v = is_vertex_basis(basis) ? evaluate_near(forest, lambda, at, hint)
                                                : evaluate(forest, basis, lambda, at);
          if (!v) throw std::runtime_error("a raster sample lies outside the shape");
          const double f = r.at(row, col), d = std::abs(*v - f);
          acc.max = std::max(acc.max, d);
          acc.sq += w * d * d;
          acc.abs += w * d;
          acc.ref_abs += w * std::abs(f);
          acc.ref_sq += w * f * f;
          acc.w += w;
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  Row all;
  for (const Row& p : rows) {
    all.max = std::max(all.max, p.max);
    all.sq += p.sq;
    all.abs += p.abs;
    all.ref_abs += p.ref_abs;
    all.ref_sq += p.ref_sq;
    all.w += p.w;
  }
  return {all.abs / all.ref_abs, std::sqrt(all.sq / all.ref_sq), all.max,
          std::sqrt(all.sq / all.w)};
}

// Rounds the gammas (everything after the roots) to multiples of the quantum and returns the
// packed size of the integers, as the forest file stores them (coefficient_codec.h).
size_t quantize_and_pack(std::span<double> c, size_t roots, size_t count, double quantum) {
  std::vector<int64_t> q(count - roots);
  for (size_t m = roots; m < count; ++m) {
    const double r = std::nearbyint(c[m] / quantum);
    q[m - roots] = static_cast<int64_t>(r);
    c[m] = r * quantum;
  }
  std::vector<uint8_t> packed;
  encode_coefficients(q, packed);
  return packed.size() + 8 * roots;
}

void run_basis(const Options& o, const ingest::Raster& raster, const GeodesicForest& forest,
               const SphereFunction& f, Basis basis) {
  const auto t = make_transform(forest, basis);
  FlatVector<double> analysed = is_vertex_basis(basis) ? sample_vertices(forest, o.level, f)
                                                       : sample_faces(forest, o.level, f);
  const auto [lo, hi] = std::minmax_element(raster.values.begin(), raster.values.end());
  const double range = *hi - *lo;
  t->analyse(analysed, o.level);
  const Thresholder thresholder(*t, o.level);
  const size_t count = t->coefficient_count(o.level), roots = t->coefficient_count(0);
  FlatVector<double> c(count);
  for (int e : o.exponents) {
    std::copy(analysed.begin(), analysed.end(), c.begin());
    thresholder.apply(c, std::ldexp(1.0, -e), range);
    const size_t bytes = quantize_and_pack(c, roots, count, o.quantum);
    const size_t kept = roots + static_cast<size_t>(std::count_if(c.begin() + roots, c.end(),
                                                                  [](double x) { return x != 0; }));
    t->synthesise(c, 0, o.level);
    const Fidelity fid = fidelity_at_samples(raster, forest, basis, c);
    std::printf("%s,%s,%d,%d,%zu,%zu,%.6g,%.6g,%.6g,%.6g\n", std::string(basis_name(basis)).c_str(),
                std::string(shape_name(o.shape)).c_str(), o.level, e, kept, bytes, fid.relative_l1,
                fid.relative_l2, fid.max_abs, fid.rms);
    std::fflush(stdout);
  }
}

std::vector<int> parse_ints(const std::string& s) {
  std::vector<int> out;
  size_t at = 0;
  while (at <= s.size()) {
    const size_t comma = std::min(s.find(',', at), s.size());
    out.push_back(std::stoi(s.substr(at, comma - at)));
    at = comma + 1;
  }
  return out;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--input") {
      o.input = value();
    } else if (a == "--shape") {
      const std::string s = value();
      const auto shape = parse_shape(s);
      if (!shape) throw std::invalid_argument("unknown shape " + s);
      o.shape = *shape;
    } else if (a == "--level") {
      o.level = std::stoi(value());
    } else if (a == "--quantum") {
      o.quantum = std::stod(value());
    } else if (a == "--exponents") {
      o.exponents = parse_ints(value());
    } else {
      const auto b = parse_basis(a);
      if (!b) throw std::invalid_argument("unknown basis or option " + a);
      o.bases.push_back(*b);
    }
  }
  if (o.level < 1 || o.level > 11) throw std::invalid_argument("--level must be 1..11");
  if (!(o.quantum > 0)) throw std::invalid_argument("--quantum must be positive");
  if (o.bases.empty()) o.bases = {Basis::kLiftedButterfly};
  return o;
}

int run(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::string error;
  const auto raster = ingest::load_raster(o.input, &error);
  if (!raster) throw std::runtime_error(error);
  const ingest::RasterSampler sampler(*raster);
  if (!sampler.global()) throw std::runtime_error(o.input + " does not cover the whole sphere");
  const SphereFunction f = [&sampler](const Vec3& p) { return *sampler.at(to_lat_lon(p)); };
  const GeodesicForest forest(o.shape, o.level);
  std::printf(
      "basis,shape,level,exponent,coefficients,bytes,relative_l1,relative_l2,max_abs,rms\n");
  for (Basis b : o.bases) run_basis(o, *raster, forest, f, b);
  return 0;
}

}  // namespace
}  // namespace spherelet

int main(int argc, char** argv) {
  try {
    return spherelet::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "spherelet_fidelity_bench: %s\n", e.what());
    return 1;
  }
}
