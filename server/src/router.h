#pragma once

// The router: one request in, one Reply out, never an exception (docs/http.md). Validation
// throws ApiError, which becomes the JSON error body here; anything else becomes a 500.
// Cheap answers (a cached patch, info, an error) are complete when handle() returns, on the
// connection's strand; heavy ones carry work for the CPU pool: `finish` (e.g. gzip of a big
// body) or a `stream` (the region's chunks).

#include <functional>
#include <memory>
#include <string>

#include "beast.h"
#include "shared_state.h"
#include "spherelet/server/metrics.h"

namespace spherelet::server {

// A response body made piece by piece on the CPU pool and sent as HTTP/1.1 chunks.
class ChunkSource {
 public:
  virtual ~ChunkSource() = default;
  // Before the header is sent: may add header fields (e.g. the patch count). May throw: the
  // session then answers 500 instead, since nothing has been sent yet.
  virtual void prepare(Response& head) = 0;
  // The next non-empty piece of the body, or false when there is none. If it throws, the
  // connection is closed without the final chunk, so the client sees a truncated stream.
  virtual bool next(std::string& chunk) = 0;
  // Trailer fields (RFC 9112 7.1.2), "Name: value\r\n" each, once next() has returned false;
  // announced in the header's Trailer field by prepare(). None by default.
  virtual std::string trailer() const { return {}; }
};

struct Reply {
  Response response;
  Endpoint endpoint = Endpoint::kOther;
  bool head_only = false;               // HEAD: the header alone (with GET's Content-Length)
  std::function<void(Reply&)> finish;   // run on the CPU pool before anything is sent
  std::shared_ptr<ChunkSource> stream;  // a chunked body, produced on the CPU pool
};

// Handles one request. `request` is read fully. Thread-safe (state is shared, immutable or
// atomic). The reply's keep-alive follows the request unless the server is stopping.
Reply handle_request(const std::shared_ptr<SharedState>& state, const Request& request);

// A complete JSON error reply; used by the session for requests it could not read.
Reply error_reply(unsigned status, std::string_view code, std::string_view message,
                  unsigned version, Endpoint endpoint = Endpoint::kOther);

// Sets the Content-Length (unless chunked) and the fields every response carries (Server,
// CORS). Call once the body is final.
void finalize(Reply& reply);

}  // namespace spherelet::server
