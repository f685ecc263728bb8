#pragma once

// What the server tests share: a forest built once per test binary from Debian's etopo60 (the
// real earth at 1 degree, icosahedron level 6, lifted Butterfly, patches of two levels), a real
// server on an ephemeral loopback port, and a small synchronous Beast client with a timeout on
// every operation so that a broken server fails a test instead of hanging it.

// Boost 1.74's asio needs <utility> first (server/src/beast.h says why).
// clang-format off
#include <utility>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
// clang-format on
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "etopo60_forest.h"
#include "gdal_grid.h"
#include "spherelet/ingest/raster.h"
#include "spherelet/ingest/raster_sampler.h"
#include "spherelet/ingest/raster_samples.h"
#include "spherelet/server/server.h"
#include "spherelet/service/forest_service.h"
#include "spherelet/store/forest_builder.h"

namespace spherelet::server::testing {

namespace beast = boost::beast;
namespace http = boost::beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

inline constexpr const char* kEtopo60 = "NETCDF:\"/usr/share/ferret-vis/data/etopo60.cdf\":ROSE";
inline constexpr int kLevel = 7;
inline constexpr unsigned kHttp11 = 11;  // HTTP/1.1 in Beast's numbering (10 * major + minor)

// A folder under /tmp, removed at exit.
class TempDir {
 public:
  TempDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "spherelet-server-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// etopo60 built with `o` (its source and the samples its bounds hold against filled in here),
// written to dir/name and opened (etopo60_forest.h; the file goes once mapped).
inline std::shared_ptr<const ForestService> build_etopo60(BuildOptions o, const TempDir& dir,
                                                          const std::string& name) {
  return open_etopo60_forest(o, dir.path() / name);
}

// The test forest, served: built and opened at the first call, shared by every test of the binary.
inline const std::shared_ptr<const ForestService>& test_service() {
  static TempDir dir;
  static const std::shared_ptr<const ForestService> service = [] {
    BuildOptions o;
    o.level = kLevel;
    o.band = 2;
    o.quantum = 0.5;
    return build_etopo60(o, dir, "etopo60.forest");
  }();
  return service;
}

// A forest refined below its base level (format version 4): etopo60 at level 5, patches of two
// levels, refined to 20 m down to level 12 in deep patches of two levels.
inline const std::shared_ptr<const ForestService>& deep_test_service() {
  static TempDir dir;
  static const std::shared_ptr<const ForestService> service = [] {
    BuildOptions o;
    o.level = 5;
    o.band = 2;
    o.tolerance = 20;
    o.max_level = 12;
    o.deep_band = 2;
    return build_etopo60(o, dir, "etopo60-deep.forest");
  }();
  return service;
}

// etopo60 as GDAL itself reads it (gdal_grid.h): the reference the answers are checked against.
inline const testing_gdal::Grid& etopo60_source() {
  static const testing_gdal::Grid g = testing_gdal::read_with_gdal(kEtopo60);
  return g;
}

// Quiet, ephemeral-port options for tests: no signal handling, short grace.
inline ServerOptions test_options() {
  ServerOptions o;
  o.port = 0;
  o.quiet = true;
  o.handle_signals = false;
  o.io_threads = 2;
  o.cpu_threads = 2;
  o.shutdown_grace = std::chrono::milliseconds(3000);
  return o;
}

// A started server, stopped and joined when it goes.
class RunningServer {
 public:
  explicit RunningServer(ServerOptions options = test_options(),
                         std::shared_ptr<const ForestService> service = test_service())
      : server_(std::make_unique<Server>(std::move(service), options)) {
    server_->start();
  }
  ~RunningServer() {
    server_->stop();
    server_->wait();
  }
  Server& server() { return *server_; }
  uint16_t port() const { return server_->port(); }

 private:
  std::unique_ptr<Server> server_;
};

// The deep forest (deep_test_service) served with test_options(), shared by the test binary.
inline RunningServer& deep_server() {
  static RunningServer s(test_options(), deep_test_service());
  return s;
}

struct Reply {
  unsigned status = 0;
  std::map<std::string, std::string> headers;  // names in lower case
  std::string body;
  size_t chunks = 0;  // chunks of a chunked body
  bool keep_alive = false;

  std::string header(const std::string& name) const {
    const auto it = headers.find(name);
    return it == headers.end() ? std::string() : it->second;
  }
  bool has(const std::string& name) const { return headers.count(name) != 0; }
};

// One keep-alive connection to the server, synchronous, every operation with a 10 s deadline.
class Client {
 public:
  explicit Client(uint16_t port) : stream_(ioc_) {
    stream_.expires_after(std::chrono::seconds(10));
    stream_.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  }

  Reply get(const std::string& target, const std::map<std::string, std::string>& headers = {}) {
    return request(http::verb::get, target, headers);
  }
  Reply post(const std::string& target, const std::string& body,
             const std::map<std::string, std::string>& headers = {}) {
    http::request<http::string_body> req{http::verb::post, target, kHttp11};
    req.set(http::field::host, "127.0.0.1");
    req.set(http::field::content_type, "application/json");
    for (const auto& [k, v] : headers) req.set(k, v);
    req.body() = body;
    req.prepare_payload();
    stream_.expires_after(std::chrono::seconds(10));
    http::write(stream_, req);
    return read();
  }
  Reply request(http::verb method, const std::string& target,
                const std::map<std::string, std::string>& headers = {}) {
    send(method, target, headers);
    return read(method == http::verb::head);
  }
  void send(http::verb method, const std::string& target,
            const std::map<std::string, std::string>& headers = {}) {
    http::request<http::string_body> req{method, target, kHttp11};
    req.set(http::field::host, "127.0.0.1");
    for (const auto& [k, v] : headers) req.set(k, v);
    stream_.expires_after(std::chrono::seconds(10));
    http::write(stream_, req);
  }
  void send_raw(const std::string& bytes) {
    stream_.expires_after(std::chrono::seconds(10));
    net::write(stream_, net::buffer(bytes));
  }
  Reply read(bool head = false) {
    http::response_parser<http::string_body> parser;
    parser.body_limit(1u << 30);
    parser.skip(head);
    Reply reply;
    auto on_chunk = [&reply](std::uint64_t, beast::string_view, beast::error_code&) {
      ++reply.chunks;
    };
    parser.on_chunk_header(on_chunk);
    stream_.expires_after(std::chrono::seconds(10));
    http::read(stream_, buffer_, parser);
    const auto& res = parser.get();
    reply.status = res.result_int();
    for (const auto& field : res) {
      std::string name(field.name_string());
      for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      reply.headers[name] = std::string(field.value());
    }
    reply.body = res.body();
    reply.keep_alive = res.keep_alive();
    // The final zero-size chunk is counted too.
    if (reply.chunks > 0) --reply.chunks;
    return reply;
  }
  // True once the server has closed the connection (end of stream or reset) within 10 s.
  bool closed_by_server() {
    stream_.expires_after(std::chrono::seconds(10));
    char byte;
    beast::error_code ec;
    stream_.read_some(net::buffer(&byte, 1), ec);
    return ec == net::error::eof || ec == net::error::connection_reset;
  }
  beast::tcp_stream& stream() { return stream_; }
  beast::flat_buffer& buffer() { return buffer_; }

 private:
  net::io_context ioc_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
};

// A JSON error reply (docs/http.md, "Errors"): the status, and the body's code and message.
inline void expect_json_error(const Reply& r, unsigned status, const std::string& code) {
  EXPECT_EQ(r.status, status);
  EXPECT_EQ(r.header("content-type"), "application/json");
  const nlohmann::json body = nlohmann::json::parse(r.body, nullptr, false);
  ASSERT_TRUE(body.is_object()) << r.body;
  EXPECT_EQ(body["error"]["code"], code) << r.body;
  EXPECT_TRUE(body["error"]["message"].is_string());
  EXPECT_FALSE(body["error"]["message"].get<std::string>().empty());
}

}  // namespace spherelet::server::testing
