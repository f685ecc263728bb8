#include "spherelet/server/patch_cache.h"

#include <gtest/gtest.h>

#include "spherelet/core/triangle_id.h"

namespace spherelet::server {
namespace {

PatchCache::Value entry(size_t bytes, bool gzip = false) {
  return std::make_shared<const PatchCache::Entry>(
      PatchCache::Entry{std::string(bytes, 'p'), gzip, {}});
}

uint64_t key(int i, bool gzip = false) {
  return PatchCache::key(TriangleId::from_index(5, static_cast<uint64_t>(i)).raw(), gzip);
}

TEST(PatchCacheTest, FindsWhatWasInserted) {
  PatchCache cache(1 << 20, 4);
  EXPECT_EQ(cache.find(key(1)), nullptr);
  const auto v = entry(100);
  cache.insert(key(1), v);
  EXPECT_EQ(cache.find(key(1)), v);
  EXPECT_EQ(cache.find(key(1, true)), nullptr);  // the gzip form is another entry
  EXPECT_EQ(cache.entries(), 1u);
}

TEST(PatchCacheTest, KeysOfTheTwoEncodingsDiffer) {
  for (int level : {0, 3, 12, 28}) {
    const uint64_t raw = TriangleId::from_index(level, 1).raw();
    EXPECT_NE(PatchCache::key(raw, false), PatchCache::key(raw, true));
  }
}

TEST(PatchCacheTest, EvictsTheLeastRecentlyUsedBeyondCapacity) {
  // One shard, room for about three entries of 1000 bytes.
  PatchCache cache(3500, 1);
  for (int i = 0; i < 3; ++i) cache.insert(key(i), entry(1000));
  ASSERT_NE(cache.find(key(0)), nullptr);  // 0 is now the most recent
  cache.insert(key(3), entry(1000));
  EXPECT_NE(cache.find(key(0)), nullptr);
  EXPECT_EQ(cache.find(key(1)), nullptr);  // the least recent went
  EXPECT_NE(cache.find(key(3)), nullptr);
  EXPECT_LE(cache.bytes(), 3500u);
}

TEST(PatchCacheTest, ReplacingAnEntryKeepsTheByteCountRight) {
  PatchCache cache(1 << 20, 1);
  cache.insert(key(1), entry(1000));
  const size_t once = cache.bytes();
  cache.insert(key(1), entry(1000));
  EXPECT_EQ(cache.bytes(), once);
  EXPECT_EQ(cache.entries(), 1u);
}

TEST(PatchCacheTest, TooBigValuesAndZeroCapacityKeepNothing) {
  PatchCache small(1000, 1);
  small.insert(key(1), entry(5000));
  EXPECT_EQ(small.find(key(1)), nullptr);
  PatchCache none(0);
  none.insert(key(1), entry(1));
  EXPECT_EQ(none.find(key(1)), nullptr);
}

TEST(PatchCacheTest, EvictedValuesStayAliveForTheirHolders) {
  PatchCache cache(1200, 1);
  cache.insert(key(1), entry(1000));
  const auto held = cache.find(key(1));
  cache.insert(key(2), entry(1000));
  EXPECT_EQ(cache.find(key(1)), nullptr);
  EXPECT_EQ(held->body.size(), 1000u);
}

}  // namespace
}  // namespace spherelet::server
