// Fuzzes the server's request handling without sockets: the input is the byte stream a client
// sends on one connection. It is parsed as HttpSession parses it (Beast's request parser with the
// server's header and body limits, one fresh parser per pipelined request), each request goes
// through handle_request, and each reply's deferred work (a file read, gzip, a region stream's
// chunks) runs through the session's own CPU steps (reply_work.h), in place of the CPU pool.
// Invariants: no crash, no 500 (a 500 is a bug: docs/http.md), every error is JSON, no chunk of a
// stream is empty (it would end the body early), and no file outside the web folder is served.

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "beast.h"
#include "reply_work.h"
#include "router.h"
#include "shared_state.h"
#include "spherelet/core/sphere.h"
#include "spherelet/server/gzip.h"
#include "spherelet/service/forest_service.h"
#include "spherelet/store/forest_builder.h"

namespace s = spherelet::server;
namespace fs = std::filesystem;

namespace {

constexpr std::string_view kSecret = "SECRET-OUTSIDE-THE-WEB-FOLDER";
constexpr int kMaxRequests = 16;  // per input: pipelining beyond that adds nothing
constexpr int kMaxChunks = 64;

void check(bool ok) {
  if (!ok) std::abort();
}

void write(const fs::path& p, std::string_view text) {
  std::ofstream(p, std::ios::binary) << text;
}

// A folder with a tiny forest (icosahedron level 4, a smooth synthetic function: what is fuzzed
// is the request handling, not the data) and a web folder with a file outside it that a path
// traversal would reach.
struct World {
  World() {
    char pattern[] = "/tmp/spherelet-fuzz-XXXXXX";
    if (mkdtemp(pattern) == nullptr) std::abort();
    dir = pattern;
    fs::create_directories(dir / "web" / "js");
    write(dir / "web" / "index.html", "<!doctype html><p>spherelet</p>\n");
    write(dir / "web" / "js" / "app.js", std::string(3000, 'x'));
    write(dir / "secret.txt", kSecret);
    fs::create_symlink(dir / "secret.txt", dir / "web" / "link.txt");
    fs::create_directory_symlink(dir, dir / "web" / "up");

    spherelet::BuildOptions o;
    o.level = 4;
    o.band = 2;
    o.quantum = 0.5;
    o.source = "fuzz";
    const spherelet::SphereFunction f = [](const spherelet::Vec3& p) {
      return 1000 * p.z + 300 * p.x * p.y;
    };
    const auto built = spherelet::build_forest(o, f);
    std::string error;
    const std::string path = (dir / "fuzz.forest").string();
    if (!spherelet::write_forest(path, built.header, built.patches, &error)) std::abort();
    std::shared_ptr<const spherelet::ForestService> service =
        spherelet::ForestService::open(path, &error);
    if (!service) std::abort();
    options.quiet = true;
    options.web_root = (dir / "web").string();
    // One forest, "earth", held without a path (never reloaded); the fuzzer reaches it under
    // the bare routes and /v1/forests/earth[@version]/ alike.
    std::vector<s::ForestSource> forests(1);
    forests.front().service = std::move(service);
    state = std::make_shared<s::SharedState>(std::move(forests), options, pool.get_executor());
  }
  ~World() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  fs::path dir;
  s::ServerOptions options;
  s::net::thread_pool pool{1};  // never used: the fuzzer runs deferred work itself
  std::shared_ptr<s::SharedState> state;
};

World& world() {
  static World w;
  return w;
}

// What the session does with a reply: the CPU work, then the header and body as written (a
// stream's body as its chunks are framed on the wire, cut after kMaxChunks).
void run_reply(s::Reply& reply) {
  std::string body;
  try {
    std::string chunk;
    bool more = s::prepare_reply(reply, chunk);
    int chunks = 0;
    while (more) {
      check(!chunk.starts_with("0\r\n"));  // a piece of size 0 is the last chunk's framing
      body += chunk;
      if (++chunks == kMaxChunks) break;
      more = s::next_chunk(*reply.stream, chunk);
    }
    if (reply.stream && !more) body += s::last_chunk(*reply.stream);
  } catch (...) {
    std::abort();  // the session would answer 500 or cut the stream: a bug either way
  }
  s::finalize(reply);
  const unsigned status = reply.response.result_int();
  check(status >= 200 && status != 500);
  if (status >= 400) {
    check(reply.response[s::http::field::content_type] == "application/json");
    check(reply.response.body().starts_with("{\"error\":{\"code\":\""));
  }
  std::ostringstream head;
  head << reply.response.base();
  body += reply.response.body();
  // A file served is one of the web folder's (error messages quote the input, and the fuzzer
  // learns the secret's bytes from this very check, so only file bodies are compared).
  if (reply.endpoint == s::Endpoint::kStatic && status == 200 && !reply.head_only) {
    std::string plain = body;
    if (reply.response[s::http::field::content_encoding] == "gzip") {
      check(s::gzip_decompress(body, plain));
    }
    check(plain.find(kSecret) == std::string::npos);
  }
}

// One request from the front of `rest`, as HttpSession::on_read would get it; false once the
// connection would be closed.
bool one_request(std::string_view& rest) {
  World& w = world();
  s::http::request_parser<s::http::string_body> parser;
  parser.header_limit(static_cast<std::uint32_t>(w.options.header_limit));
  parser.body_limit(w.options.body_limit);
  parser.eager(true);
  s::beast::error_code ec;
  while (!parser.is_done()) {
    const size_t used = parser.put(s::net::buffer(rest.data(), rest.size()), ec);
    rest.remove_prefix(used);
    if (ec == s::http::error::need_more || (!ec && used == 0)) {
      if (used > 0 && !rest.empty()) continue;
      ec = {};
      parser.put_eof(ec);  // the client stops sending: a truncated request
      if (!ec && parser.is_done()) break;
      return false;
    }
    if (ec) {
      // The session answers one error (400, 413 or 431) and closes.
      s::Reply reply = s::error_reply(400, "bad_request", "malformed: " + ec.message(), s::kHttp11);
      run_reply(reply);
      return false;
    }
  }
  s::Request request = parser.release();
  s::Reply reply = s::handle_request(w.state, request);
  run_reply(reply);
  return reply.response.keep_alive();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  world();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  for (int i = 0; i < kMaxRequests && !rest.empty(); ++i) {
    if (!one_request(rest)) break;
  }
  return 0;
}
