#include "spherelet/store/forest_part.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "atomic_file.h"
#include "byte_io.h"

namespace spherelet {
namespace {

constexpr char kMagic[8] = {'S', 'P', 'H', 'P', 'A', 'R', 'T', '\n'};

// Bounds on what a part may claim, so a corrupt count is refused before it allocates.
constexpr uint32_t kMaxLevels = TriangleId::kMaxLevel + 1;
constexpr uint64_t kMaxPasses = 1u << 20;  // each pass deepens by a level: a few dozen in truth

bool fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

std::vector<uint8_t> encode(const ForestPart& p) {
  ByteWriter w;
  for (char c : kMagic) w.u8(static_cast<uint8_t>(c));
  w.u32(ForestPart::kVersion);
  w.str(p.build);
  w.u32(p.part);
  w.u32(p.parts);
  w.u32(p.piece_count);
  w.u32(static_cast<uint32_t>(p.pieces.size()));
  for (const RefinedPiece& r : p.pieces) {
    w.varint(r.piece);
    w.varint(static_cast<uint64_t>(r.passes));
    w.varint(r.asked.size());
    for (uint64_t a : r.asked) w.varint(a);
    // Sorted ids as the differences of their raw values: most are a few bytes.
    w.varint(r.subdivided.size());
    uint64_t last = 0;
    for (TriangleId id : r.subdivided) {
      w.varint(id.raw() - last);
      last = id.raw();
    }
  }
  std::vector<uint8_t> bytes = w.take();
  ByteWriter sum;
  sum.u32(crc(bytes));
  const std::vector<uint8_t> tail = sum.take();
  bytes.insert(bytes.end(), tail.begin(), tail.end());
  return bytes;
}

// A piece, its ids checked valid and strictly rising (as written); nullopt if not.
std::optional<RefinedPiece> decode_piece(ByteReader& r) {
  RefinedPiece p;
  const uint64_t piece = r.varint();
  if (piece > UINT32_MAX) return std::nullopt;
  p.piece = static_cast<uint32_t>(piece);
  const uint64_t passes = r.varint();
  if (passes > kMaxPasses) return std::nullopt;
  p.passes = static_cast<int>(passes);
  const uint64_t levels = r.varint();
  if (!r.ok() || levels > kMaxLevels) return std::nullopt;
  for (uint64_t j = 0; j < levels; ++j) p.asked.push_back(r.varint());
  const uint64_t n = r.varint();
  if (!r.ok() || n > r.remaining()) return std::nullopt;  // a byte each at least
  p.subdivided.reserve(n);
  uint64_t raw = 0;
  for (uint64_t k = 0; k < n; ++k) {
    const uint64_t step = r.varint();
    if (!r.ok() || (k > 0 && step == 0) || step > UINT64_MAX - raw) return std::nullopt;
    raw += step;
    const TriangleId id = TriangleId::from_raw(raw);
    if (!id.valid()) return std::nullopt;
    p.subdivided.push_back(id);
  }
  return r.ok() ? std::optional(p) : std::nullopt;
}

}  // namespace

bool write_part(const std::string& path, const ForestPart& part, std::string* error) {
  for (const RefinedPiece& p : part.pieces) {
    if (!std::is_sorted(p.subdivided.begin(), p.subdivided.end()) ||
        std::adjacent_find(p.subdivided.begin(), p.subdivided.end()) != p.subdivided.end())
      return fail(error, "piece " + std::to_string(p.piece) + "'s faces are not sorted and unique");
  }
  const std::vector<uint8_t> bytes = encode(part);
  const std::span<const uint8_t> chunks[] = {bytes};
  return write_atomically(path, chunks, error);
}

std::optional<ForestPart> read_part(const std::string& path, std::string* error) {
  auto refuse = [&](const std::string& why) -> std::optional<ForestPart> {
    fail(error, path + ": " + why);
    return std::nullopt;
  };
  // A regular file first: opening a FIFO would block.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return refuse("cannot be opened as a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return refuse("cannot be opened as a file");
  // The magic first, so that a file of another kind is not read whole.
  const uint64_t size = std::filesystem::file_size(path, ec);
  char magic[sizeof kMagic] = {};
  if (ec || size < sizeof kMagic + 8 || !in.read(magic, sizeof magic) ||
      !std::equal(std::begin(kMagic), std::end(kMagic), magic))
    return refuse("is not a spherelet part file (spherelet build --part writes them)");
  std::vector<uint8_t> bytes(magic, magic + sizeof magic);
  bytes.insert(bytes.end(), std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (bytes.size() < sizeof kMagic + 8) return refuse("is cut short (corrupt)");  // shrank
  const std::span<const uint8_t> body(bytes.data(), bytes.size() - 4);
  ByteReader tail(std::span<const uint8_t>(bytes).subspan(bytes.size() - 4));
  if (tail.u32() != crc(body)) return refuse("fails its checksum (corrupt or cut short)");
  ByteReader r(body.subspan(sizeof kMagic));
  const uint32_t version = r.u32();
  if (version != ForestPart::kVersion)
    return refuse("is a part file of version " + std::to_string(version) +
                  "; this spherelet reads " + std::to_string(ForestPart::kVersion));
  ForestPart p;
  p.build = r.str();
  p.part = r.u32();
  p.parts = r.u32();
  p.piece_count = r.u32();
  const uint32_t n = r.u32();
  if (!r.ok()) return refuse("is cut short (corrupt)");
  if (p.part < 1 || p.part > p.parts || p.parts > p.piece_count)
    return refuse("names no share (part " + std::to_string(p.part) + " of " +
                  std::to_string(p.parts) + " of " + std::to_string(p.piece_count) + " pieces)");
  if (n > p.piece_count) return refuse("holds more pieces than the build has (corrupt)");
  for (uint32_t k = 0; k < n; ++k) {
    auto piece = decode_piece(r);
    if (!piece) return refuse("holds a piece that cannot be read (corrupt)");
    if (piece->piece >= p.piece_count || (k > 0 && piece->piece <= p.pieces.back().piece))
      return refuse("holds pieces out of order or out of range (corrupt)");
    p.pieces.push_back(std::move(*piece));
  }
  if (!r.at_end()) return refuse("has trailing bytes (corrupt)");
  return p;
}

}  // namespace spherelet
