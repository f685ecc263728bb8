#include "spherelet/store/forest_part.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace spherelet {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  std::string pattern = (fs::temp_directory_path() / "spherelet-part-XXXXXX").string();
  return mkdtemp(pattern.data());
}

std::vector<uint8_t> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& p, const std::vector<uint8_t>& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// Part 2 of 3 of a build of 12 pieces: pieces 4..7, with faces of several levels and roots.
ForestPart sample_part() {
  ForestPart p;
  p.build = R"({"input":"x.tif","raster":"0123456789abcdef"})";
  p.part = 2;
  p.parts = 3;
  p.piece_count = 12;
  for (uint32_t k = 4; k < 8; ++k) {
    RefinedPiece r;
    r.piece = k;
    r.passes = static_cast<int>(k % 3);
    r.asked = {k, 2 * k, 0};
    if (k != 5) {  // one piece that refined nothing
      r.subdivided = {TriangleId::from_index(6, 17 * k), TriangleId::from_index(6, 17 * k + 1),
                      TriangleId::from_index(9, 4000 * k), TriangleId::from_index(20, 123456789)};
      std::sort(r.subdivided.begin(), r.subdivided.end());
    }
    p.pieces.push_back(r);
  }
  return p;
}

// Written and read back, the part is what was written; the file starts with its magic and
// version, and ends with zlib's CRC-32 of everything before it.
TEST(ForestPart, RoundTripsAndEndsWithItsChecksum) {
  const fs::path dir = temp_dir();
  const ForestPart p = sample_part();
  std::string error;
  ASSERT_TRUE(write_part((dir / "p").string(), p, &error)) << error;
  const auto back = read_part((dir / "p").string(), &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->build, p.build);
  EXPECT_EQ(back->part, 2u);
  EXPECT_EQ(back->parts, 3u);
  EXPECT_EQ(back->piece_count, 12u);
  EXPECT_EQ(back->pieces, p.pieces);
  const auto b = bytes_of(dir / "p");
  ASSERT_GT(b.size(), 16u);
  EXPECT_EQ(std::string(b.begin(), b.begin() + 8), "SPHPART\n");
  EXPECT_EQ(b[8] | b[9] << 8 | b[10] << 16 | b[11] << 24, 1);
  const uLong crc = crc32(crc32(0L, Z_NULL, 0), b.data(), static_cast<uInt>(b.size() - 4));
  const size_t e = b.size() - 4;
  EXPECT_EQ(static_cast<uint32_t>(b[e] | b[e + 1] << 8 | b[e + 2] << 16 | uint32_t{b[e + 3]} << 24),
            static_cast<uint32_t>(crc));
  fs::remove_all(dir);
}

// Every byte flipped, and every length cut short, is refused with a message naming the file.
TEST(ForestPart, EveryDamagedByteIsRefused) {
  const fs::path dir = temp_dir();
  const std::string path = (dir / "p").string();
  std::string error;
  ASSERT_TRUE(write_part(path, sample_part(), &error)) << error;
  const auto good = bytes_of(path);
  const std::string damaged = (dir / "d").string();
  for (size_t i = 0; i < good.size(); ++i) {
    auto b = good;
    b[i] ^= 0x20;
    write_bytes(damaged, b);
    error.clear();
    ASSERT_FALSE(read_part(damaged, &error)) << "byte " << i;
    EXPECT_EQ(error.rfind(damaged + ": ", 0), 0u) << error;
  }
  for (size_t n = 0; n < good.size(); ++n) {
    write_bytes(damaged, std::vector<uint8_t>(good.begin(), good.begin() + static_cast<long>(n)));
    ASSERT_FALSE(read_part(damaged, &error)) << n << " bytes";
  }
  EXPECT_FALSE(read_part((dir / "none").string(), &error));
  EXPECT_NE(error.find("cannot be opened"), std::string::npos);
  EXPECT_FALSE(read_part("/dev/zero", &error));  // not read whole: not a file
  EXPECT_NE(error.find("cannot be opened as a file"), std::string::npos);
  EXPECT_FALSE(read_part(dir.string(), &error));
  // A FIFO is refused before it is opened (opening one would wait for a writer).
  const std::string fifo = (dir / "fifo").string();
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_FALSE(read_part(fifo, &error));
  EXPECT_NE(error.find("cannot be opened as a file"), std::string::npos);
  fs::remove_all(dir);
}

// With a good checksum, content that cannot be a part is refused: pieces out of order, twice or
// out of range, a share out of range, an invalid id; and unsorted faces are not written.
TEST(ForestPart, ContentThatCannotBeAPartIsRefused) {
  const fs::path dir = temp_dir();
  const std::string path = (dir / "p").string();
  std::string error;
  auto check = [&](const ForestPart& p, const std::string& why) {
    ASSERT_TRUE(write_part(path, p, &error)) << error;
    EXPECT_FALSE(read_part(path, &error));
    EXPECT_NE(error.find(why), std::string::npos) << error;
  };
  ForestPart backwards = sample_part();
  std::swap(backwards.pieces[1], backwards.pieces[2]);
  check(backwards, "holds pieces out of order or out of range");
  ForestPart twice = sample_part();
  twice.pieces[2] = twice.pieces[1];
  check(twice, "holds pieces out of order or out of range");
  ForestPart beyond_pieces = sample_part();
  beyond_pieces.pieces.back().piece = 12;
  check(beyond_pieces, "holds pieces out of order or out of range");
  ForestPart beyond = sample_part();
  beyond.part = 4;
  check(beyond, "names no share (part 4 of 3 of 12 pieces)");
  ForestPart busy = sample_part();
  busy.pieces[0].passes = 1 << 21;
  check(busy, "holds a piece that cannot be read");
  ForestPart too_many = sample_part();
  too_many.parts = 13;
  check(too_many, "names no share (part 2 of 13 of 12 pieces)");
  ForestPart invalid = sample_part();
  invalid.pieces[0].subdivided.insert(invalid.pieces[0].subdivided.begin(),
                                      TriangleId::from_raw(0));
  check(invalid, "holds a piece that cannot be read");
  ForestPart unsorted = sample_part();
  std::swap(unsorted.pieces[0].subdivided[0], unsorted.pieces[0].subdivided[1]);
  EXPECT_FALSE(write_part(path, unsorted, &error));
  EXPECT_NE(error.find("not sorted"), std::string::npos) << error;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spherelet
