#pragma once

// Server: the HTTP API of docs/design.md on Boost.Beast (docs/http.md), over one or more forests
// (ForestService, the engine's only facade). Shaped like Beast's chat-multi example: a listener
// accepts, one http_session per connection runs on its own strand, shared state holds the
// service, caches and metrics. A fixed pool of I/O threads runs the sockets; region selection,
// streaming and gzip of big bodies run on a separate pool of CPU threads, so a heavy request
// never stalls the I/O of other connections.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "spherelet/service/forest_service.h"

namespace spherelet::server {

// One forest a server holds: its name in URLs (/v1/forests/{name}/, docs/http.md "Forests") and
// its file. `service` may be given already open (then `path` is only watched; empty: never
// reloaded); otherwise the server opens `path`.
struct ForestSource {
  std::string name = "earth";
  std::string path;
  std::shared_ptr<const ForestService> service;
};

struct ServerOptions {
  std::string address = "127.0.0.1";
  uint16_t port = 8080;        // 0: an ephemeral port (see Server::port())
  int io_threads = 0;          // 0: the hardware's cores
  int cpu_threads = 0;         // 0: the hardware's cores
  std::string web_root;        // --web DIR; empty: "/" is a small built-in page
  bool quiet = false;          // no per-request log lines
  bool handle_signals = true;  // SIGINT/SIGTERM stop the server gracefully; SIGHUP reloads

  size_t max_connections = 4096;                     // beyond: 503 and close
  size_t header_limit = 16 * 1024;                   // request line + headers; beyond: 431
  size_t body_limit = 1 << 20;                       // request body; beyond: 413
  size_t max_points = 10'000;                        // POST /v1/elevation; beyond: 413
  size_t max_samples = 10'000;                       // /v1/profile's samples; beyond: 400
  size_t max_grid_cells = 1 << 20;                   // /v1/grid's width x height; beyond: 413
  std::chrono::milliseconds idle_timeout{30'000};    // between requests on a kept-alive socket
  std::chrono::milliseconds header_timeout{10'000};  // from a request's first byte to its end
  std::chrono::milliseconds write_timeout{30'000};   // per write to a slow client
  std::chrono::milliseconds shutdown_grace{10'000};  // in-flight work gets this long at stop
  size_t patch_cache_bytes = 32u << 20;
  size_t tile_cache_bytes = 64u << 20;    // encoded map tiles (a few hundred to a thousand)
  size_t region_chunk_bytes = 64u << 10;  // a region stream's chunks (the first is smaller)
  // How often the forests' files are looked at for a replacement (Server::reload); 0: only on
  // reload() and SIGHUP.
  std::chrono::milliseconds watch_interval{2'000};
};

class Server {
 public:
  // Binds and listens (so port() is known at once). Throws std::runtime_error with one sentence
  // if the address cannot be bound or --web is not a directory. REQUIRES: service != nullptr.
  Server(std::shared_ptr<const ForestService> service, ServerOptions options);
  // Several forests, the first the default one (the bare /v1/ routes). Also throws for a bad or
  // repeated name or a forest file that does not open. REQUIRES: !forests.empty().
  Server(std::vector<ForestSource> forests, ServerOptions options);
  // Stops (as stop()) and joins every thread.
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  uint16_t port() const;
  // "http://127.0.0.1:8080" (IPv6 addresses in brackets).
  std::string url() const;

  // Starts the I/O and CPU threads and returns.
  void start();
  // Blocks until the server has stopped: after stop() or a signal, once in-flight requests are
  // answered (or shutdown_grace has passed).
  void wait();
  // Graceful stop: accept no more connections, let every request already read be answered,
  // close idle connections. Returns at once; thread-safe, idempotent.
  void stop();
  // Reopens, on the CPU pool, every forest whose file was replaced since it was opened (SIGHUP
  // and the file watch call it): requests already routed finish on the version they began with,
  // later ones get the new one; a file that does not open leaves its forest as it was (logged).
  // Returns at once; thread-safe.
  void reload();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spherelet::server
