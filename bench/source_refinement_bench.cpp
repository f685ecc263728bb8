// What a forest refined below its base level to a tolerance costs (issue 16, "Adaptive depth";
// core's source_refinement.h): the default build (icosahedron, lifted Butterfly, quantum 1) of a
// raster to the base level, then the refinement to tolerance T down to max level M. Prints the
// faces asked for and subdivided per level, the passes, the deep vertices and the bytes their
// gammas take packed (coefficient_codec.h, the file's codec), the error left at the samples, the
// wall time of each stage and the process' peak memory.
//   spherelet_source_refinement [RASTER] [BASE_LEVEL] [T] [M] [PREDICTION]
// (default ETOPO5, 10, 5, 22, butterfly; `linear` refines with the Linear prediction below the
// base level, whose restriction is the neighbours alone)

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "spherelet/core/coefficient_codec.h"
#include "spherelet/core/source_refinement.h"
#include "spherelet/ingest/raster.h"
#include "spherelet/ingest/raster_sampler.h"
#include "spherelet/ingest/raster_samples.h"
#include "spherelet/store/forest_builder.h"

using namespace spherelet;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

double peak_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string input =
      argc > 1 ? argv[1] : "NETCDF:\"/usr/share/ferret-vis/data/etopo5.cdf\":ROSE";
  BuildOptions b;
  b.level = argc > 2 ? std::atoi(argv[2]) : 10;
  SourceRefinementOptions o;
  o.tolerance = argc > 3 ? std::atof(argv[3]) : 5;
  o.max_level = argc > 4 ? std::atoi(argv[4]) : 22;
  o.quantum = b.quantum;
  o.basis = argc > 5 && std::string(argv[5]) == "linear" ? Basis::kLinear : b.basis;
  std::string error;
  const auto raster = ingest::load_raster(input, &error);
  if (!raster) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  const ingest::RasterSampler sampler(*raster);
  const SphereFunction f = [&sampler](const Vec3& p) { return *sampler.at(to_lat_lon(p)); };
  const ingest::RasterSamples samples(*raster);
  auto t0 = std::chrono::steady_clock::now();
  const BuiltForest built = build_forest(b, f, {}, &samples);
  const double build_s = seconds_since(t0);
  std::printf("base: level %d, T %.1f, max %.1f, rms %.2f at %llu samples; %.1f s, peak %.0f MB\n",
              b.level, built.header.tolerance, built.header.representation_error.max,
              built.header.representation_error.rms,
              static_cast<unsigned long long>(built.header.source_samples), build_s, peak_mb());
  std::fflush(stdout);
  t0 = std::chrono::steady_clock::now();
  const SourceRefinement r(*built.forest, built.representation, f, samples, o);
  const double refine_s = seconds_since(t0);
  const SourceRefinementStats& s = r.stats();
  std::printf("refined to T %.1f, M %d: %d passes, %.1f s, peak %.0f MB, held %.0f MB\n",
              o.tolerance, o.max_level, s.passes, refine_s, peak_mb(),
              static_cast<double>(s.memory_bytes) / 1e6);
  std::printf("stages (s): locate %.1f, measure %.1f, refine %.1f, values %.1f, flat bounds %.1f\n",
              s.seconds_locate, s.seconds_measure, s.seconds_refine, s.seconds_values,
              s.seconds_flat);
  std::printf("level  asked  subdivided\n");
  for (size_t j = 0; j < s.subdivided.size(); ++j) {
    if (s.asked[j] == 0 && s.subdivided[j] == 0) continue;
    std::printf("%5zu  %zu  %zu\n", j + static_cast<size_t>(b.level), s.asked[j], s.subdivided[j]);
  }
  std::vector<int64_t> gammas;
  for (uint32_t v = 0; v < r.forest().vertex_count(); ++v)
    if (r.forest().vertex_level(v) > b.level) gammas.push_back(r.gamma(v));
  std::vector<uint8_t> packed;
  encode_coefficients(gammas, packed);
  std::printf(
      "deep vertices %zu, packed gammas %.2f MB; samples %zu, over T %zu, max %.2f, "
      "deep vertex max %.2f\n",
      s.deep_vertices, static_cast<double>(packed.size()) / 1e6, s.samples, s.over_tolerance,
      s.max_error, s.max_vertex_error);
  return 0;
}
