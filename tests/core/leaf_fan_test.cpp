#include "spherelet/core/leaf_fan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "spherelet/core/sphere.h"
#include "spherelet/core/subdivision.h"

namespace spherelet {
namespace {

// A leaf on the sphere and the vertices on its edges: the three corners, the midpoints of its
// edges and, on edge 0, the midpoints of its halves (a neighbour two levels finer).
struct Leaf {
  std::vector<Vec3> p;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;  // by the edge's ends, both orders
  void add_mid(uint32_t a, uint32_t b) {
    const auto m = static_cast<uint32_t>(p.size());
    p.push_back(edge_midpoint(p[a], p[b]));
    mid[{a, b}] = mid[{b, a}] = m;
  }
  std::optional<uint32_t> midpoint(uint32_t a, uint32_t b) const {
    const auto it = mid.find({a, b});
    if (it == mid.end()) return std::nullopt;
    return it->second;
  }
};

Leaf leaf() {
  Leaf l;
  l.p = {normalized({1, 0.1, 0.1}), normalized({0.1, 1, 0.1}), normalized({0.1, 0.1, 1})};
  return l;
}

double area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return spherical_triangle_area(a, b, c);
}

// Every mask of split edges: the pieces are counter-clockwise, tile the leaf (their spherical
// areas add up to its), and use every hanging vertex.
TEST(LeafFan, PiecesTileTheLeafThroughEveryHangingVertex) {
  for (unsigned split = 0; split < 8; ++split) {
    for (bool deeper : {false, true}) {
      Leaf l = leaf();
      for (int e = 0; e < 3; ++e)
        if (split & (1u << e))
          l.add_mid(static_cast<uint32_t>((e + 1) % 3), static_cast<uint32_t>((e + 2) % 3));
      if (deeper && (split & 1u)) {  // edge 0's halves split again
        const uint32_t m = *l.midpoint(1, 2);
        l.add_mid(1, m);
        l.add_mid(m, 2);
      }
      double sum = 0;
      std::set<uint32_t> used;
      auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
        EXPECT_GT(triple(l.p[a], l.p[b], l.p[c]), 0) << "split " << split;
        sum += area(l.p[a], l.p[b], l.p[c]);
        used.insert({a, b, c});
      };
      fan_leaf(
          0, 1, 2, kAllLeafEdges, [&](uint32_t a, uint32_t b) { return l.midpoint(a, b); }, emit);
      EXPECT_NEAR(sum, area(l.p[0], l.p[1], l.p[2]), 1e-12) << "split " << split;
      EXPECT_EQ(used.size(), l.p.size()) << "split " << split;
    }
  }
}

// Edges outside the mask are not looked at: a midpoint there is not used.
TEST(LeafFan, OnlyTheMaskedEdgesAreSplit) {
  Leaf l = leaf();
  l.add_mid(1, 2);  // on edge 0
  int pieces = 0;
  auto emit = [&](uint32_t, uint32_t, uint32_t) { ++pieces; };
  fan_leaf(
      0, 1, 2, 0b110, [&](uint32_t a, uint32_t b) { return l.midpoint(a, b); }, emit);
  EXPECT_EQ(pieces, 1);
}

}  // namespace
}  // namespace spherelet
