#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace spherelet::cli {

// `spherelet serve [--forest FILE] [--port 8080] [--address 127.0.0.1] [--web DIR] [--threads N]
// [--quiet]`: the v1 HTTP API (docs/http.md; docs/design.md, "HTTP API") until SIGINT or SIGTERM.
void add_serve_command(CLI::App& app);

// The default earth forest: $SPHERELET_DATA/etopo5-icosahedron-10-t50.forest, or
// /var/lib/spherelet/etopo5-icosahedron-10-t50.forest when SPHERELET_DATA is not set.
std::string default_forest_path();

// Makes sure the default forest exists: if it is missing, builds it by running this program's
// own `build` command (ETOPO5, icosahedron, lifted Butterfly, level 10: the earth's defaults,
// docs/design.md "Bases") into that path, creating its folder. Throws std::runtime_error with one
// sentence if the build cannot run or fails.
void ensure_default_forest(const std::string& path);

}  // namespace spherelet::cli
