#pragma once

#include <CLI/CLI.hpp>

namespace spherelet::cli {

// `spherelet export FILE --bbox W,S,E,N --max-error E --out OUT.tif`: a grid of a region as
// GeoTIFF (or .npy, JSON), the same bytes /v1/grid sends (docs/design.md, "Commands").
void add_export_command(CLI::App& app);

}  // namespace spherelet::cli
