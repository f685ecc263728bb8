#pragma once

#include <CLI/CLI.hpp>

namespace spherelet::cli {

// `spherelet demo`: analyse, threshold and synthesise the paper's f = sqrt(|s_x|) (section 3.8).
void add_demo_command(CLI::App& app);

}  // namespace spherelet::cli
