// spherelet: spherical wavelets for planetary relief (docs/design.md, "Commands").

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "demo.h"
#include "experiment.h"
#include "export_command.h"
#include "forest_commands.h"
#include "serve.h"

int main(int argc, char** argv) {
  CLI::App app{"spherelet: spherical wavelets (Schroeder & Sweldens 1995) for planetary relief"};
  app.require_subcommand(1);
  spherelet::cli::add_demo_command(app);
  spherelet::cli::add_experiment_command(app);
  spherelet::cli::add_build_command(app);
  spherelet::cli::add_merge_command(app);
  spherelet::cli::add_info_command(app);
  spherelet::cli::add_query_command(app);
  spherelet::cli::add_export_command(app);
  spherelet::cli::add_serve_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const spherelet::cli::UsageError& e) {
    std::fprintf(stderr, "spherelet: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    // One clear line, never a stack trace.
    std::fprintf(stderr, "spherelet: %s\n", e.what());
    return 1;
  }
  return 0;
}
