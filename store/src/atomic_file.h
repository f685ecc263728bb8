#pragma once

// Writing a file whole or not at all: a locked temporary beside it, fsync, rename, then the
// folder's fsync (docs/reliability.md). A reader sees the old file or the new one, never a part;
// a writer killed midway leaves a temporary that the next writer of the same name removes.

#include <cstdint>
#include <span>
#include <string>

namespace spherelet {

// Writes `chunks`, in order, as the file `path`. On failure returns false with the reason in
// *error (when given) and leaves any file already at `path` as it was.
bool write_atomically(const std::string& path, std::span<const std::span<const uint8_t>> chunks,
                      std::string* error);

}  // namespace spherelet
