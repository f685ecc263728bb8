#pragma once

#include <CLI/CLI.hpp>

namespace spherelet::cli {

// `spherelet build`: a raster to a forest file (docs/design.md, "Commands").
void add_build_command(CLI::App& app);
// `spherelet info FILE`: what a forest holds, as JSON.
void add_info_command(CLI::App& app);
// `spherelet query FILE --bbox W,S,E,N --max-error E`: the region's patches, as JSON lines.
void add_query_command(CLI::App& app);

}  // namespace spherelet::cli
