// spherelet-serve: `spherelet serve` alone, for the container image (docker/Dockerfile). It links
// neither GDAL (ingest) nor the experiments, so the image needs only the server's few shared
// libraries, not GDAL's ~450 MB of dependencies. Forests are built with the full `spherelet`.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "serve.h"

int main(int argc, char** argv) {
  CLI::App app{"spherelet (serve only): the HTTP API of a spherical-wavelet forest"};
  app.require_subcommand(1);
  spherelet::cli::add_serve_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "spherelet: %s\n", e.what());
    return 1;
  }
  return 0;
}
