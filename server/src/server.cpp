#include "spherelet/server/server.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <thread>
#include <vector>

#include "beast.h"
#include "http_session.h"
#include "listener.h"
#include "shared_state.h"

namespace spherelet::server {
namespace {

// How often a graceful stop looks whether every session has ended.
constexpr auto kDrainPoll = std::chrono::milliseconds(10);

int or_cores(int n) {
  if (n > 0) return n;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

}  // namespace

// Destroyed in reverse order: threads, timers, listener, state, then the io_context (which
// destroys the handlers still queued, and with them their sessions), the CPU pool last.
struct Server::Impl {
  Impl(std::vector<ForestSource> forests, ServerOptions opts)
      : options(std::move(opts)),
        cpu(static_cast<size_t>(or_cores(options.cpu_threads))),
        ioc(or_cores(options.io_threads)),
        control(net::make_strand(ioc)),
        state(std::make_shared<SharedState>(std::move(forests), options, cpu.get_executor())),
        signals(control),
        hangup(control),
        drain(control),
        watch(control) {
    beast::error_code ec;
    const auto address = net::ip::make_address(options.address, ec);
    if (ec) throw std::runtime_error("not an IP address: '" + options.address + "'");
    listener = std::make_shared<Listener>(ioc, tcp::endpoint(address, options.port), state);
    if (options.handle_signals) {
      signals.add(SIGINT);
      signals.add(SIGTERM);
      signals.async_wait([this](beast::error_code e, int) {
        if (!e) begin_stop();
      });
      hangup.add(SIGHUP);
      wait_hangup();
    }
    if (options.watch_interval.count() > 0) wait_watch();
    listener->run();
  }

  void wait_hangup() {
    hangup.async_wait([this](beast::error_code e, int) {
      if (e || state->stopping.load()) return;
      reload();
      wait_hangup();
    });
  }

  // The file watch: a stat() of each forest's file per interval, the reopening on the CPU pool.
  void wait_watch() {
    watch.expires_after(options.watch_interval);
    watch.async_wait([this](beast::error_code e) {
      if (e || state->stopping.load()) return;
      reload();
      wait_watch();
    });
  }

  // Opening a forest reads the whole file for its digest: never on an I/O thread. At most one
  // reload is queued or running, so that the watch's ticks during a long one do not fill the CPU
  // pool with waiting tasks; one asked for meanwhile runs once it is done.
  void reload() {
    if (reloading.exchange(true)) {
      again = true;
      return;
    }
    net::post(cpu, [this] {
      do {
        again = false;
        if (state->stopping.load()) break;
        for (const std::string& line : state->forests.reload()) {
          if (state->log) state->log->info("reload: {}", line);
        }
      } while (again.load());
      reloading = false;
      // Asked for between the last pass and the line above: not lost.
      if (again.exchange(false) && !state->stopping.load()) reload();
    });
  }

  // On the control strand: stop accepting, ask every session to finish, then wait for them.
  void begin_stop() {
    if (state->stopping.exchange(true)) return;
    beast::error_code ec;
    signals.cancel(ec);
    hangup.cancel(ec);
    watch.cancel();
    listener->stop();
    state->for_each_session(
        [](std::shared_ptr<HttpSession> s) { net::post(s->executor(), [s] { s->stop(); }); });
    deadline = std::chrono::steady_clock::now() + options.shutdown_grace;
    poll_drained();
  }

  void poll_drained() {
    if (state->session_count() == 0 || std::chrono::steady_clock::now() >= deadline) {
      ioc.stop();
      return;
    }
    drain.expires_after(kDrainPoll);
    drain.async_wait([this](beast::error_code) { poll_drained(); });
  }

  ServerOptions options;
  net::thread_pool cpu;
  net::io_context ioc;
  // The server's own handlers (signals, the watch, the drain) run here, one at a time: a stop
  // never meets a timer being re-armed on another I/O thread.
  net::strand<net::io_context::executor_type> control;
  std::shared_ptr<SharedState> state;
  std::shared_ptr<Listener> listener;
  net::signal_set signals;
  net::signal_set hangup;  // SIGHUP: reload
  net::steady_timer drain;
  net::steady_timer watch;
  std::atomic<bool> reloading{false}, again{false};
  std::chrono::steady_clock::time_point deadline;
  std::vector<std::thread> threads;
};

Server::Server(std::shared_ptr<const ForestService> service, ServerOptions options) {
  assert(service != nullptr);
  std::vector<ForestSource> one(1);
  one.front().service = std::move(service);
  impl_ = std::make_unique<Impl>(std::move(one), std::move(options));
}

Server::Server(std::vector<ForestSource> forests, ServerOptions options) {
  assert(!forests.empty());
  impl_ = std::make_unique<Impl>(std::move(forests), std::move(options));
}

Server::~Server() {
  stop();
  wait();
  impl_->cpu.join();
}

uint16_t Server::port() const {
  return impl_->listener->local_endpoint().port();
}

std::string Server::url() const {
  const auto endpoint = impl_->listener->local_endpoint();
  const auto address = endpoint.address();
  const std::string host = address.is_v6() ? "[" + address.to_string() + "]" : address.to_string();
  return "http://" + host + ":" + std::to_string(endpoint.port());
}

void Server::start() {
  if (!impl_->threads.empty()) return;
  const int n = or_cores(impl_->options.io_threads);
  for (int i = 0; i < n; ++i) impl_->threads.emplace_back([this] { impl_->ioc.run(); });
}

void Server::wait() {
  for (auto& t : impl_->threads) {
    if (t.joinable()) t.join();
  }
}

void Server::reload() {
  impl_->reload();
}

void Server::stop() {
  net::post(impl_->control, [impl = impl_.get()] { impl->begin_stop(); });
}

}  // namespace spherelet::server
