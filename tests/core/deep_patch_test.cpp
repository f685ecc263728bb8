#include "spherelet/core/deep_patch.h"

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "spherelet/core/id_stencil.h"

namespace spherelet {
namespace {

// A random subdivision below a face of level 5, three levels deep, and a gamma per midpoint
// from its name.
struct RandomTree {
  TriangleId root = TriangleId::from_index(5, 12345);
  std::set<uint64_t> sub;
  explicit RandomTree(unsigned seed) {
    std::mt19937 rng(seed);
    sub.insert(root.raw());
    std::vector<TriangleId> open = {root};
    while (!open.empty()) {
      const TriangleId f = open.back();
      open.pop_back();
      if (f.level() >= root.level() + 2) continue;
      for (int c = 0; c < 4; ++c) {
        if (rng() % 2) {
          sub.insert(f.child(c).raw());
          open.push_back(f.child(c));
        }
      }
    }
    // Faces below the patch's last level are another patch's: never read.
    sub.insert(root.child(0).child(0).child(0).child(0).raw());
  }
  bool subdivided(TriangleId f) const { return sub.count(f.raw()) > 0; }
  static int64_t gamma(IdEdge o) { return static_cast<int64_t>(o.id.raw() % 1000) - 500 + o.edge; }
};

TEST(DeepPatch, RoundTripsTheTreeAndEveryMidpointOnce) {
  const BaseShape& shape = base_shape(ShapeKind::kIcosahedron);
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const RandomTree tree(seed);
    std::vector<uint8_t> mask;
    std::vector<int64_t> q;
    encode_deep_patch(
        shape, tree.root, 3, [&](TriangleId f) { return tree.subdivided(f); }, RandomTree::gamma,
        mask, q);
    std::string error;
    const auto p = decode_deep_patch(shape, tree.root, 3, mask, q, &error);
    ASSERT_TRUE(p) << error;
    // The test's own list of the subdivided faces of levels 5..7 and of their midpoints.
    std::set<std::pair<uint64_t, int>> mids;
    size_t expected = 0;
    for (uint64_t raw : tree.sub) {
      TriangleId f = tree.root;
      bool in_band = false;
      for (int l = 5; l <= 7; ++l) {
        for (uint64_t k = 0; k < (uint64_t{1} << (2 * (l - 5))); ++k) {
          if (TriangleId::from_index(l, (tree.root.index() << (2 * (l - 5))) + k).raw() == raw) {
            f = TriangleId::from_index(l, (tree.root.index() << (2 * (l - 5))) + k);
            in_band = true;
          }
        }
      }
      if (!in_band) continue;
      // Reachable from the root through subdivided faces only.
      bool reachable = true;
      for (int l = f.level() - 1; l >= 5; --l)
        reachable = reachable && tree.subdivided(f.parent(l));
      if (!reachable) continue;
      ++expected;
      EXPECT_TRUE(p->is_subdivided(f));
      for (int e = 0; e < 3; ++e) {
        const IdEdge o = edge_owner(shape, f, e);
        mids.insert({o.id.raw(), o.edge});
        ASSERT_EQ(p->gamma_of(o), RandomTree::gamma(o));
      }
    }
    EXPECT_EQ(p->subdivided.size(), expected);
    EXPECT_EQ(p->midpoint.size(), mids.size());
    EXPECT_EQ(mask.size(), deep_mask_bytes(p->subdivided.size() - [&] {
                size_t at_last = 0;
                for (const TriangleId f : p->subdivided) at_last += f.level() == 7;
                return at_last;
              }()));
  }
}

TEST(DeepPatch, RefusesBytesThatDoNotDescribeATree) {
  const BaseShape& shape = base_shape(ShapeKind::kIcosahedron);
  const RandomTree tree(7);
  std::vector<uint8_t> mask;
  std::vector<int64_t> q;
  encode_deep_patch(
      shape, tree.root, 3, [&](TriangleId f) { return tree.subdivided(f); }, RandomTree::gamma,
      mask, q);
  std::string error;
  std::vector<uint8_t> shorter(mask.begin(), mask.end() - 1);
  EXPECT_FALSE(decode_deep_patch(shape, tree.root, 3, shorter, q, &error));
  EXPECT_NE(error.find("shorter"), std::string::npos) << error;
  std::vector<uint8_t> longer = mask;
  longer.push_back(0);
  EXPECT_FALSE(decode_deep_patch(shape, tree.root, 3, longer, q, &error));
  std::vector<int64_t> fewer(q.begin(), q.end() - 1);
  EXPECT_FALSE(decode_deep_patch(shape, tree.root, 3, mask, fewer, &error));
  EXPECT_NE(error.find("gamma count"), std::string::npos) << error;
  // A band of one level has no mask at all.
  EXPECT_TRUE(decode_deep_patch(shape, tree.root, 1, {}, std::vector<int64_t>(3, 0), &error));
  EXPECT_FALSE(decode_deep_patch(shape, tree.root, 1, std::vector<uint8_t>{1},
                                 std::vector<int64_t>(3, 0), &error));
  // Near level 29 (which has no children) no bits are read below it: a patch of level 28 has no
  // mask whatever its band, and bits there are refused.
  const TriangleId deep = TriangleId::from_index(28, 5);
  const auto at28 = decode_deep_patch(shape, deep, 3, {}, std::vector<int64_t>(3, 0), &error);
  ASSERT_TRUE(at28) << error;
  EXPECT_EQ(at28->subdivided.size(), 1u);
  EXPECT_FALSE(decode_deep_patch(shape, deep, 3, std::vector<uint8_t>{0x0f},
                                 std::vector<int64_t>(3, 0), &error));
  // Every one-byte mask: decoded or refused, never a crash.
  for (int b = 0; b < 256; ++b) {
    const std::vector<uint8_t> one = {static_cast<uint8_t>(b)};
    (void)decode_deep_patch(shape, tree.root, 3, one, q, &error);
  }
}

}  // namespace
}  // namespace spherelet
