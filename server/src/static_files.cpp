#include "spherelet/server/static_files.h"

#include <cctype>
#include <stdexcept>
#include <system_error>

#include "spherelet/server/api_error.h"
#include "spherelet/server/query.h"

namespace spherelet::server {
namespace fs = std::filesystem;
namespace {

// True when `path` is `root` or lies below it, component by component (a string prefix test
// would take /srv/web-private for inside /srv/web).
bool inside(const fs::path& root, const fs::path& path) {
  auto r = root.begin(), p = path.begin();
  for (; r != root.end(); ++r, ++p) {
    if (p == path.end() || *r != *p) return false;
  }
  return true;
}

// The decoded path relative to the root, refusing anything that could climb or alias. It is
// rebuilt from its non-empty segments, so "//etc/passwd" cannot become an absolute path.
fs::path safe_relative(std::string_view url_path) {
  auto decoded = percent_decode(url_path);
  if (!decoded) throw bad_request("bad_path", "malformed percent-escape in the path");
  const std::string& s = *decoded;
  if (s.empty() || s.front() != '/') throw bad_request("bad_path", "the path must start with '/'");
  if (s.find('\\') != std::string::npos) {
    throw bad_request("bad_path", "backslashes are not allowed in paths");
  }
  fs::path relative;
  size_t start = 1;
  while (start <= s.size()) {
    const size_t slash = std::min(s.find('/', start), s.size());
    const std::string_view segment = std::string_view(s).substr(start, slash - start);
    if (segment == "." || segment == "..") {
      throw bad_request("bad_path", "'.' and '..' are not allowed in paths");
    }
    if (!segment.empty()) relative /= fs::path(std::string(segment));
    start = slash + 1;
  }
  return relative;
}

}  // namespace

StaticFiles::StaticFiles(const fs::path& root) {
  std::error_code ec;
  root_ = fs::canonical(root, ec);
  if (ec || !fs::is_directory(root_, ec)) {
    throw std::runtime_error("web folder " + root.string() + " is not a readable directory");
  }
}

std::optional<StaticFiles::File> StaticFiles::resolve(std::string_view url_path) const {
  fs::path candidate = root_ / safe_relative(url_path);
  std::error_code ec;
  if (fs::is_directory(candidate, ec)) candidate /= "index.html";
  const fs::path real = fs::canonical(candidate, ec);
  if (ec || !inside(root_, real)) return std::nullopt;
  const auto status = fs::status(real, ec);
  if (ec || !fs::is_regular_file(status)) return std::nullopt;
  File file;
  file.size = fs::file_size(real, ec);
  if (ec) return std::nullopt;
  const auto mtime = fs::last_write_time(real, ec);
  if (ec) return std::nullopt;
  const auto ticks = static_cast<unsigned long long>(mtime.time_since_epoch().count());
  char etag[64];
  std::snprintf(etag, sizeof etag, "\"%llx-%llx\"", static_cast<unsigned long long>(file.size),
                ticks);
  file.etag = etag;
  file.content_type = content_type_for(real.filename().string());
  file.path = real;
  return file;
}

std::string_view content_type_for(std::string_view name) {
  const size_t dot = name.rfind('.');
  std::string ext = dot == std::string_view::npos ? "" : std::string(name.substr(dot + 1));
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  struct Type {
    std::string_view ext, type;
  };
  static constexpr Type kTypes[] = {
      {"html", "text/html; charset=utf-8"},
      {"htm", "text/html; charset=utf-8"},
      {"js", "text/javascript; charset=utf-8"},
      {"mjs", "text/javascript; charset=utf-8"},
      {"css", "text/css; charset=utf-8"},
      {"json", "application/json"},
      {"map", "application/json"},
      {"txt", "text/plain; charset=utf-8"},
      {"md", "text/markdown; charset=utf-8"},
      {"svg", "image/svg+xml"},
      {"png", "image/png"},
      {"jpg", "image/jpeg"},
      {"jpeg", "image/jpeg"},
      {"gif", "image/gif"},
      {"webp", "image/webp"},
      {"ico", "image/x-icon"},
      {"wasm", "application/wasm"},
      {"woff2", "font/woff2"},
      {"proto", "text/plain; charset=utf-8"},
  };
  for (const Type& t : kTypes) {
    if (t.ext == ext) return t.type;
  }
  return "application/octet-stream";
}

}  // namespace spherelet::server
