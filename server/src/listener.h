#pragma once

// Listener: accepts connections and starts a session for each (Beast chat-multi's listener), on
// a strand of its own per connection. Beyond the connection limit a session only answers 503.

#include <chrono>
#include <memory>

#include "beast.h"
#include "shared_state.h"

namespace spherelet::server {

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  // Opens, binds and listens. Throws std::runtime_error with one sentence on failure.
  Listener(net::io_context& ioc, const tcp::endpoint& endpoint, std::shared_ptr<SharedState> state);

  void run();
  // Stops accepting (the socket closes, so the port is free once this has run).
  void stop();
  tcp::endpoint local_endpoint() const { return local_; }

 private:
  void do_accept();
  void on_accept(beast::error_code ec, tcp::socket socket);
  void start_session(tcp::socket socket);
  void retry_later(beast::error_code ec);

  // At most this many connections taken at once (the kernel's usual backlog, SOMAXCONN).
  static constexpr size_t kMaxBatch = 4096;
  // How long to wait after a failed accept (out of file descriptors and the like).
  static constexpr auto kRetryAfter = std::chrono::milliseconds(50);

  net::io_context& ioc_;
  tcp::acceptor acceptor_;
  std::shared_ptr<SharedState> state_;
  tcp::endpoint local_;
  net::steady_timer retry_;
};

}  // namespace spherelet::server
