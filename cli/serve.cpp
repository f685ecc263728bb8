#include "serve.h"

#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

#include "spherelet/server/server.h"
#include "spherelet/service/forest_service.h"

extern char** environ;

namespace spherelet::cli {
namespace {

struct ServeCommand {
  std::vector<std::string> forests;  // [NAME=]FILE each
  uint16_t port = 8080;
  std::string address = "127.0.0.1";
  std::string web;
  int threads = 0;
  double watch = 2;  // seconds between looks at the forests' files; 0: only on SIGHUP
  bool quiet = false;
};

// Every connection is a file descriptor. The soft limit is often 1,024 (systemd's default), far
// below the server's own connection limit (4,096): take the hard limit, so that the 503 at that
// limit, not a failing accept(), is what turns clients away.
void raise_open_file_limit() {
  rlimit r{};
  if (getrlimit(RLIMIT_NOFILE, &r) != 0 || r.rlim_cur >= r.rlim_max) return;
  r.rlim_cur = r.rlim_max;
  if (setrlimit(RLIMIT_NOFILE, &r) != 0) {
    std::fprintf(stderr, "spherelet: cannot raise the open-file limit: %s\n", std::strerror(errno));
  }
}

// --forest [NAME=]FILE: a name before the first '=' if it is one (server::valid_forest_name's
// rule), "earth" for the first without one. Throws CLI::ValidationError for a later one without.
std::vector<server::ForestSource> forest_sources(const std::vector<std::string>& flags) {
  std::vector<server::ForestSource> out;
  for (const std::string& flag : flags) {
    server::ForestSource s;
    const size_t eq = flag.find('=');
    const std::string name = eq == std::string::npos ? std::string() : flag.substr(0, eq);
    if (!name.empty() && name.find('/') == std::string::npos) {
      s.name = name;
      s.path = flag.substr(eq + 1);
    } else if (out.empty()) {
      s.path = flag;  // named "earth"
    } else {
      throw CLI::ValidationError("--forest",
                                 "'" + flag + "': only the first --forest may omit its NAME=");
    }
    out.push_back(std::move(s));
  }
  if (out.empty()) {
    out.emplace_back();
    out.back().path = default_forest_path();
    ensure_default_forest(out.back().path);
  }
  return out;
}

// Opens the forest a source names, saying what a forest served from the dense tables costs.
void open_source(server::ForestSource& s) {
  std::string error;
  const std::string& path = s.path;
  std::shared_ptr<const ForestService> service = ForestService::open(path, &error);
  if (!service) throw std::runtime_error(error);
  if (!service->sparse_elevation()) {
    // A lifted forest with the paper's rule (format version 1, or built with --lifting finest):
    // its lifting weights rest on integrals down to the finest level, so /v1/elevation needs the
    // dense forest, transform and coefficients in memory (store_synthesis.h).
    std::fprintf(stderr,
                 "spherelet: %s records the finest lifting rule: /v1/elevation uses dense tables "
                 "(4^level entries: 1.4 GB resident at level 10); `spherelet build` (its default "
                 "--lifting local-refined, or local) makes a forest served from the file alone\n",
                 path.c_str());
  }
  service->prepare();  // the integrals' table, before the first tile rather than during it
  s.service = std::move(service);
}

void run_serve(const ServeCommand& o) {
  raise_open_file_limit();
  std::vector<server::ForestSource> sources = forest_sources(o.forests);
  std::string served;
  for (server::ForestSource& s : sources) {
    open_source(s);
    served += (served.empty() ? "" : ", ") + (sources.size() > 1 ? s.name + "=" : "") + s.path;
  }
  server::ServerOptions options;
  options.address = o.address;
  options.port = o.port;
  options.web_root = o.web;
  options.io_threads = o.threads;
  options.watch_interval = std::chrono::milliseconds(static_cast<int64_t>(o.watch * 1000));
  options.quiet = o.quiet;
  server::Server server(std::move(sources), options);
  server.start();
  // The one line scripts and tests wait for (with --port 0 it names the port chosen).
  std::printf("spherelet: serving %s at %s\n", served.c_str(), server.url().c_str());
  std::fflush(stdout);
  server.wait();
  if (!o.quiet) std::fprintf(stderr, "spherelet: stopped\n");
}

}  // namespace

std::string default_forest_path() {
  const char* data = std::getenv("SPHERELET_DATA");
  const std::filesystem::path folder =
      data != nullptr && *data != '\0' ? data : "/var/lib/spherelet";
  return (folder / kDefaultForestName).string();
}

void ensure_default_forest(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return;
  const auto folder = std::filesystem::path(path).parent_path();
  if (!folder.empty()) std::filesystem::create_directories(folder, ec);
  if (ec) {
    throw std::runtime_error("cannot create " + folder.string() + " for the default forest: " +
                             ec.message() + " (set SPHERELET_DATA or pass --forest)");
  }
  std::fprintf(stderr,
               "spherelet: %s is missing; building it from ETOPO5 to 50 m (about a minute and a "
               "half, under 3 GB)\n",
               path.c_str());
  // The build is this same program's `build` command; running it as a child keeps its memory
  // (the level-10 forest's tables) out of the server's.
  // Refined below level 10 to T = 50 m (docs/benchmarks.md, "Refined to a tolerance"): of the
  // tolerances measured (100, 50, 20 m) the smallest whose build stays under 3 GB here (20 m takes
  // 4.2 GB; 5 m would need some 60-70 million deep vertices). Two levels per patch: of the bands
  // measured on the report's zooms, the fewest bytes a stream within E (docs/benchmarks.md, "Bases
  // and bands on the zoom"; 1.28x the pyramid at Everest where three levels cost 1.61x). Gammas
  // in steps of 16 m: the coarsest power of two that keeps the forest's tolerance at 50 m (32 m
  // leaves it at 85.5 m), 0.65x the pyramid's bytes on that zoom where 1 m costs 0.86x
  // (docs/benchmarks.md, "The quantum on the zoom").
  std::vector<std::string> args = {"spherelet", "build",       "--output", path,
                                   "--shape",   "icosahedron", "--basis",  "lifted-butterfly",
                                   "--level",   "10"};
  args.insert(args.end(), kDefaultForestFlags.begin(), kDefaultForestFlags.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, argv.data(), environ) != 0) {
    throw std::runtime_error("cannot start the build of the default forest");
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("lost the build of the default forest");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("building the default forest " + path + " failed");
  }
}

void add_serve_command(CLI::App& app) {
  auto o = std::make_shared<ServeCommand>();
  CLI::App* cmd = app.add_subcommand("serve", "Serve a forest over HTTP (docs/http.md)");
  cmd->add_option("--forest", o->forests,
                  std::string("[NAME=]FILE, repeatable: a forest served under /v1/forests/NAME/ ") +
                      "(the first, also the bare /v1/ routes' default, is 'earth' unless named; " +
                      "default: $SPHERELET_DATA or /var/lib/spherelet, " + kDefaultForestName +
                      ", built if missing). A file replaced (by rename) is reloaded: see --watch");
  cmd->add_option("--watch", o->watch,
                  "Seconds between looks at the forest files for a replacement, which is then "
                  "served without a restart; 0: only on SIGHUP")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
  cmd->add_option("--port", o->port, "TCP port; 0 picks a free one")->capture_default_str();
  cmd->add_option("--address", o->address, "Address to listen on")->capture_default_str();
  cmd->add_option("--web", o->web, "Folder of the web client's files, served at /")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--threads", o->threads, "I/O threads (default: the cores)")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--quiet", o->quiet, "No log line per request");
  cmd->callback([o] { run_serve(*o); });
}

}  // namespace spherelet::cli
