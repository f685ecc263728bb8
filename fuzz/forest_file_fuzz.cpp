// Fuzzes ForestStore::open, the reader of forest files (docs/format.md), and then every patch of
// what it accepts (index lookups, bounds, coefficient decoding). A damaged file must be refused
// with a reason, never crash the server that maps it.
//
// Random bytes would almost never get past the checksums, so before writing the input to a file
// this target recomputes the CRC-32s that the input's own section table asks for: mutations then
// reach the header, index and coefficient checks behind them. (Refusal of bad checksums is tested
// in tests/core/forest_store_test.cpp and by the corruption script, scripts/reliability/.)

#include <sys/mman.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/coefficient_codec.h"
#include "spherelet/store/forest_store.h"

namespace {

// docs/format.md: preamble 16 bytes, a table of 3 entries of 24 bytes, the table's CRC.
constexpr size_t kPreamble = 16, kEntry = 24, kSections = 3;
constexpr size_t kTableEnd = kPreamble + kEntry * kSections;

uint64_t get(const std::vector<uint8_t>& b, size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= uint64_t{b[at + i]} << (8 * i);
  return v;
}
void put32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(v >> (8 * i));
}
uint32_t crc(const uint8_t* p, size_t n) {
  return static_cast<uint32_t>(crc32(crc32(0L, Z_NULL, 0), p, static_cast<uInt>(n)));
}

void fix_checksums(std::vector<uint8_t>& b) {
  if (b.size() < kTableEnd + 4) return;
  for (size_t i = 0; i < kSections; ++i) {
    const size_t e = kPreamble + i * kEntry;
    const uint64_t off = get(b, e + 8, 8), len = get(b, e + 16, 8);
    if (off <= b.size() && len <= b.size() - off) put32(b, e + 4, crc(b.data() + off, len));
  }
  put32(b, kTableEnd, crc(b.data(), kTableEnd));
}

// One anonymous in-memory file for every run; ForestStore::open maps it through /proc.
const std::string& file_path() {
  static const std::string path = [] {
    const int fd = memfd_create("forest", 0);
    if (fd < 0) std::abort();
    return "/proc/self/fd/" + std::to_string(fd);
  }();
  return path;
}

void write_file(const std::vector<uint8_t>& b) {
  const int fd = std::stoi(file_path().substr(std::strlen("/proc/self/fd/")));
  if (ftruncate(fd, 0) != 0 || pwrite(fd, b.data(), b.size(), 0) != static_cast<ssize_t>(b.size()))
    std::abort();
}

// Walks every patch the store says it has and decodes it, as the server would.
void use(const spherelet::ForestStore& store) {
  const auto& h = store.header();
  const uint32_t roots = spherelet::base_shape(h.shape).root_count();
  std::vector<int64_t> q;
  size_t visited = 0;
  for (int a : store.patch_levels()) {
    const uint64_t faces = uint64_t{roots} << (2 * a);
    for (uint64_t i = 0; i < faces && visited < 4096; ++i, ++visited) {
      const auto id = spherelet::TriangleId::from_index(a, i);
      const auto p = store.patch(id);
      if (!p) std::abort();  // the index covers every face of every patch level
      // Opening bounds each count by its band (4^(b-a) - 1); the server itself decodes a patch
      // only after checking its count against the layout (apply_patch). Bands of more than 10
      // levels could claim more than a run should allocate, so those are left undecoded.
      if (p->coefficient_count > (1u << 20)) continue;
      std::string why;
      spherelet::decode_coefficients(p->coefficients, p->coefficient_count, q, &why);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> bytes(data, data + size);
  fix_checksums(bytes);
  write_file(bytes);
  std::string why;
  const auto store = spherelet::ForestStore::open(file_path(), &why);
  if (!store) {
    if (why.empty()) std::abort();
    return 0;
  }
  use(*store);
  return 0;
}
