#include "export_command.h"

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "forest_commands.h"
#include "spherelet/server/grid_formats.h"
#include "spherelet/service/elevation_grid.h"

namespace spherelet::cli {
namespace {

// Rows are sampled in bands of this many, for the progress line.
constexpr int kBandRows = 32;

struct Export {
  std::string file, out, format = "geotiff";
  std::vector<double> bbox;
  double max_error = 0;
  double resolution = 1.0 / 12;  // degrees: ETOPO5's spacing
  int width = 0, height = 0;     // 0: from the resolution
  size_t max_cells = size_t{1} << 28;
};

// The cell counts: as given, or the box over the resolution, rounded up.
void grid_size(Export& o, const LatLonBox& box) {
  if (!(o.resolution > 0) || !std::isfinite(o.resolution))
    throw UsageError("--resolution must be a positive number of degrees");
  if (o.width == 0)
    o.width =
        std::max(1, static_cast<int>(std::ceil(box_width_degrees(box) / o.resolution - 1e-9)));
  if (o.height == 0)
    o.height =
        std::max(1, static_cast<int>(std::ceil((box.north - box.south) / o.resolution - 1e-9)));
  if (static_cast<size_t>(o.width) * static_cast<size_t>(o.height) > o.max_cells)
    throw UsageError(std::to_string(o.width) + " x " + std::to_string(o.height) +
                     " cells is over the limit of " + std::to_string(o.max_cells) +
                     ": a coarser --resolution, or a smaller box");
}

// Writes `bytes` to `path` through a temporary file beside it, synced and renamed, so that a
// failure leaves no half-written file (and an existing one untouched).
void write_atomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".partial";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + path);
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  const bool ok = done == bytes.size() && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok || ::rename(tmp.c_str(), path.c_str()) != 0) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot write " + path);
  }
}

// The box's grid, band by band, with the percentage on stderr (in place on a terminal, every 10 %
// otherwise).
ElevationGrid sample(const ForestService& s, const LatLonBox& box, const Export& o) {
  const bool terminal = ::isatty(STDERR_FILENO);
  const double dlat = (box.north - box.south) / o.height;
  ElevationGrid all;
  all.width = o.width;
  all.height = o.height;
  int shown = -1;
  for (int r0 = 0; r0 < o.height; r0 += kBandRows) {
    const int rows = std::min(kBandRows, o.height - r0);
    const LatLonBox band{box.west, box.north - (r0 + rows) * dlat, box.east, box.north - r0 * dlat};
    const ElevationGrid g = box_grid(s, band, o.width, rows, o.max_error);
    all.values.insert(all.values.end(), g.values.begin(), g.values.end());
    all.bound = std::max(all.bound, g.bound);
    all.level = std::max(all.level, g.level);
    const int percent = 100 * (r0 + rows) / o.height;
    if (terminal || percent / 10 != shown / 10) {
      std::fprintf(stderr, terminal ? "\rexport: %3d %%" : "export: %d %%\n", percent);
      shown = percent;
    }
  }
  if (terminal) std::fprintf(stderr, "\n");
  return all;
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto o = std::make_shared<Export>();
  CLI::App* cmd = app.add_subcommand("export", "A grid of a region as GeoTIFF, .npy or JSON");
  cmd->add_option("file", o->file, "Forest file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--bbox", o->bbox, "west,south,east,north in degrees (west > east crosses 180)")
      ->required()
      ->delimiter(',')
      ->expected(4);
  cmd->add_option("--max-error", o->max_error, "Error bound, metres (0: all the forest holds)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Output file")->required();
  cmd->add_option("--format", o->format, "geotiff, npy or json")->capture_default_str();
  cmd->add_option("--resolution", o->resolution, "Cell size, degrees (1/12: ETOPO5's)")
      ->capture_default_str();
  cmd->add_option("--width", o->width, "Cells across (instead of --resolution)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--height", o->height, "Cells down (instead of --resolution)")
      ->check(CLI::PositiveNumber);
  cmd->callback([o] {
    const LatLonBox box{o->bbox[0], o->bbox[1], o->bbox[2], o->bbox[3]};
    if (const auto why = check_box(box)) throw UsageError("--bbox: " + *why);
    const auto format = server::parse_grid_format(o->format);
    if (!format) throw UsageError("--format must be geotiff, npy or json, not '" + o->format + "'");
    grid_size(*o, box);
    std::string error;
    const auto s = ForestService::open(o->file, &error);
    if (!s) throw std::runtime_error(error);
    const ElevationGrid g = sample(*s, box, *o);
    write_atomically(o->out, server::encode_grid(g, box, o->max_error, s->header().units, *format));
    std::fprintf(stderr, "export: %d x %d cells to %s, within %.3f %s of the source\n", g.width,
                 g.height, o->out.c_str(), g.bound, s->header().units.c_str());
  });
}

}  // namespace spherelet::cli
