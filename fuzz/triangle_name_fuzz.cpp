// Fuzzes TriangleId::parse, the strict parser of patch names in URLs (docs/design.md,
// "Triangle names"): it must never crash or throw, and whatever it accepts must be a valid id whose
// text form is exactly the input (names are canonical, so caches and ETags cannot be split).

#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "spherelet/core/triangle_id.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::string why;
  const auto id = spherelet::TriangleId::parse(text, &why);
  if (!id) {
    if (why.empty()) std::abort();  // every refusal says why
    return 0;
  }
  if (!id->valid() || id->to_string() != text) std::abort();
  if (id->level() > spherelet::TriangleId::kMaxLevel) std::abort();
  // The id's own arithmetic stays total on whatever parsed.
  if (id->level() > 0 && !id->parent().contains(*id)) std::abort();
  if (spherelet::TriangleId::from_index(id->level(), id->index()) != *id) std::abort();
  return 0;
}
