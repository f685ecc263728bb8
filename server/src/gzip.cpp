#include "spherelet/server/gzip.h"

#include <zlib.h>

#include <cctype>
#include <charconv>
#include <stdexcept>

namespace spherelet::server {
namespace {

// windowBits 15 + 16 selects the gzip wrapper rather than zlib's own (RFC 1950).
constexpr int kGzipWindow = 15 + 16;
constexpr int kMemLevel = 8;             // zlib's default (deflateInit's)
constexpr size_t kInflateChunk = 16384;  // bytes inflated per call
constexpr size_t kDeflateSlack = 32;     // a margin beyond deflateBound

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

// The q-value of one "token;q=0.5" element (RFC 9110 12.4.2); 1 when absent or unreadable.
double q_value(std::string_view params) {
  while (!params.empty()) {
    const size_t semi = params.find(';');
    std::string_view p = trim(params.substr(0, semi));
    params = semi == std::string_view::npos ? std::string_view{} : params.substr(semi + 1);
    if (p.size() >= 2 && (p[0] == 'q' || p[0] == 'Q') && p[1] == '=') {
      p.remove_prefix(2);
      double q = 1;
      const auto [ptr, ec] = std::from_chars(p.data(), p.data() + p.size(), q);
      if (ec == std::errc() && ptr == p.data() + p.size()) return q;
      return 1;
    }
  }
  return 1;
}

}  // namespace

bool accepts_gzip(std::string_view accept_encoding) {
  bool star = false, gzip = false, gzip_listed = false;
  while (!accept_encoding.empty()) {
    const size_t comma = accept_encoding.find(',');
    const std::string_view element = accept_encoding.substr(0, comma);
    accept_encoding =
        comma == std::string_view::npos ? std::string_view{} : accept_encoding.substr(comma + 1);
    const size_t semi = element.find(';');
    const std::string_view token = trim(element.substr(0, semi));
    const double q = semi == std::string_view::npos ? 1 : q_value(element.substr(semi + 1));
    if (iequals(token, "gzip") || iequals(token, "x-gzip")) {
      gzip_listed = true;
      gzip = gzip || q > 0;
    } else if (token == "*") {
      star = q > 0;
    }
  }
  return gzip_listed ? gzip : star;
}

std::string gzip_compress(std::string_view data, int level) {
  GzipStream stream(level);
  std::string out = stream.write(data);
  out += stream.finish();
  return out;
}

bool gzip_decompress(std::string_view gz, std::string& out, size_t max_size) {
  out.clear();
  z_stream z{};
  if (inflateInit2(&z, kGzipWindow) != Z_OK) return false;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(gz.data()));
  z.avail_in = static_cast<uInt>(gz.size());
  int rc = Z_OK;
  char buffer[kInflateChunk];
  while (rc == Z_OK) {
    z.next_out = reinterpret_cast<Bytef*>(buffer);
    z.avail_out = sizeof buffer;
    rc = inflate(&z, Z_NO_FLUSH);
    out.append(buffer, sizeof buffer - z.avail_out);
    if (out.size() > max_size) rc = Z_BUF_ERROR;
    if (rc == Z_BUF_ERROR && z.avail_in == 0) break;  // truncated
  }
  const bool ok = rc == Z_STREAM_END && z.avail_in == 0;
  inflateEnd(&z);
  return ok;
}

struct GzipStream::State {
  z_stream z{};
  bool finished = false;
};

GzipStream::GzipStream(int level) : state_(std::make_unique<State>()) {
  if (deflateInit2(&state_->z, level, Z_DEFLATED, kGzipWindow, kMemLevel, Z_DEFAULT_STRATEGY) !=
      Z_OK) {
    throw std::runtime_error("zlib: deflateInit2 failed");
  }
}

GzipStream::~GzipStream() {
  deflateEnd(&state_->z);
}

std::string GzipStream::write(std::string_view data) {
  return run(data, Z_SYNC_FLUSH);
}

std::string GzipStream::finish() {
  std::string out = run({}, Z_FINISH);
  state_->finished = true;
  return out;
}

std::string GzipStream::run(std::string_view data, int flush) {
  if (state_->finished) throw std::logic_error("GzipStream: write after finish");
  z_stream& z = state_->z;
  std::string out;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  // deflateBound covers the whole input plus the flush marker and trailer.
  out.resize(deflateBound(&z, static_cast<uLong>(data.size())) + kDeflateSlack);
  size_t used = 0;
  for (;;) {
    z.next_out = reinterpret_cast<Bytef*>(out.data() + used);
    z.avail_out = static_cast<uInt>(out.size() - used);
    const int rc = deflate(&z, flush);
    used = out.size() - z.avail_out;
    if (rc == Z_STREAM_ERROR) throw std::runtime_error("zlib: deflate failed");
    const bool done = flush == Z_FINISH ? rc == Z_STREAM_END : z.avail_in == 0 && z.avail_out > 0;
    if (done) break;
    out.resize(out.size() * 2);
  }
  out.resize(used);
  return out;
}

}  // namespace spherelet::server
