#include "spherelet/core/triangle_id.h"

#include <bit>
#include <cassert>

namespace spherelet {
namespace {

// Bit 58 is the sentinel of a root; each level moves it two bits down.
constexpr int kRootSentinelBit = 58;

constexpr uint64_t sentinel_for_level(int level) {
  return uint64_t{1} << (kRootSentinelBit - 2 * level);
}

// The lowest set bit: the sentinel of a valid id.
constexpr uint64_t lowest_bit(uint64_t raw) {
  return raw & (~raw + 1);
}

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

// What is wrong with a text form, or nullptr when it is well formed. Checks sizes before
// touching characters, so no input can read out of bounds.
const char* parse_problem(std::string_view text) {
  if (text.size() < 2) return "expected two root digits";
  if (!is_digit(text[0]) || !is_digit(text[1])) return "the root must be two decimal digits";
  if ((text[0] - '0') * 10 + (text[1] - '0') >= static_cast<int>(TriangleId::kMaxRoots)) {
    return "the root must be below 20";
  }
  if (text.size() == 2) return nullptr;
  if (text[2] != '-') return "expected '-' after the two root digits";
  const size_t digits = text.size() - 3;
  if (digits == 0) return "expected child digits after '-'";
  if (digits > TriangleId::kMaxLevel) return "more than 29 levels";
  for (char c : text.substr(3)) {
    if (c < '0' || c > '3') return "child digits must be 0-3";
  }
  return nullptr;
}

}  // namespace

TriangleId TriangleId::root(uint32_t root) {
  assert(root < kMaxRoots);
  return from_index(0, root);
}

TriangleId TriangleId::from_index(int level, uint64_t index) {
  assert(level >= 0 && level <= kMaxLevel);
  assert(index < (uint64_t{kMaxRoots} << (2 * level)));
  // index is root * 4^level + path, which is exactly the bits above the sentinel.
  return TriangleId(((index << 1) | 1) << (kRootSentinelBit - 2 * level));
}

bool TriangleId::valid() const {
  if (raw_ == 0) return false;
  const int zeros = std::countr_zero(raw_);
  if (zeros > kRootSentinelBit || (kRootSentinelBit - zeros) % 2 != 0) return false;
  return (raw_ >> kRootShift) < kMaxRoots;
}

int TriangleId::level() const {
  if (!valid()) return -1;  // defined, so that no shift below can go wrong
  return (kRootSentinelBit - std::countr_zero(raw_)) / 2;
}

uint32_t TriangleId::root_index() const {
  assert(valid());
  return static_cast<uint32_t>(raw_ >> kRootShift);
}

uint64_t TriangleId::index() const {
  if (!valid()) return 0;
  return raw_ >> (kRootSentinelBit - 2 * level() + 1);
}

int TriangleId::child_position(int k) const {
  assert(k >= 1 && k <= level());
  return static_cast<int>((raw_ >> (kRootShift - 2 * k)) & 3);
}

TriangleId TriangleId::child(int c) const {
  if (!valid() || level() >= kMaxLevel || c < 0 || c > 3) return TriangleId();
  // Replace the sentinel by the child's two bits followed by a new sentinel two bits lower.
  const uint64_t lsb = lowest_bit(raw_);
  return TriangleId(raw_ - lsb + static_cast<uint64_t>(2 * c + 1) * (lsb >> 2));
}

TriangleId TriangleId::parent() const {
  assert(level() > 0);
  return parent(level() - 1);
}

TriangleId TriangleId::parent(int k) const {
  assert(k >= 0 && k <= level());
  if (k < 0 || k > level()) return TriangleId();
  const uint64_t lsb = sentinel_for_level(k);
  return TriangleId((raw_ & (~lsb + 1)) | lsb);
}

bool TriangleId::contains(TriangleId other) const {
  assert(valid());
  // All descendants, at every level, lie strictly between the first and last deepest ones.
  const uint64_t lsb = lowest_bit(raw_);
  return other.valid() && other.raw_ >= raw_ - (lsb - 1) && other.raw_ <= raw_ + (lsb - 1);
}

TriangleId TriangleId::range_min(int level) const {
  if (!valid() || level < this->level() || level > kMaxLevel) return TriangleId();
  return TriangleId(raw_ - lowest_bit(raw_) + sentinel_for_level(level));
}

TriangleId TriangleId::range_max(int level) const {
  if (!valid() || level < this->level() || level > kMaxLevel) return TriangleId();
  return TriangleId(raw_ + lowest_bit(raw_) - sentinel_for_level(level));
}

std::string TriangleId::to_string() const {
  assert(valid());
  const int n = level();
  const uint32_t r = root_index();
  std::string s{static_cast<char>('0' + r / 10), static_cast<char>('0' + r % 10)};
  if (n > 0) s += '-';
  for (int k = 1; k <= n; ++k) s += static_cast<char>('0' + child_position(k));
  return s;
}

std::optional<TriangleId> TriangleId::parse(std::string_view text, std::string* error) {
  if (const char* problem = parse_problem(text)) {
    if (error != nullptr) *error = problem;
    return std::nullopt;
  }
  TriangleId id = root(static_cast<uint32_t>((text[0] - '0') * 10 + (text[1] - '0')));
  if (text.size() > 3) {
    for (char c : text.substr(3)) id = id.child(c - '0');
  }
  return id;
}

}  // namespace spherelet
