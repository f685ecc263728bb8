#pragma once

// The web client's files, served from one folder (`spherelet serve --web DIR`) with no way out of
// it: URL paths are percent-decoded once, any "." or ".." segment, backslash or NUL is refused,
// and the file finally opened must, after every symbolic link is resolved, still lie inside the
// folder (so a link pointing out of it is not followed).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace spherelet::server {

class StaticFiles {
 public:
  // REQUIRES: root names an existing directory (throws std::runtime_error otherwise).
  explicit StaticFiles(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return root_; }

  struct File {
    std::filesystem::path path;  // canonical, inside root()
    uint64_t size = 0;
    std::string etag;  // from size and modification time, quoted
    std::string_view content_type;
  };
  // The file that `url_path` (the path part of a request target, still percent-encoded) names;
  // a directory names its index.html. Nullopt when there is none inside the root. Throws
  // ApiError 400 bad_path for traversal attempts and malformed escapes.
  std::optional<File> resolve(std::string_view url_path) const;

 private:
  std::filesystem::path root_;  // canonical
};

// The Content-Type for a file name, by extension (text types with charset=utf-8).
std::string_view content_type_for(std::string_view file_name);

}  // namespace spherelet::server
