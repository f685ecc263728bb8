#pragma once

// TriangleId names one spherical triangle of the geodesic forest at any level 0..29, in the style
// of S2 cell ids (docs/design.md, "Triangle names").
//
// Bit layout of the 64-bit value, most significant first:
//
//   | root (5 bits) | child at level 1 (2) | ... | child at level L (2) | 1 | 0 ... 0 |
//
// The single sentinel 1 bit below the last child marks the level: it sits at bit 58 - 2L, so
// level 0 (a root) is `root << 59 | 1 << 58` and level 29 uses all 64 bits. Children are numbered
// as in the paper: child c >= 1 keeps its parent's vertex c - 1, the central child is 0
// (base_shape.h). Within one level, ids ordered by value are the faces in quadtree order, and
// `index()` is the face's position in that order: root * 4^L + path.
//
// The value 0 is invalid (it has no sentinel); so is any root >= kMaxRoots. Which roots exist
// depends on the shape (4, 8, 20 or 4): that check belongs to the shape, see geodesic_forest.h.
//
// Text form (used in URLs): the root in two decimal digits, then, from level 1 on, '-' and one
// digit 0-3 per level: "07" is a root, "07-0312" a triangle at level 4.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace spherelet {

class TriangleId {
 public:
  static constexpr int kMaxLevel = 29;
  static constexpr uint32_t kMaxRoots = 20;

  constexpr TriangleId() = default;  // invalid
  static constexpr TriangleId from_raw(uint64_t raw) { return TriangleId(raw); }
  // REQUIRES: root < kMaxRoots.
  static TriangleId root(uint32_t root);
  // The face at `level` whose position in quadtree order is `index` (root * 4^level + path).
  // REQUIRES: 0 <= level <= kMaxLevel, index < kMaxRoots * 4^level.
  static TriangleId from_index(int level, uint64_t index);

  constexpr uint64_t raw() const { return raw_; }
  // A sentinel is present, at an even distance below the root bits, and the root is < 20.
  bool valid() const;
  // REQUIRES (below, unless said otherwise): valid(), checked by debug asserts. Ids decoded from
  // untrusted bytes are checked with valid() first; level(), index(), child() and range_min/max
  // stay total all the same: level() of an invalid id is -1, index() 0, and ids derived from it,
  // or from arguments out of range, are invalid.
  int level() const;
  uint32_t root_index() const;
  uint64_t index() const;
  // The child number (0..3) taken at level `k`. REQUIRES: 1 <= k <= level().
  int child_position(int k) const;

  // REQUIRES: level() < kMaxLevel, 0 <= c <= 3 (otherwise an invalid id).
  TriangleId child(int c) const;
  // REQUIRES: level() > 0.
  TriangleId parent() const;
  // The ancestor at level k. REQUIRES: 0 <= k <= level().
  TriangleId parent(int k) const;
  // True when `other` is this triangle or lies inside it.
  bool contains(TriangleId other) const;
  // The first and last descendants at `level` in quadtree order. REQUIRES: level >= level().
  TriangleId range_min(int level) const;
  TriangleId range_max(int level) const;

  // "07-0312". REQUIRES: valid().
  std::string to_string() const;
  // Strict parse of the text form: two ASCII digits for a root < kMaxRoots, then optionally '-'
  // and 1..29 digits 0-3. Anything else (empty, a bad root, digit 4, level 30, trailing garbage,
  // non-ASCII) returns nullopt, with the reason in *error when given. Never throws.
  static std::optional<TriangleId> parse(std::string_view text, std::string* error = nullptr);

  constexpr auto operator<=>(const TriangleId&) const = default;

 private:
  constexpr explicit TriangleId(uint64_t raw) : raw_(raw) {}
  static constexpr int kRootShift = 59;
  uint64_t raw_ = 0;
};

}  // namespace spherelet
