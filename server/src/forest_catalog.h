#pragma once

// The forests one server holds (docs/http.md, "Forests"): each under its name, at its version (the
// file's digest). A request takes one snapshot of its forest when it is routed and keeps it to its
// last byte, so a reload (Server::reload: SIGHUP or the file watch) never mixes two versions in
// one answer; the old version's mapping goes with the last request that holds it.

#include <sys/stat.h>

#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "spherelet/server/patch_cache.h"
#include "spherelet/server/server.h"
#include "spherelet/service/forest_service.h"

namespace spherelet::server {

// What identifies a file's contents without reading it: replacing a forest by rename (as
// `spherelet build` writes) changes the inode; writing over it changes the size or the time.
struct FileStamp {
  dev_t device = 0;
  ino_t inode = 0;
  off_t size = 0;
  timespec modified{};
  bool operator==(const FileStamp& o) const;
};
// The stamp of `path` now; nullopt if it cannot be read.
std::optional<FileStamp> stamp_of(const std::string& path);

// One version of one forest, as served: immutable once made, but for its caches.
struct ServedForest {
  ServedForest(std::string name, std::string path, std::shared_ptr<const ForestService> service,
               std::optional<FileStamp> stamp, const ServerOptions& options);

  std::string name, path;
  std::shared_ptr<const ForestService> service;
  std::optional<FileStamp> stamp;  // of the file when it was opened
  std::string digest;              // the version: ForestService::digest()
  std::string base;                // its versioned routes: "/v1/forests/{name}@{digest}"
  std::string info_json, info_proto;
  mutable PatchCache cache;  // protobuf patch bodies by PatchCache::key
  mutable PatchCache tiles;  // /v1/tiles' PNGs by tile_key (tile_service.cpp)
};

// Whether `name` can name a forest in a URL: 1 to 64 of [A-Za-z0-9._-], the first a letter or
// digit.
bool valid_forest_name(std::string_view name);

class ForestCatalog {
 public:
  // The first source is the default forest (the bare /v1/ routes). Opens those given without a
  // service. Throws std::runtime_error with one sentence for a bad or repeated name or a file
  // that does not open. REQUIRES: !sources.empty().
  ForestCatalog(std::vector<ForestSource> sources, const ServerOptions& options);

  std::shared_ptr<const ServedForest> default_forest() const;
  // The forest called `name`, or null.
  std::shared_ptr<const ServedForest> find(std::string_view name) const;
  // Every forest, the default first.
  std::vector<std::shared_ptr<const ServedForest>> all() const;

  // Reopens each forest whose file's stamp changed since it was opened (or since a failed
  // attempt at that stamp): a file that does not open keeps the version being served. Returns
  // one line per forest it looked at anew ("earth: now 1a2b... (was 3c4d...)", or why not).
  // Thread-safe; reloads one at a time.
  std::vector<std::string> reload();

 private:
  ServerOptions options_;
  mutable std::mutex mutex_;  // guards forests_ and failed_
  std::vector<std::shared_ptr<const ServedForest>> forests_;
  std::vector<std::optional<FileStamp>> failed_;  // per forest: the stamp that last failed
  std::mutex reload_mutex_;
};

}  // namespace spherelet::server
