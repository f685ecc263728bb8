#pragma once

// SharedState: what every connection of one server shares (Beast chat-multi's shared_state):
// the service (the forest being served), options, caches, metrics, the log, the CPU pool's
// executor, and the registry of open sessions that a graceful stop walks.

#include <spdlog/logger.h>

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "beast.h"
#include "spherelet/server/metrics.h"
#include "spherelet/server/patch_cache.h"
#include "spherelet/server/server.h"
#include "spherelet/server/static_files.h"
#include "spherelet/service/forest_service.h"

namespace spherelet::server {

class HttpSession;

struct SharedState {
  SharedState(std::shared_ptr<const ForestService> service_in, const ServerOptions& options_in,
              net::thread_pool::executor_type cpu_in);

  std::shared_ptr<const ForestService> service;
  ServerOptions options;
  net::thread_pool::executor_type cpu;  // region streams and big gzip bodies run here
  std::optional<StaticFiles> web;
  Metrics metrics;
  PatchCache cache;
  PatchCache tiles;                     // /v1/tiles' PNGs by tile_key (tile_service.cpp)
  std::shared_ptr<spdlog::logger> log;  // null with --quiet

  // Made once: the forest does not change while it is served.
  std::string digest;  // ForestService::digest()
  std::string info_json, info_proto;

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

}  // namespace spherelet::server
