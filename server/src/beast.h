#pragma once

// The Boost names the server's private files share (as in Beast's examples).

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility> (fixed in
// 1.75), and GCC 12's headers no longer bring it in by accident: <utility> must come first.
// clang-format off
#include <utility>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
// clang-format on
#include <string_view>

namespace spherelet::server {

namespace beast = boost::beast;
namespace http = boost::beast::http;
namespace net = boost::asio;
using tcp = boost::asio::ip::tcp;

// HTTP/1.1 in Beast's numbering of versions (10 * major + minor).
inline constexpr unsigned kHttp11 = 11;

using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

// Beast 1.74's string_view is boost::string_view, which does not convert to the standard one.
inline std::string_view sv(beast::string_view s) {
  return {s.data(), s.size()};
}
inline beast::string_view bsv(std::string_view s) {
  return {s.data(), s.size()};
}

}  // namespace spherelet::server
