#include "spherelet/store/forest_store.h"

#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>

#include "spherelet/store/forest_builder.h"

namespace spherelet {
namespace {

namespace fs = std::filesystem;

// A small real forest: octahedron level 4, lifted Butterfly, of a smooth function.
BuiltForest small_forest() {
  BuildOptions o;
  o.shape = ShapeKind::kOctahedron;
  o.level = 4;
  o.band = 2;
  o.quantum = 0.001;
  o.source = "test function";
  return build_forest(o, [](const Vec3& p) { return std::sin(3 * p.x) + p.y * p.z; });
}

class ForestStoreFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("spherelet-store-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    path_ = (dir_ / "f.forest").string();
    built_ = small_forest();
    std::string error;
    ASSERT_TRUE(write_forest(path_, built_.header, built_.patches, &error)) << error;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<char> bytes() const {
    std::ifstream in(path_, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  void overwrite(const std::vector<char>& b) const {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
  }
  std::string refusal() const {
    std::string error;
    EXPECT_EQ(ForestStore::open(path_, &error), nullptr);
    return error;
  }

  fs::path dir_;
  std::string path_;
  BuiltForest built_;
};

TEST_F(ForestStoreFile, OpensWhatWasWritten) {
  std::string error;
  const auto s = ForestStore::open(path_, &error);
  ASSERT_TRUE(s) << error;
  const ForestHeader& h = s->header();
  EXPECT_EQ(h.shape, ShapeKind::kOctahedron);
  EXPECT_EQ(h.basis, Basis::kLiftedButterfly);
  EXPECT_EQ(h.version, ForestHeader::kVersion);
  EXPECT_EQ(h.lifting, LiftingIntegrals::kLocalRefined);  // build_forest's default
  EXPECT_EQ(h.level, 4);
  EXPECT_EQ(h.band, 2);
  EXPECT_EQ(h.quantum, 0.001);
  EXPECT_EQ(h.source, "test function");
  EXPECT_EQ(h.root_lambda, built_.header.root_lambda);
  EXPECT_EQ(s->patch_levels(), (std::vector<int>{0, 2}));
  for (size_t i = 0; i < built_.patches.entries.size(); ++i) {
    const int a = built_.patches.patch_levels[i];
    for (uint64_t f = 0; f < built_.patches.entries[i].size(); ++f) {
      const auto& e = built_.patches.entries[i][f];
      const auto p = s->patch(TriangleId::from_index(a, f));
      ASSERT_TRUE(p);
      EXPECT_EQ(p->coefficient_count, e.coefficient_count);
      EXPECT_TRUE(std::equal(p->coefficients.begin(), p->coefficients.end(), e.coefficients.begin(),
                             e.coefficients.end()));
      EXPECT_EQ(s->stop_bound(p->id), e.stop_bound);
      EXPECT_EQ(s->applied_bound(p->id), e.applied_bound);
      EXPECT_EQ(p->bound, e.applied_bound);
      const bool finest_band = p->last_level == h.level;
      ASSERT_EQ(p->child_bounds.size(), finest_band ? size_t{0} : size_t{4});
      // Each child's code: the largest of the stop bounds at the band's end under it, as written.
      const int b = p->last_level;
      const auto& levels = built_.patches.patch_levels;
      const size_t next =
          static_cast<size_t>(std::find(levels.begin(), levels.end(), b) - levels.begin());
      for (size_t c = 0; c < p->child_bounds.size(); ++c) {
        ASSERT_LT(next, levels.size());
        double worst = 0;
        const TriangleId child = TriangleId::from_index(a + 1, p->id.index() * 4 + c);
        for (uint64_t g = child.range_min(b).index(); g <= child.range_max(b).index(); ++g) {
          worst = std::max(worst, static_cast<double>(built_.patches.entries[next][g].stop_bound));
        }
        EXPECT_EQ(p->child_bounds[c], encode_bound(worst)) << p->id.to_string() << " child " << c;
      }
    }
  }
}

TEST_F(ForestStoreFile, PatchIsNulloptForTrianglesItDoesNotHold) {
  const auto s = ForestStore::open(path_, nullptr);
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->patch(TriangleId()));
  EXPECT_FALSE(s->patch(TriangleId::from_index(1, 0)));   // not a patch level
  EXPECT_FALSE(s->patch(TriangleId::from_index(4, 0)));   // the finest level has no patch
  EXPECT_FALSE(s->patch(TriangleId::root(9)));            // the octahedron has 8 roots
  EXPECT_FALSE(s->patch(TriangleId::from_index(10, 0)));  // deeper than the forest
}

// patch_coefficients is patch() without the bounds: the same bytes, count and levels.
TEST_F(ForestStoreFile, PatchCoefficientsArePatchWithoutItsBounds) {
  const auto s = ForestStore::open(path_, nullptr);
  ASSERT_TRUE(s);
  for (int a : s->patch_levels()) {
    for (uint64_t f = 0; f < (uint64_t{8} << (2 * a)); ++f) {
      const TriangleId id = TriangleId::from_index(a, f);
      const auto full = s->patch(id);
      const auto bare = s->patch_coefficients(id);
      ASSERT_TRUE(full && bare);
      EXPECT_EQ(bare->id, id);
      EXPECT_EQ(bare->first_level, full->first_level);
      EXPECT_EQ(bare->last_level, full->last_level);
      EXPECT_EQ(bare->coefficient_count, full->coefficient_count);
      EXPECT_EQ(bare->coefficients.data(), full->coefficients.data());
      EXPECT_EQ(bare->coefficients.size(), full->coefficients.size());
      EXPECT_TRUE(bare->child_bounds.empty());
      // Every band but the finest tells its children's bounds; nothing is finer than the finest.
      EXPECT_EQ(full->child_bounds.empty(), full->last_level == s->header().level);
    }
  }
  EXPECT_FALSE(s->patch_coefficients(TriangleId()));
  EXPECT_FALSE(s->patch_coefficients(TriangleId::from_index(1, 0)));  // not a patch level
  EXPECT_FALSE(s->patch_coefficients(TriangleId::root(9)));           // 8 roots
}

TEST_F(ForestStoreFile, SameContentGivesIdenticalBytes) {
  const std::vector<char> first = bytes();
  const BuiltForest again = small_forest();
  ASSERT_TRUE(write_forest(path_, again.header, again.patches, nullptr));
  EXPECT_EQ(bytes(), first);
}

TEST_F(ForestStoreFile, OpenFailsWithTruncatedFile) {
  const std::vector<char> b = bytes();
  for (size_t keep : {size_t{0}, size_t{5}, size_t{20}, size_t{100}, b.size() / 2, b.size() - 1}) {
    overwrite(std::vector<char>(b.begin(), b.begin() + static_cast<long>(keep)));
    const std::string why = refusal();
    EXPECT_FALSE(why.empty()) << keep;
  }
  overwrite(std::vector<char>(b.begin(), b.end() - 1));
  EXPECT_NE(refusal().find("truncated"), std::string::npos);
}

TEST_F(ForestStoreFile, OpenFailsWithAnyFlippedBit) {
  const std::vector<char> b = bytes();
  for (size_t pos = 0; pos < b.size(); pos += std::max<size_t>(1, b.size() / 97)) {
    std::vector<char> flipped = b;
    flipped[pos] = static_cast<char>(flipped[pos] ^ (1 << (pos % 8)));
    overwrite(flipped);
    EXPECT_FALSE(refusal().empty()) << "bit flip at " << pos;
  }
}

// Found by fuzz/forest_file_fuzz: a file with valid checksums whose index claims 4 billion
// coefficients for a patch made decoding it allocate 32 GB.
TEST_F(ForestStoreFile, OpenFailsWhenAnIndexEntryClaimsMoreCoefficientsThanItsBandHas) {
  ForestPatches patches = built_.patches;
  patches.entries.back().front().coefficient_count = 0xffffffffu;
  ASSERT_TRUE(write_forest(path_, built_.header, patches, nullptr));
  EXPECT_NE(refusal().find("too many coefficients"), std::string::npos);
  // The largest count the band allows still opens (the bytes are checked when decoded).
  const int a = built_.patches.patch_levels.back();
  patches.entries.back().front().coefficient_count = (1u << (2 * (built_.header.level - a))) - 1;
  ASSERT_TRUE(write_forest(path_, built_.header, patches, nullptr));
  std::string error;
  EXPECT_NE(ForestStore::open(path_, &error), nullptr) << error;
}

TEST_F(ForestStoreFile, OpenFailsWithFutureVersion) {
  std::vector<char> b = bytes();
  b[8] = 9;  // the version field follows the magic
  overwrite(b);
  EXPECT_NE(refusal().find("newer"), std::string::npos);
}

// Version 1 predates the lifting rule in the header: its files were built with the paper's rule
// and are read as such, bit for bit the same patches.
TEST_F(ForestStoreFile, VersionOneFilesAreReadWithThePapersLiftingRule) {
  ForestHeader old = built_.header;
  old.version = 1;
  old.lifting = LiftingIntegrals::kFinest;
  std::string error;
  ASSERT_TRUE(write_forest(path_, old, built_.patches, &error)) << error;
  EXPECT_EQ(bytes()[8], 1);  // the version field follows the magic
  const auto s = ForestStore::open(path_, &error);
  ASSERT_TRUE(s) << error;
  EXPECT_EQ(s->header().version, 1u);
  EXPECT_EQ(s->header().lifting, LiftingIntegrals::kFinest);
  EXPECT_EQ(s->header().root_lambda, built_.header.root_lambda);
  EXPECT_EQ(s->patch(TriangleId::from_index(2, 5))->coefficient_count,
            built_.patches.entries[1][5].coefficient_count);
}

TEST_F(ForestStoreFile, WriteFailsForAVersionThatCannotRecordTheRule) {
  const std::vector<char> before = bytes();
  ForestHeader h = built_.header;
  h.version = 1;  // version 1 cannot say "local"
  std::string error;
  EXPECT_FALSE(write_forest(path_, h, built_.patches, &error));
  EXPECT_NE(error.find("version 1"), std::string::npos) << error;
  h.version = 7;
  EXPECT_FALSE(write_forest(path_, h, built_.patches, &error));
  EXPECT_EQ(bytes(), before);
}

// Version 2 records finest and local only: the refined rule's byte (2) is version 3's. Writing it
// as version 2 fails, and a version-2 file carrying it is refused as unknown, not read as another
// rule (docs/format.md, "Evolving").
TEST_F(ForestStoreFile, VersionTwoCannotRecordTheRefinedRule) {
  const std::vector<char> before = bytes();
  ForestHeader h = built_.header;
  h.version = 2;
  h.lifting = LiftingIntegrals::kLocalRefined;
  std::string error;
  EXPECT_FALSE(write_forest(path_, h, built_.patches, &error));
  EXPECT_NE(error.find("version 2"), std::string::npos) << error;
  EXPECT_EQ(bytes(), before);

  h.lifting = LiftingIntegrals::kLocal;
  ASSERT_TRUE(write_forest(path_, h, built_.patches, &error)) << error;
  std::vector<char> b = bytes();
  // In a version-2 file the header section follows the 92-byte preamble (three sections); its
  // fifth byte is the rule.
  constexpr size_t kRule = 92 + 4;
  ASSERT_EQ(b[kRule], 1);
  b[kRule] = 2;
  // Its checksum (section table entry 0: kind at 16, CRC at 20, offset 24, size 32) and the
  // table's (at 88), by the CRC-32 of zlib written out here, so only the rule is wrong.
  const auto crc32 = [](const char* p, size_t n) {
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
      c ^= static_cast<uint8_t>(p[i]);
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return ~c;
  };
  const auto put = [&](size_t at, uint32_t v) {
    for (int k = 0; k < 4; ++k) b[at + k] = static_cast<char>(v >> (8 * k));
  };
  uint64_t offset = 0, size = 0;
  for (int k = 7; k >= 0; --k) {
    offset = offset << 8 | static_cast<uint8_t>(b[24 + k]);
    size = size << 8 | static_cast<uint8_t>(b[32 + k]);
  }
  ASSERT_EQ(offset, 92u);
  put(20, crc32(b.data() + offset, size));
  put(88, crc32(b.data(), 88));
  overwrite(b);
  EXPECT_NE(refusal().find("lifting rule is unknown"), std::string::npos) << refusal();
  // The same byte in a file of the current version (its header section where the section table
  // says, at byte 24) is the refined rule.
  ASSERT_TRUE(write_forest(path_, built_.header, built_.patches, &error)) << error;
  const std::vector<char> now = bytes();
  uint64_t header_at = 0;
  for (int k = 7; k >= 0; --k) header_at = header_at << 8 | static_cast<uint8_t>(now[24 + k]);
  EXPECT_EQ(now[header_at + 4], 2);
}

// Version 4's deep patches: found by id, their bytes read back; entries a reader cannot trust
// (ids out of order, a face off the deep patch levels or at the deep level, more than a patch
// of the band can hold) refuse the file with a reason, checksums and all else being right.
TEST_F(ForestStoreFile, DeepPatchesAreFoundAndUntrustedEntriesRefused) {
  ForestHeader h = built_.header;
  ASSERT_GE(h.version, 4u);
  h.deep_level = 10;
  h.deep_band = 3;
  auto entry = [](TriangleId id, std::vector<uint8_t> mask, std::vector<uint8_t> bytes,
                  uint32_t count) {
    ForestPatches::DeepEntry e;
    e.id = id;
    e.mask = std::move(mask);
    e.coefficients = std::move(bytes);
    e.coefficient_count = count;
    e.stop_bound = 2.5f;
    e.applied_bound = 1.25f;
    return e;
  };
  const TriangleId a = TriangleId::from_index(4, 3), b = TriangleId::from_index(7, 3 * 64 + 5);
  ForestPatches p = built_.patches;
  // In the order of the ids' raw values: b lies inside a and sorts before it (its next digit is 0
  // where a has its end marker).
  ASSERT_LT(b.raw(), a.raw());
  p.deep = {entry(b, {0x00, 0x00}, {4}, 1), entry(a, {0x01, 0x00}, {1, 2, 3}, 3)};
  std::string error;
  ASSERT_TRUE(write_forest(path_, h, p, &error)) << error;
  {
    const auto store = ForestStore::open(path_, &error);
    ASSERT_TRUE(store) << error;
    EXPECT_EQ(store->deep_patch_count(), 2u);
    const auto v = store->deep_patch(b);
    ASSERT_TRUE(v);
    EXPECT_EQ(v->coefficients.size(), 1u);
    EXPECT_EQ(v->coefficients[0], 4);
    EXPECT_EQ(v->stop_bound, 2.5);
    EXPECT_EQ(v->applied_bound, 1.25);
    const auto u = store->deep_patch(a);
    ASSERT_TRUE(u);
    EXPECT_EQ(std::vector<uint8_t>(u->mask.begin(), u->mask.end()), (std::vector<uint8_t>{1, 0}));
    EXPECT_FALSE(store->deep_patch(TriangleId::from_index(4, 2)));
    EXPECT_FALSE(store->deep_patch(TriangleId::from_index(5, 3)));
  }
  const std::pair<std::vector<ForestPatches::DeepEntry>, const char*> bad[] = {
      {{entry(a, {0, 0}, {4}, 1), entry(b, {0, 0}, {4}, 1)}, "cannot hold"},    // out of order
      {{entry(TriangleId::from_index(5, 3), {0, 0}, {4}, 1)}, "cannot hold"},   // not L + 3k
      {{entry(TriangleId::from_index(10, 3), {0, 0}, {4}, 1)}, "cannot hold"},  // at the deep level
      {{entry(a, std::vector<uint8_t>(12, 0), {4}, 1)}, "too large"},
      {{entry(a, {0, 0}, {4}, 1000)}, "too large"},
  };
  for (const auto& [deep, why] : bad) {
    p.deep = deep;
    ASSERT_TRUE(write_forest(path_, h, p, &error)) << error;
    EXPECT_NE(refusal().find(why), std::string::npos) << why << ": " << refusal();
  }
}

TEST_F(ForestStoreFile, EachLiftingRuleIsReadBack) {
  for (LiftingIntegrals rule : all_lifting_integrals()) {
    ForestHeader h = built_.header;
    h.lifting = rule;
    ASSERT_TRUE(write_forest(path_, h, built_.patches, nullptr));
    const auto s = ForestStore::open(path_, nullptr);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->header().lifting, rule);
  }
}

// Version 5 records the body and its radius; version 4 files (no such field) are the earth's; a
// radius that is not a positive number is refused, the file left as it was.
TEST_F(ForestStoreFile, TheBodyAndItsRadiusAreReadBackAndOlderFilesAreTheEarths) {
  ForestHeader h = built_.header;
  h.body = "Mars";
  h.radius = 3396190;
  std::string error;
  ASSERT_TRUE(write_forest(path_, h, built_.patches, &error)) << error;
  auto s = ForestStore::open(path_, &error);
  ASSERT_TRUE(s) << error;
  EXPECT_EQ(s->header().version, ForestHeader::kVersion);  // 5 and later record it
  EXPECT_EQ(s->header().body, "Mars");
  EXPECT_EQ(s->header().radius, 3396190);
  h.version = 4;  // cannot say Mars: refused rather than read back as the earth
  EXPECT_FALSE(write_forest(path_, h, built_.patches, &error));
  EXPECT_NE(error.find("version 4"), std::string::npos) << error;
  h.body = "Earth";
  h.radius = ForestHeader{}.radius;
  ASSERT_TRUE(write_forest(path_, h, built_.patches, &error)) << error;
  EXPECT_EQ(bytes()[8], 4);
  s = ForestStore::open(path_, &error);
  ASSERT_TRUE(s) << error;
  EXPECT_EQ(s->header().body, "Earth");
  EXPECT_EQ(s->header().radius, 6371008.8);
  const std::vector<char> before = bytes();
  h.version = 5;
  for (const double bad : {0.0, -1.0, std::numeric_limits<double>::infinity()}) {
    h.radius = bad;
    EXPECT_FALSE(write_forest(path_, h, built_.patches, &error)) << bad;
    EXPECT_NE(error.find("radius"), std::string::npos) << error;
  }
  h.radius = 1;
  h.body.clear();
  EXPECT_FALSE(write_forest(path_, h, built_.patches, &error));
  EXPECT_EQ(bytes(), before);
}

// Version 6: a regional forest's footprint and hole mask are read back (across the antimeridian
// too), a forest of the whole sphere has none, version 5 cannot record one, and a footprint that
// is not a box or a mask without a footprint is refused, each leaving the old file as it was.
TEST_F(ForestStoreFile, TheFootprintIsReadBackAndOnlyVersionSixRecordsIt) {
  ForestHeader h = built_.header;
  std::string error;
  ASSERT_TRUE(write_forest(path_, h, built_.patches, &error)) << error;
  auto s = ForestStore::open(path_, &error);
  ASSERT_TRUE(s) << error;
  EXPECT_EQ(s->header().version, 6u);
  EXPECT_FALSE(s->header().footprint);
  for (const LatLonBox box : {LatLonBox{60.5, 10.5, 109.5, 49.5}, LatLonBox{175, -20, -170, -10}}) {
    h.footprint = box;
    ASSERT_TRUE(write_forest(path_, h, built_.patches, &error)) << error;
    s = ForestStore::open(path_, &error);
    ASSERT_TRUE(s) << error;
    ASSERT_TRUE(s->header().footprint);
    EXPECT_EQ(s->header().footprint->west, box.west);
    EXPECT_EQ(s->header().footprint->south, box.south);
    EXPECT_EQ(s->header().footprint->east, box.east);
    EXPECT_EQ(s->header().footprint->north, box.north);
  }
  // With a hole mask: its rows come back as written.
  std::vector<bool> flags(40 * 30, false);
  for (size_t i = 0; i < flags.size(); i += 7) flags[i] = true;
  h.holes = HoleMask({60.5, 49.5, 1, -1, 40, 30}, flags);
  ASSERT_TRUE(write_forest(path_, h, built_.patches, &error)) << error;
  s = ForestStore::open(path_, &error);
  ASSERT_TRUE(s) << error;
  ASSERT_TRUE(s->header().holes);
  EXPECT_EQ(s->header().holes->hole_count(), h.holes->hole_count());
  for (int row = 0; row < 30; ++row) EXPECT_EQ(s->header().holes->row(row), h.holes->row(row));
  EXPECT_EQ(s->header().holes->grid().lon0, 60.5);
  const std::vector<char> before = bytes();
  h.footprint.reset();  // a mask without a footprint
  EXPECT_FALSE(write_forest(path_, h, built_.patches, &error));
  EXPECT_NE(error.find("regional"), std::string::npos) << error;
  h.holes.reset();
  h.footprint = LatLonBox{60.5, 10.5, 109.5, 49.5};
  h.version = 5;
  EXPECT_FALSE(write_forest(path_, h, built_.patches, &error));
  EXPECT_NE(error.find("version 6"), std::string::npos) << error;
  h.version = 6;
  for (const LatLonBox bad :
       {LatLonBox{0, 10, 20, 5}, LatLonBox{-200, 0, 10, 10}, LatLonBox{0, 0, std::nan(""), 10}}) {
    h.footprint = bad;
    EXPECT_FALSE(write_forest(path_, h, built_.patches, &error));
    EXPECT_NE(error.find("footprint"), std::string::npos) << error;
  }
  EXPECT_EQ(bytes(), before);
}

TEST_F(ForestStoreFile, OpenFailsWithSomethingElse) {
  overwrite({'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', '!', '!', '!', '!', '!', '!'});
  EXPECT_NE(refusal().find("not a spherelet forest"), std::string::npos);
  std::string error;
  EXPECT_FALSE(ForestStore::open((dir_ / "missing").string(), &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos);
  EXPECT_FALSE(ForestStore::open(dir_.string(), &error));
}

TEST_F(ForestStoreFile, FailedWriteLeavesTheOldFile) {
  const std::vector<char> old = bytes();
  std::string error;
  EXPECT_FALSE(write_forest((dir_ / "no-such-dir" / "f.forest").string(), built_.header,
                            built_.patches, &error));
  EXPECT_FALSE(error.empty());
  EXPECT_EQ(bytes(), old);
  // No temporary files are left behind.
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
}

// A build killed by SIGKILL before its rename leaves `.f.forest.XXXXXX` (kill9-build.sh); the next
// write into the same path removes it, and only it: not a live writer's temporary (locked), not an
// empty one (a writer between mkstemp and flock), not another forest's or another pattern's.
TEST_F(ForestStoreFile, WriteRemovesTheTemporariesOfWritersThatDied) {
  const auto make = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir_ / name, std::ios::binary) << content;
  };
  make(".f.forest.Ab3xY9", "dead writer");
  make(".f.forest.empty0", "");
  make(".g.forest.Ab3xY9", "another forest's");
  make(".f.forest.Ab3xY9z", "seven letters");
  make("f.forest.Ab3xY9", "no leading dot");
  make(".f.forest.live00", "live writer");
  const int live = ::open((dir_ / ".f.forest.live00").c_str(), O_RDONLY);
  ASSERT_GE(live, 0);
  ASSERT_EQ(::flock(live, LOCK_EX), 0);
  // A writer that really died: it locked its temporary and was killed; the kernel drops its lock.
  // The child only makes system calls (no allocation after fork in a threaded process).
  const std::string killed = (dir_ / ".f.forest.Killed").string();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const int fd = ::open(killed.c_str(), O_WRONLY | O_CREAT, 0600);
    if (fd < 0 || ::flock(fd, LOCK_EX) != 0 || ::write(fd, "x", 1) != 1) ::_exit(1);
    ::raise(SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  ASSERT_TRUE(fs::exists(killed));

  std::string error;
  ASSERT_TRUE(write_forest(path_, built_.header, built_.patches, &error)) << error;
  ::close(live);
  std::set<std::string> left;
  for (const auto& e : fs::directory_iterator(dir_)) left.insert(e.path().filename().string());
  EXPECT_EQ(left,
            (std::set<std::string>{"f.forest", ".f.forest.empty0", ".g.forest.Ab3xY9",
                                   ".f.forest.Ab3xY9z", "f.forest.Ab3xY9", ".f.forest.live00"}));
  EXPECT_NE(ForestStore::open(path_, &error), nullptr) << error;
}

// ETags rest on the digest: forests that differ only in a coefficient must not share one.
TEST_F(ForestStoreFile, DigestChangesWithTheCoefficients) {
  const std::string first = ForestStore::open(path_, nullptr)->digest();
  ForestPatches changed = built_.patches;
  auto& entry = changed.entries.back().back();
  entry.coefficients = {0, 2};  // a single coefficient of 1 where the patch had others
  ASSERT_TRUE(write_forest(path_, built_.header, changed, nullptr));
  const auto s = ForestStore::open(path_, nullptr);
  ASSERT_TRUE(s);
  EXPECT_NE(s->digest(), first);
  EXPECT_EQ(s->digest().size(), 16u);
}

TEST(BoundCode, NeverDecodesBelowTheBound) {
  for (double b = 1e-6; b < 1e6; b *= 1.013) {
    const uint8_t code = encode_bound(b);
    EXPECT_GE(decode_bound(code), b) << b;
    if (code > 1) {
      EXPECT_LT(decode_bound(code - 1), b) << b;
    }
  }
  EXPECT_EQ(encode_bound(0), 0);
  EXPECT_EQ(decode_bound(0), 0.0);
}

}  // namespace
}  // namespace spherelet
