#pragma once

// SharedState: what every connection of one server shares (Beast chat-multi's shared_state):
// the forests being served (forest_catalog.h), options, metrics, the log, the CPU pool's
// executor, and the registry of open sessions that a graceful stop walks. Scope: what one request
// is answered from.

#include <spdlog/logger.h>

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "beast.h"
#include "forest_catalog.h"
#include "spherelet/server/metrics.h"
#include "spherelet/server/server.h"
#include "spherelet/server/static_files.h"
#include "spherelet/service/forest_service.h"

namespace spherelet::server {

class HttpSession;

struct SharedState {
  SharedState(std::vector<ForestSource> sources, const ServerOptions& options_in,
              net::thread_pool::executor_type cpu_in);

  ServerOptions options;
  ForestCatalog forests;
  net::thread_pool::executor_type cpu;  // region streams and big gzip bodies run here
  std::optional<StaticFiles> web;
  Metrics metrics;
  std::shared_ptr<spdlog::logger> log;  // null with --quiet

  std::atomic<bool> stopping{false};

  void add_session(HttpSession* s, std::weak_ptr<HttpSession> w);
  void remove_session(HttpSession* s);
  // Calls f on every open session (under the registry's lock: f must only post work).
  void for_each_session(const std::function<void(std::shared_ptr<HttpSession>)>& f);
  size_t session_count();

 private:
  std::mutex sessions_mutex_;
  std::unordered_map<HttpSession*, std::weak_ptr<HttpSession>> sessions_;
};

// What one request is answered from: the server's state and one snapshot of the forest its path
// names (router.cpp), held to the answer's last byte.
struct Scope {
  SharedState& state;
  std::shared_ptr<SharedState> owner;  // `state` itself, for work that outlives the call
  std::shared_ptr<const ServedForest> forest;
  bool versioned = false;  // asked under /v1/forests/{name}@{version}/: immutable
};

}  // namespace spherelet::server
