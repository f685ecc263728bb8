#pragma once

// A reply's CPU work: the steps HttpSession runs on the CPU pool, in these functions so that the
// router's fuzz target (fuzz/http_router_fuzz.cpp) runs the same steps rather than a copy. The
// first step, before the header is sent, runs the reply's `finish` and its stream's prepare() and
// first chunk; after each chunk is written, the next step makes the next one. A stream's chunks
// are framed for HTTP/1.1's chunked transfer coding (RFC 9112 7.1).

#include <string>
#include <string_view>

#include "router.h"

namespace spherelet::server {

// The first step: runs `finish` (once: it is cleared), then for a stream prepare() and the first
// chunk into `chunk`. True when a chunk was made; false when there is no stream or its body is
// empty (then only last_chunk follows). Throws what they throw: nothing has been sent yet, so the
// session answers 500 instead.
bool prepare_reply(Reply& reply, std::string& chunk);

// A later step: the stream's next piece, framed, in `chunk`; false when there is none (then
// last_chunk follows). Throws what next() throws: the session then ends the stream unfinished.
bool next_chunk(ChunkSource& stream, std::string& chunk);

// The last chunk: size 0, the stream's trailer fields, the empty line.
std::string last_chunk(const ChunkSource& stream);

// One chunk: the size of `data` in hex, CRLF, the data, CRLF.
std::string frame_chunk(std::string_view data);

}  // namespace spherelet::server
