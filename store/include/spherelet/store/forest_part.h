#pragma once

// A part of a split build (docs/design.md, "Split builds"; docs/format.md, "Part files"): what
// `spherelet build --part K/N` writes and `spherelet merge` joins. It holds the pieces of share K
// refined alone (source_refinement.h), and the identity of the build they belong to, so that
// parts of another build, or of the same build over another raster, are refused.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "spherelet/core/source_refinement.h"

namespace spherelet {

struct ForestPart {
  static constexpr uint32_t kVersion = 1;
  // The build it is a part of: its options and its raster's digest, as the command wrote them
  // (JSON); equal for every part of one build.
  std::string build;
  uint32_t part = 0, parts = 0;      // K of N, 1 <= K <= N
  uint32_t piece_count = 0;          // the pieces of the whole build
  std::vector<RefinedPiece> pieces;  // its share's, rising (SourceRefinement::refine_part)
};

// Writes the part whole or not at all (atomic_file.h); false with the reason in *error.
bool write_part(const std::string& path, const ForestPart& part, std::string* error);
// The part in `path`, checked: its magic, version and checksum, 1 <= K <= N <= the pieces, its
// pieces rising and in range, its faces valid ids (that the parts hold every piece once is the
// join's to check); nullopt with the reason in *error (naming the file).
std::optional<ForestPart> read_part(const std::string& path, std::string* error);

}  // namespace spherelet
