#include "listener.h"

#include <stdexcept>

#include "http_session.h"

namespace spherelet::server {

Listener::Listener(net::io_context& ioc, const tcp::endpoint& endpoint,
                   std::shared_ptr<SharedState> state)
    : ioc_(ioc), acceptor_(net::make_strand(ioc)), state_(std::move(state)), retry_(ioc) {
  beast::error_code ec;
  const auto check = [&](const char* what) {
    if (ec) {
      throw std::runtime_error(std::string("cannot ") + what + " " +
                               endpoint.address().to_string() + ":" +
                               std::to_string(endpoint.port()) + ": " + ec.message());
    }
  };
  acceptor_.open(endpoint.protocol(), ec);
  check("open a socket for");
  acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  check("set SO_REUSEADDR on");
  acceptor_.bind(endpoint, ec);
  check("bind");
  acceptor_.listen(net::socket_base::max_listen_connections, ec);
  check("listen on");
  // on_accept takes every connection already waiting with accept() calls that must not block.
  acceptor_.non_blocking(true, ec);
  check("make non-blocking the socket of");
  local_ = acceptor_.local_endpoint(ec);
  check("read the address of");
}

void Listener::run() {
  net::dispatch(acceptor_.get_executor(), [self = shared_from_this()] { self->do_accept(); });
}

void Listener::stop() {
  net::dispatch(acceptor_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    self->acceptor_.close(ec);
    self->retry_.cancel();
  });
}

void Listener::do_accept() {
  // Each connection gets its own strand: its handlers never run at once, other connections'
  // run in parallel on the other I/O threads.
  acceptor_.async_accept(net::make_strand(ioc_),
                         beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
}

void Listener::on_accept(beast::error_code ec, tcp::socket socket) {
  if (!acceptor_.is_open()) return;
  if (ec) return retry_later(ec);
  start_session(std::move(socket));
  // Take every connection already waiting before accepting asynchronously again. One accept per
  // completion lets waiting connections queue behind a handler of every open connection each
  // time: under 1,000 busy keep-alive connections the backlog took about 19 s to drain, and the
  // requests sent on those connections waited as long (scripts/reliability/load.sh timed out).
  for (size_t taken = 0; taken < kMaxBatch; ++taken) {
    tcp::socket next = acceptor_.accept(net::make_strand(ioc_), ec);
    if (ec == net::error::would_block || ec == net::error::try_again) break;
    if (ec) return retry_later(ec);
    start_session(std::move(next));
  }
  do_accept();
}

void Listener::start_session(tcp::socket socket) {
  beast::error_code ec;
  socket.set_option(tcp::no_delay(true), ec);
  const bool reject =
      static_cast<size_t>(state_->metrics.open_connections()) >= state_->options.max_connections;
  std::make_shared<HttpSession>(std::move(socket), state_, reject)->run();
}

// Out of file descriptors and the like: wait a little rather than spin.
void Listener::retry_later(beast::error_code ec) {
  if (state_->log) state_->log->warn("accept: {}", ec.message());
  retry_.expires_after(kRetryAfter);
  retry_.async_wait([self = shared_from_this()](beast::error_code e) {
    if (!e && self->acceptor_.is_open()) self->do_accept();
  });
}

}  // namespace spherelet::server
