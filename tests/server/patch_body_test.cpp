#include "spherelet/server/patch_body.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "spherelet/server/gzip.h"
#include "spherelet/server/wire.h"
#include "spherelet/store/forest_builder.h"
#include "spherelet/v1/patch.pb.h"

namespace spherelet::server {
namespace {

// A small forest (icosahedron level 7, band 3: patch levels 0, 1 and 4, a smooth function): what
// is tested is the encoding and the cache, not the data.
const ForestService& small_service() {
  static const std::unique_ptr<ForestService> service = [] {
    BuildOptions o;
    o.level = 7;
    o.band = 3;
    o.quantum = 0.01;
    // Ripples, so that the finer patches hold many gammas of like size: packed bytes gzip shrinks.
    const auto built = build_forest(
        o, [](const Vec3& p) { return 1000 * p.z + 300 * std::sin(12 * p.x) * std::cos(9 * p.y); });
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("spherelet-patch-body-" + std::to_string(getpid()) + ".forest"))
                                 .string();
    std::string error;
    EXPECT_TRUE(write_forest(path, built.header, built.patches, &error)) << error;
    auto s = ForestService::open(path, &error);
    EXPECT_TRUE(s) << error;
    std::filesystem::remove(path);  // mapped: the open service keeps its bytes
    return s;
  }();
  return *service;
}

// Every patch triangle of the forest, coarse to fine.
std::vector<TriangleId> all_patches(const ForestService& s) {
  std::vector<TriangleId> ids;
  for (int a : s.patch_levels()) {
    for (uint64_t f = 0; f < 20 * (uint64_t{1} << (2 * a)); ++f) {
      const TriangleId id = TriangleId::from_index(a, f);
      if (s.has_patch(id)) ids.push_back(id);
    }
  }
  return ids;
}

TEST(PatchBodyTest, IdentityBodyIsThePatchMessageSerialized) {
  const ForestService& s = small_service();
  PatchCache cache(1 << 20);
  Metrics metrics;
  const auto ids = all_patches(s);
  ASSERT_FALSE(ids.empty());
  for (TriangleId id : ids) {
    SCOPED_TRACE(id.to_string());
    const PatchCache::Value body = patch_body(s, id, false, cache, metrics);
    ASSERT_NE(body, nullptr);
    EXPECT_FALSE(body->gzip);
    const auto message = patch_message(s, id);
    ASSERT_TRUE(message);
    EXPECT_EQ(body->body, message->SerializeAsString());
    spherelet::v1::Patch back;
    ASSERT_TRUE(back.ParseFromString(body->body));
    EXPECT_EQ(back.id(), id.raw());
    EXPECT_EQ(back.quantum(), s.header().quantum);
  }
}

TEST(PatchBodyTest, GzipFormIsKeptOnlyWhereItSavesATwentieth) {
  const ForestService& s = small_service();
  PatchCache cache(1 << 20);
  Metrics metrics;
  size_t gzipped = 0, plain = 0;
  for (TriangleId id : all_patches(s)) {
    SCOPED_TRACE(id.to_string());
    const PatchCache::Value gz = patch_body(s, id, true, cache, metrics);
    const PatchCache::Value identity = patch_body(s, id, false, cache, metrics);
    ASSERT_NE(gz, nullptr);
    ASSERT_NE(identity, nullptr);
    if (gz->gzip) {
      ++gzipped;
      std::string inflated;
      ASSERT_TRUE(gzip_decompress(gz->body, inflated));
      EXPECT_EQ(inflated, identity->body);
      EXPECT_LT(gz->body.size() * 20, identity->body.size() * 19);
    } else {
      ++plain;
      EXPECT_EQ(gz, identity);  // the same entry: the identity body is what is sent
      EXPECT_GE(gzip_compress(identity->body).size() * 20, identity->body.size() * 19);
    }
  }
  // Both cases occur in this forest (the roots' patches stay plain, the finer ones shrink).
  EXPECT_GT(gzipped, 0u);
  EXPECT_GT(plain, 0u);
}

TEST(PatchBodyTest, EachFormIsMadeOnceAndThenFoundInTheCache) {
  const ForestService& s = small_service();
  PatchCache cache(1 << 20);
  Metrics metrics;
  const TriangleId id = all_patches(s).back();
  const PatchCache::Value first = patch_body(s, id, false, cache, metrics);
  EXPECT_EQ(metrics.cache_hits(), 0u);
  EXPECT_EQ(patch_body(s, id, false, cache, metrics), first);  // the same bytes, not a copy
  EXPECT_EQ(metrics.cache_hits(), 1u);
  // The gzip form is made from the cached identity body, then is found itself.
  const PatchCache::Value gz = patch_body(s, id, true, cache, metrics);
  EXPECT_EQ(metrics.cache_hits(), 1u);
  EXPECT_EQ(patch_body(s, id, true, cache, metrics), gz);
  EXPECT_EQ(metrics.cache_hits(), 2u);
  EXPECT_EQ(cache.entries(), 2u);
  EXPECT_NE(metrics.render().find("spherelet_patch_cache_misses_total 2\n"), std::string::npos);
}

TEST(PatchBodyTest, WithoutACacheEveryCallMakesTheSameBody) {
  const ForestService& s = small_service();
  PatchCache none(0);
  Metrics metrics;
  const TriangleId id = all_patches(s).front();
  const PatchCache::Value a = patch_body(s, id, false, none, metrics);
  const PatchCache::Value b = patch_body(s, id, false, none, metrics);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_NE(a, b);
  EXPECT_EQ(a->body, b->body);
  EXPECT_EQ(metrics.cache_hits(), 0u);
  EXPECT_EQ(none.entries(), 0u);
}

TEST(PatchBodyTest, NoBodyForATriangleWithoutAPatch) {
  const ForestService& s = small_service();
  PatchCache cache(1 << 20);
  Metrics metrics;
  const TriangleId finest = TriangleId::from_index(s.header().level, 0);  // not a patch level
  ASSERT_FALSE(s.has_patch(finest));
  EXPECT_EQ(patch_body(s, finest, false, cache, metrics), nullptr);
  EXPECT_EQ(patch_body(s, finest, true, cache, metrics), nullptr);
  EXPECT_FALSE(patch_message(s, finest));
  EXPECT_EQ(cache.entries(), 0u);
}

}  // namespace
}  // namespace spherelet::server
