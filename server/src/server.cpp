#include "spherelet/server/server.h"

#include <algorithm>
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
  Impl(std::shared_ptr<const ForestService> service, ServerOptions opts)
      : options(std::move(opts)),
        cpu(static_cast<size_t>(or_cores(options.cpu_threads))),
        ioc(or_cores(options.io_threads)),
        state(std::make_shared<SharedState>(std::move(service), options, cpu.get_executor())),
        signals(ioc),
        drain(ioc) {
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
    }
    listener->run();
  }

  // On an I/O thread: stop accepting, ask every session to finish, then wait for them.
  void begin_stop() {
    if (state->stopping.exchange(true)) return;
    beast::error_code ec;
    signals.cancel(ec);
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
  std::shared_ptr<SharedState> state;
  std::shared_ptr<Listener> listener;
  net::signal_set signals;
  net::steady_timer drain;
  std::chrono::steady_clock::time_point deadline;
  std::vector<std::thread> threads;
};

Server::Server(std::shared_ptr<const ForestService> service, ServerOptions options) {
  assert(service != nullptr);
  impl_ = std::make_unique<Impl>(std::move(service), std::move(options));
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

void Server::stop() {
  net::post(impl_->ioc, [impl = impl_.get()] { impl->begin_stop(); });
}

}  // namespace spherelet::server
