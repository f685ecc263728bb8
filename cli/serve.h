#pragma once

#include <CLI/CLI.hpp>
#include <array>
#include <string>

namespace spherelet::cli {

// `spherelet serve [--forest FILE] [--port 8080] [--address 127.0.0.1] [--web DIR] [--threads N]
// [--quiet]`: the v1 HTTP API (docs/http.md; docs/design.md, "HTTP API") until SIGINT or SIGTERM.
void add_serve_command(CLI::App& app);

// The default earth forest's file name, its configuration in the name so that a file built
// with another one is not taken for it.
inline constexpr const char* kDefaultForestName = "etopo5-icosahedron-10-b2-t50-q16.forest";

// What it is built with beyond `spherelet build`'s defaults (ETOPO5, icosahedron, lifted
// Butterfly, level 10): two levels per patch, refined to 50 m, gammas in steps of 16 m (why: in
// ensure_default_forest). The Docker image, bench/run-all, bench/run-wasm-vs-native.sh and
// docs/http.md say the same (tests/cli/serve_test.cpp reads them).
inline constexpr std::array<const char*, 6> kDefaultForestFlags = {
    "--band", "2", "--tolerance", "50", "--quantum", "16"};

// The default earth forest: kDefaultForestName in $SPHERELET_DATA, or in /var/lib/spherelet when
// SPHERELET_DATA is not set.
std::string default_forest_path();

// Makes sure the default forest exists: if it is missing, builds it by running this program's
// own `build` command (ETOPO5, icosahedron, lifted Butterfly, level 10: the earth's defaults,
// docs/design.md "Bases"; two levels per patch, gammas in steps of 16 m, refined to 50 m) into
// that path, creating its folder. Throws std::runtime_error with one sentence if the build cannot
// run or fails.
void ensure_default_forest(const std::string& path);

}  // namespace spherelet::cli
