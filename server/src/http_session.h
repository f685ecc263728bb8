#pragma once

// HttpSession: one client connection (Beast chat-multi's http_session), all of whose handlers
// run on the connection's strand. Requests are read one at a time, each with a fresh parser and
// its own limits, and answered in order, so pipelined requests simply wait in the read buffer.
// Timeouts: idle (no byte of a next request), header (a request begun but not finished), write
// (a client not reading). A reply's CPU work runs on the CPU pool and comes back to the strand.

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "beast.h"
#include "router.h"
#include "shared_state.h"

namespace spherelet::server {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  // `reject`: the server is at its connection limit; answer 503 and close.
  HttpSession(tcp::socket&& socket, std::shared_ptr<SharedState> state, bool reject);
  ~HttpSession();

  void run();
  // At a graceful stop: an idle connection closes now, a busy one after its current reply.
  void stop();
  net::any_io_executor executor() { return stream_.get_executor(); }

 private:
  void do_read();
  void on_first_bytes(beast::error_code ec, size_t n);
  void read_request();
  void on_read(beast::error_code ec, size_t n);
  void handle(Request&& request);
  void send(Reply reply);
  void run_on_cpu_pool();
  void write_reply();
  void on_written(beast::error_code ec, size_t n);
  void write_next_chunk();
  void on_chunk_written(beast::error_code ec, size_t n);
  void build_next_chunk();
  void log_failure(const char* what);
  void finish(bool keep_alive);
  void close();
  void on_drained(beast::error_code ec, size_t n);

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::shared_ptr<SharedState> state_;
  std::optional<http::request_parser<http::string_body>> parser_;
  bool reject_;

  // The request in flight.
  Reply reply_;
  std::optional<http::response_serializer<http::string_body>> serializer_;
  std::string chunk_;  // the framed chunk being written
  bool more_chunks_ = false;
  bool chunk_failed_ = false;
  std::chrono::steady_clock::time_point started_;
  uint64_t bytes_ = 0;
  std::string method_, target_;

  bool idle_ = false;      // waiting for the first byte of a request
  bool stopping_ = false;  // stop() was called
  bool closed_ = false;
  size_t drained_ = 0;
  static constexpr size_t kDrainBuffer = 4096;
  char drain_[kDrainBuffer];
};

}  // namespace spherelet::server
