#include "reply_work.h"

#include <cstdio>
#include <utility>

namespace spherelet::server {
namespace {

constexpr std::string_view kCrlf = "\r\n";

}  // namespace

bool prepare_reply(Reply& reply, std::string& chunk) {
  if (reply.finish) {
    auto finish = std::move(reply.finish);
    reply.finish = nullptr;
    finish(reply);
  }
  if (!reply.stream) return false;
  reply.stream->prepare(reply.response);
  return next_chunk(*reply.stream, chunk);
}

bool next_chunk(ChunkSource& stream, std::string& chunk) {
  if (!stream.next(chunk)) return false;
  chunk = frame_chunk(chunk);
  return true;
}

std::string last_chunk(const ChunkSource& stream) {
  return "0" + std::string(kCrlf) + stream.trailer() + std::string(kCrlf);
}

std::string frame_chunk(std::string_view data) {
  char size[24];  // a size_t in hex (at most 16 digits), CRLF and the NUL
  const int n = std::snprintf(size, sizeof size, "%zx\r\n", data.size());
  std::string out;
  out.reserve(static_cast<size_t>(n) + data.size() + kCrlf.size());
  out.append(size, static_cast<size_t>(n));
  out += data;
  out += kCrlf;
  return out;
}

}  // namespace spherelet::server
