#include "http_session.h"

#include "reply_work.h"

namespace spherelet::server {
namespace {

constexpr size_t kMaxDrain = 1 << 20;     // bytes read and dropped after a half-close, at most
constexpr size_t kLogTarget = 200;        // characters of the target kept for the log
constexpr size_t kFirstRead = 16 * 1024;  // the first read of a request, at most
constexpr auto kDrainTimeout = std::chrono::seconds(1);  // for the client to stop sending

}  // namespace

HttpSession::HttpSession(tcp::socket&& socket, std::shared_ptr<SharedState> state, bool reject)
    : stream_(std::move(socket)), state_(std::move(state)), reject_(reject) {
  state_->metrics.connection_opened();
}

HttpSession::~HttpSession() {
  state_->remove_session(this);
  state_->metrics.connection_closed();
}

void HttpSession::run() {
  state_->add_session(this, weak_from_this());
  // Start on the connection's strand: from here on every handler runs there.
  net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
    if (self->reject_) {
      self->state_->metrics.connection_rejected();
      self->started_ = std::chrono::steady_clock::now();
      self->method_ = "-";
      self->target_ = "-";
      Reply reply = error_reply(503, "overloaded", "too many connections; retry later", kHttp11);
      reply.response.keep_alive(false);
      self->send(std::move(reply));
      return;
    }
    self->do_read();
  });
}

void HttpSession::stop() {
  stopping_ = true;
  if (idle_) stream_.cancel();
}

void HttpSession::do_read() {
  if (stopping_ || state_->stopping.load()) return close();
  parser_.emplace();
  parser_->header_limit(static_cast<std::uint32_t>(state_->options.header_limit));
  parser_->body_limit(state_->options.body_limit);
  if (buffer_.size() > 0) return read_request();  // a pipelined request is already here
  idle_ = true;
  stream_.expires_after(state_->options.idle_timeout);
  stream_.async_read_some(
      buffer_.prepare(kFirstRead),
      beast::bind_front_handler(&HttpSession::on_first_bytes, shared_from_this()));
}

void HttpSession::on_first_bytes(beast::error_code ec, size_t n) {
  idle_ = false;
  if (ec) return close();  // idle timeout, the client left, or a stop
  buffer_.commit(n);
  read_request();
}

void HttpSession::read_request() {
  stream_.expires_after(state_->options.header_timeout);
  http::async_read(stream_, buffer_, *parser_,
                   beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
}

void HttpSession::on_read(beast::error_code ec, size_t) {
  // The client left, a stop, or the header timeout (tcp_stream has closed the socket: there is
  // nobody to send a 408 to).
  if (ec == http::error::end_of_stream || ec == net::error::operation_aborted ||
      ec == beast::error::timeout) {
    return close();
  }
  if (ec) {
    // The stream cannot be trusted past a bad request: answer once, then close.
    started_ = std::chrono::steady_clock::now();
    method_ = "-";
    target_ = "-";
    unsigned status = 400;
    std::string code = "bad_request", message = "malformed HTTP request: " + ec.message();
    if (ec == http::error::header_limit) {
      status = 431, code = "header_too_large";
      message =
          "request header larger than " + std::to_string(state_->options.header_limit) + " bytes";
    } else if (ec == http::error::body_limit) {
      status = 413, code = "body_too_large";
      message = "request body larger than " + std::to_string(state_->options.body_limit) + " bytes";
    } else if (ec.category() != http::make_error_code(http::error::bad_target).category()) {
      return close();  // a socket error: nobody to answer
    }
    Reply reply = error_reply(status, code, message, kHttp11);
    reply.response.keep_alive(false);
    return send(std::move(reply));
  }
  handle(parser_->release());
}

void HttpSession::handle(Request&& request) {
  started_ = std::chrono::steady_clock::now();
  method_ = std::string(sv(request.method_string()));
  target_ = std::string(sv(request.target()).substr(0, kLogTarget));
  Reply reply;
  try {
    reply = handle_request(state_, request);
  } catch (...) {  // handle_request catches what it throws; this is for bad_alloc and the like
    reply = error_reply(500, "internal", "internal error", request.version());
    reply.response.keep_alive(false);
  }
  if (stopping_) reply.response.keep_alive(false);
  send(std::move(reply));
}

void HttpSession::send(Reply reply) {
  reply_ = std::move(reply);
  bytes_ = 0;
  if (reply_.finish || reply_.stream) return run_on_cpu_pool();
  write_reply();
}

// The reply's heavy part runs on the CPU pool; nothing else touches reply_ meanwhile, since the
// session reads no further request until this one is answered.
void HttpSession::run_on_cpu_pool() {
  net::post(state_->cpu, [self = shared_from_this()] {
    Reply& r = self->reply_;
    try {
      self->more_chunks_ = prepare_reply(r, self->chunk_);
    } catch (...) {
      self->log_failure("failed");
      r = error_reply(500, "internal", "internal error", r.response.version(), r.endpoint);
      r.response.keep_alive(false);
    }
    net::post(self->stream_.get_executor(), [self] { self->write_reply(); });
  });
}

void HttpSession::write_reply() {
  finalize(reply_);
  stream_.expires_after(state_->options.write_timeout);
  auto on_written = beast::bind_front_handler(&HttpSession::on_written, shared_from_this());
  if (reply_.head_only || reply_.stream) {
    serializer_.emplace(reply_.response);
    return http::async_write_header(stream_, *serializer_, std::move(on_written));
  }
  http::async_write(stream_, reply_.response, std::move(on_written));
}

void HttpSession::on_written(beast::error_code ec, size_t n) {
  bytes_ += n;
  if (ec) return finish(false);
  if (reply_.stream && !reply_.head_only) return write_next_chunk();
  finish(reply_.response.keep_alive());
}

void HttpSession::write_next_chunk() {
  if (!more_chunks_) chunk_ = last_chunk(*reply_.stream);
  stream_.expires_after(state_->options.write_timeout);
  net::async_write(stream_, net::buffer(chunk_),
                   beast::bind_front_handler(&HttpSession::on_chunk_written, shared_from_this()));
}

void HttpSession::on_chunk_written(beast::error_code ec, size_t n) {
  bytes_ += n;
  if (ec) return finish(false);  // the client left mid-stream: stop cutting patches
  if (!more_chunks_) return finish(reply_.response.keep_alive());
  build_next_chunk();
}

void HttpSession::build_next_chunk() {
  net::post(state_->cpu, [self = shared_from_this()] {
    try {
      self->more_chunks_ = next_chunk(*self->reply_.stream, self->chunk_);
    } catch (...) {
      self->log_failure("stream failed");
      self->chunk_failed_ = true;
    }
    net::post(self->stream_.get_executor(), [self] {
      // A stream that fails half-way cannot change its status: end it without the final
      // chunk, so the client sees it is incomplete.
      if (self->chunk_failed_) return self->finish(false);
      self->write_next_chunk();
    });
  });
}

// Called inside a catch block: logs the exception in flight.
void HttpSession::log_failure(const char* what) {
  if (!state_->log) return;
  try {
    throw;
  } catch (const std::exception& e) {
    state_->log->error("{} {}: {}: {}", method_, target_, what, e.what());
  } catch (...) {
    state_->log->error("{} {}: {}", method_, target_, what);
  }
}

void HttpSession::finish(bool keep_alive) {
  const auto micros = std::chrono::duration_cast<std::chrono::microseconds>(
      std::chrono::steady_clock::now() - started_);
  const unsigned status = reply_.response.result_int();
  state_->metrics.record(reply_.endpoint, status, bytes_, micros);
  if (state_->log) {
    state_->log->info("{} {} {} {}B {}us", method_, target_, status, bytes_, micros.count());
  }
  reply_ = Reply{};
  serializer_.reset();
  chunk_.clear();
  chunk_.shrink_to_fit();
  if (!keep_alive || chunk_failed_) return close();
  do_read();
}

// Half-close, then read and drop what the client still sends (bounded), so that closing with
// unread bytes does not reset the connection before the client has read our last answer.
void HttpSession::close() {
  if (closed_) return;
  closed_ = true;
  beast::error_code ec;
  stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  if (ec) return;
  stream_.expires_after(kDrainTimeout);
  stream_.async_read_some(net::buffer(drain_),
                          beast::bind_front_handler(&HttpSession::on_drained, shared_from_this()));
}

void HttpSession::on_drained(beast::error_code ec, size_t n) {
  drained_ += n;
  if (ec || drained_ > kMaxDrain) {
    stream_.close();
    return;
  }
  stream_.async_read_some(net::buffer(drain_),
                          beast::bind_front_handler(&HttpSession::on_drained, shared_from_this()));
}

}  // namespace spherelet::server
