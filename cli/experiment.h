#pragma once

#include <CLI/CLI.hpp>

namespace spherelet::cli {

// `spherelet experiment NAME --out DIR`: the paper's experiments, as CSV and PNG plots.
void add_experiment_command(CLI::App& app);

}  // namespace spherelet::cli
