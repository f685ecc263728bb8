// How deep a forest must go for the source (issue 16, "Adaptive depth"): the flat triangles of the
// icosahedron at each level, their vertices on the raster's bilinear surface (the least a forest of
// that level can do at its vertices), against the raster's own samples. Per level: the largest,
// p99, p90 and median error at the samples, and the share above 1, 5 and 20 (the raster's units).
//   spherelet_source_depth [RASTER] [FIRST_LEVEL] [LAST_LEVEL]   (default ETOPO5, 10, 15)
// Each level locates every sample (O(level)); ETOPO5 takes about 20 s a level on one core.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/point_location.h"
#include "spherelet/ingest/raster.h"
#include "spherelet/ingest/raster_sampler.h"

using namespace spherelet;

int main(int argc, char** argv) {
  const std::string input =
      argc > 1 ? argv[1] : "NETCDF:\"/usr/share/ferret-vis/data/etopo5.cdf\":ROSE";
  const int first = argc > 2 ? std::atoi(argv[2]) : 10, last = argc > 3 ? std::atoi(argv[3]) : 15;
  std::string error;
  const auto raster = ingest::load_raster(input, &error);
  if (!raster) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  const ingest::RasterSampler sampler(*raster);
  const BaseShape& shape = base_shape(ShapeKind::kIcosahedron);
  std::printf("level  samples  max  p99  p90  median  >1  >5  >20 (%%)\n");
  for (int level = first; level <= last; ++level) {
    std::vector<float> e;
    e.reserve(raster->values.size());
    for (int row = 0; row < raster->height; ++row) {
      for (int col = 0; col < raster->width; ++col) {
        const LatLon p{raster->lat_of_row(row), raster->lon_of_col(col)};
        const auto id = locate(shape, p, level);
        const auto c = *triangle_vertices(shape, *id);
        double v[3];
        for (int k = 0; k < 3; ++k) v[k] = *sampler.at(to_lat_lon(c[k]));
        const double f =
            interpolate_gnomonic(to_unit_vector(p), c[0], c[1], c[2], v[0], v[1], v[2]);
        e.push_back(static_cast<float>(std::abs(f - raster->at(row, col))));
      }
    }
    std::sort(e.begin(), e.end());
    const size_t n = e.size();
    const auto above = [&](float x) {
      return 100.0 * static_cast<double>(e.end() - std::upper_bound(e.begin(), e.end(), x)) /
             static_cast<double>(n);
    };
    std::printf("%5d  %zu  %.1f  %.1f  %.1f  %.2f  %.3f  %.3f  %.3f\n", level, n, e.back(),
                e[n * 99 / 100], e[n * 9 / 10], e[n / 2], above(1), above(5), above(20));
    std::fflush(stdout);
  }
  return 0;
}
