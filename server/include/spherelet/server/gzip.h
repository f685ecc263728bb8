#pragma once

// gzip (RFC 1952) through zlib: whole bodies, and a stream for chunked responses in which every
// piece is flushed (Z_SYNC_FLUSH) so that a client can inflate each chunk as it arrives.

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

namespace spherelet::server {

// Whether an Accept-Encoding header value admits gzip: a "gzip" (or "x-gzip", or "*") token
// whose q-value is not 0. Tokens are case-insensitive; a malformed q counts as 1.
bool accepts_gzip(std::string_view accept_encoding);

// The gzip form of `data`. Throws std::runtime_error only if zlib itself fails (out of memory).
std::string gzip_compress(std::string_view data, int level = 6);

// Inflates one whole gzip stream into `out`. False on a malformed or truncated stream, on bytes
// after its end, or once the output would exceed max_size (a bound for untrusted input).
bool gzip_decompress(std::string_view gz, std::string& out, size_t max_size = size_t{1} << 30);

class GzipStream {
 public:
  explicit GzipStream(int level = 6);
  ~GzipStream();
  GzipStream(const GzipStream&) = delete;
  GzipStream& operator=(const GzipStream&) = delete;

  // The compressed bytes for `data`, flushed so that they inflate on their own.
  std::string write(std::string_view data);
  // The end of the stream (the gzip trailer). Nothing may be written after it.
  std::string finish();

 private:
  std::string run(std::string_view data, int flush);
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace spherelet::server
