#include "forest_catalog.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>
#include <utility>

#include "spherelet/server/wire.h"

namespace spherelet::server {

bool FileStamp::operator==(const FileStamp& o) const {
  return device == o.device && inode == o.inode && size == o.size &&
         modified.tv_sec == o.modified.tv_sec && modified.tv_nsec == o.modified.tv_nsec;
}

std::optional<FileStamp> stamp_of(const std::string& path) {
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileStamp{st.st_dev, st.st_ino, st.st_size, st.st_mtim};
}

ServedForest::ServedForest(std::string name_in, std::string path_in,
                           std::shared_ptr<const ForestService> service_in,
                           std::optional<FileStamp> stamp_in, const ServerOptions& options)
    : name(std::move(name_in)),
      path(std::move(path_in)),
      service(std::move(service_in)),
      stamp(stamp_in),
      digest(service->digest()),
      base("/v1/forests/" + name + "@" + digest),
      cache(options.patch_cache_bytes),
      tiles(options.tile_cache_bytes) {
  spherelet::v1::Info info = make_info(service->header(), service->patch_levels(), digest,
                                       service->store().deep_patch_count());
  info.set_name(name);
  info.set_base(base);
  info_json = to_json(info);
  info_proto = info.SerializeAsString();
}

bool valid_forest_name(std::string_view name) {
  // The first character a letter or digit: "." and ".." would be dot segments in a URL.
  if (name.empty() || name.size() > 64 || !std::isalnum(static_cast<unsigned char>(name[0]))) {
    return false;
  }
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

namespace {

std::shared_ptr<const ForestService> open_forest(const std::string& name, const std::string& path) {
  std::string error;
  std::shared_ptr<const ForestService> service = ForestService::open(path, &error);
  if (!service) throw std::runtime_error("forest '" + name + "': " + error);
  service->prepare();
  return service;
}

}  // namespace

ForestCatalog::ForestCatalog(std::vector<ForestSource> sources, const ServerOptions& options)
    : options_(options) {
  if (sources.empty()) throw std::runtime_error("a server needs at least one forest");
  for (ForestSource& s : sources) {
    if (!valid_forest_name(s.name)) {
      throw std::runtime_error("bad forest name '" + s.name +
                               "': expected 1 to 64 letters, digits, '.', '_' or '-', the first a "
                               "letter or digit");
    }
    if (find(s.name)) throw std::runtime_error("two forests are called '" + s.name + "'");
    const std::optional<FileStamp> stamp = stamp_of(s.path);
    if (!s.service) s.service = open_forest(s.name, s.path);
    forests_.push_back(
        std::make_shared<const ServedForest>(s.name, s.path, s.service, stamp, options_));
    failed_.emplace_back();
  }
}

std::shared_ptr<const ServedForest> ForestCatalog::default_forest() const {
  std::lock_guard lock(mutex_);
  return forests_.front();
}

std::shared_ptr<const ServedForest> ForestCatalog::find(std::string_view name) const {
  std::lock_guard lock(mutex_);
  for (const auto& f : forests_) {
    if (f->name == name) return f;
  }
  return nullptr;
}

std::vector<std::shared_ptr<const ServedForest>> ForestCatalog::all() const {
  std::lock_guard lock(mutex_);
  return forests_;
}

std::vector<std::string> ForestCatalog::reload() {
  std::lock_guard one_at_a_time(reload_mutex_);
  std::vector<std::string> said;
  for (size_t i = 0; i < all().size(); ++i) {
    std::shared_ptr<const ServedForest> old;
    std::optional<FileStamp> failed;
    {
      std::lock_guard lock(mutex_);
      old = forests_[i];
      failed = failed_[i];
    }
    const std::optional<FileStamp> now = stamp_of(old->path);
    if (!now || now == old->stamp || now == failed) continue;
    try {
      auto made = std::make_shared<const ServedForest>(
          old->name, old->path, open_forest(old->name, old->path), now, options_);
      said.push_back(old->name + ": " + (made->digest == old->digest ? "still " : "now ") +
                     made->digest + " (was " + old->digest + ")");
      std::lock_guard lock(mutex_);
      forests_[i] = std::move(made);
      failed_[i].reset();
    } catch (const std::exception& e) {
      said.push_back(old->name + ": kept " + old->digest + ": " + e.what());
      std::lock_guard lock(mutex_);
      failed_[i] = now;
    }
  }
  return said;
}

}  // namespace spherelet::server
