#pragma once

#include <CLI/CLI.hpp>
#include <stdexcept>

namespace spherelet::cli {

// Bad input on the command line that the parser's own checks do not catch: main prints its one
// line and exits with 2, before anything is read or written.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// `spherelet build`: a raster to a forest file (docs/design.md, "Commands").
void add_build_command(CLI::App& app);
// `spherelet merge PART...`: the parts of a split build (build --part K/N) joined into its forest.
void add_merge_command(CLI::App& app);
// `spherelet info FILE`: what a forest holds, as JSON.
void add_info_command(CLI::App& app);
// `spherelet query FILE --bbox W,S,E,N --max-error E`: the region's patches, as JSON lines.
void add_query_command(CLI::App& app);

}  // namespace spherelet::cli
