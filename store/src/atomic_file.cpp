#include "atomic_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace spherelet {
namespace {

// Writes all of `bytes` or fails.
bool write_all(int fd, std::span<const uint8_t> bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

// `name` is one of write_atomically's temporaries for the forest whose temporaries start `prefix`
// (".NAME."): mkstemp's six letters and digits after it.
bool is_temporary_of(const std::string& name, const std::string& prefix) {
  if (name.size() != prefix.size() + 6 || name.compare(0, prefix.size(), prefix) != 0) return false;
  return std::all_of(name.begin() + static_cast<std::ptrdiff_t>(prefix.size()), name.end(),
                     [](unsigned char c) { return std::isalnum(c) != 0; });
}

// A writer killed before its rename leaves its temporary beside the forest (docs/reliability.md,
// kill9-build.sh). Every writer holds an exclusive flock on its temporary from before its first
// byte until the rename, and the kernel drops the lock when the writer dies; so a temporary of
// this forest's pattern that can be locked and is not empty has no living writer, and is removed.
// An empty one may be a writer between mkstemp and flock, so it stays (a kill in that instant
// leaves an empty file). The inode check skips a name renamed or replaced since it was opened.
void remove_dead_writers_temporaries(const std::filesystem::path& dir, const std::string& prefix) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!is_temporary_of(name, prefix)) continue;
    const int fd = ::open(entry.path().c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
    if (fd < 0) continue;
    struct stat held = {};
    struct stat named = {};
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0 && ::fstat(fd, &held) == 0 && S_ISREG(held.st_mode) &&
        held.st_size > 0 && ::lstat(entry.path().c_str(), &named) == 0 &&
        named.st_ino == held.st_ino && named.st_dev == held.st_dev) {
      ::unlink(entry.path().c_str());
    }
    ::close(fd);
  }
}

bool fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

}  // namespace

bool write_atomically(const std::string& path, std::span<const std::span<const uint8_t>> chunks,
                      std::string* error) {
  const std::filesystem::path final_path(path);
  const std::filesystem::path dir =
      final_path.has_parent_path() ? final_path.parent_path() : std::filesystem::path(".");
  const std::string prefix = "." + final_path.filename().string() + ".";
  remove_dead_writers_temporaries(dir, prefix);
  std::string tmp = (dir / (prefix + "XXXXXX")).string();
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0)
    return fail(error,
                "cannot create a temporary file in " + dir.string() + ": " + std::strerror(errno));
  // Held until close (after the rename): it tells a later writer this temporary is alive. Where
  // flock is not supported, no later writer can lock it either, so nothing is removed.
  ::flock(fd, LOCK_EX);
  ::fchmod(fd, 0644);
  bool ok = true;
  for (const auto& bytes : chunks) ok = ok && write_all(fd, bytes);
  ok = ok && ::fsync(fd) == 0 && ::rename(tmp.c_str(), path.c_str()) == 0;
  const int saved = errno;
  // Renamed (or removed) before the close, so the temporary is locked for as long as it has its
  // name. fsync has already reported any write error, so close has none left to report.
  if (!ok) ::unlink(tmp.c_str());
  ::close(fd);
  if (!ok) return fail(error, "cannot write " + path + ": " + std::strerror(saved));
  // The rename itself is durable only once the folder is.
  if (const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY); dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return true;
}

}  // namespace spherelet
