#include "shared_state.h"

#include <spdlog/sinks/stdout_sinks.h>

#include <vector>

#include "http_session.h"

namespace spherelet::server {

SharedState::SharedState(std::vector<ForestSource> sources, const ServerOptions& options_in,
                         net::thread_pool::executor_type cpu_in)
    : options(options_in), forests(std::move(sources), options_in), cpu(cpu_in) {
  if (!options.web_root.empty()) web.emplace(options.web_root);
  if (!options.quiet) {
    log = std::make_shared<spdlog::logger>("spherelet",
                                           std::make_shared<spdlog::sinks::stderr_sink_mt>());
    log->set_pattern("%Y-%m-%dT%H:%M:%S.%e %v");
  }
}

void SharedState::add_session(HttpSession* s, std::weak_ptr<HttpSession> w) {
  std::lock_guard lock(sessions_mutex_);
  sessions_.emplace(s, std::move(w));
}

void SharedState::remove_session(HttpSession* s) {
  std::lock_guard lock(sessions_mutex_);
  sessions_.erase(s);
}

void SharedState::for_each_session(const std::function<void(std::shared_ptr<HttpSession>)>& f) {
  // Collected first and called outside the lock: the last reference to a session may drop in
  // here, and its destructor takes the lock.
  std::vector<std::shared_ptr<HttpSession>> open;
  {
    std::lock_guard lock(sessions_mutex_);
    for (auto& [p, w] : sessions_) {
      if (auto s = w.lock()) open.push_back(std::move(s));
    }
  }
  for (auto& s : open) f(s);
}

size_t SharedState::session_count() {
  std::lock_guard lock(sessions_mutex_);
  return sessions_.size();
}

}  // namespace spherelet::server
