#include "spherelet/store/forest_store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>

#include "atomic_file.h"
#include "byte_io.h"
#include "spherelet/core/deep_patch.h"
#include "spherelet/core/patch_layout.h"

namespace spherelet {
namespace {

// docs/format.md. The magic's CR LF catches files mangled by text-mode transfers.
constexpr char kMagic[8] = {'S', 'P', 'H', 'L', 'E', 'T', '\r', '\n'};
// Version 4 adds the deep patches' index and bytes (docs/format.md, "Deep patches").
constexpr uint32_t kMaxSections = 5;
uint32_t section_count(uint32_t version) {
  return version >= 4 ? 5 : 3;
}
enum Section : uint32_t {
  kHeaderSection = 1,
  kIndexSection = 2,
  kDataSection = 3,
  kDeepIndexSection = 4,
  kDeepDataSection = 5
};
// Deep index entries: id u64, offset u64, mask bytes u32, coefficient bytes u32, count u32, stop
// bound f32, applied bound f32.
constexpr size_t kDeepEntry = 36;
constexpr size_t kPreamble = 16;  // magic, version, section count
constexpr size_t kTableEntry = 24;
// Index entries: offset u64, length u32, count u32, stop bound f32; from version 3 also the
// bound once applied, f32.
size_t index_entry_size(uint32_t version) {
  return version >= 3 ? 24 : 20;
}

// The last rule a version records (docs/format.md): version 2 knew finest and local, version 3
// adds local-refined; a version-2 file with byte 2 is damaged, not new.
LiftingIntegrals max_lifting(uint32_t version) {
  return version >= 3 ? LiftingIntegrals::kLocalRefined : LiftingIntegrals::kLocal;
}

// A hole mask (version 6): its grid, then each row's ranges (u32 count, then begin and end each).
void encode_holes(const HoleMask& m, ByteWriter& w) {
  const HoleMask::Grid& g = m.grid();
  for (double v : {g.lon0, g.lat0, g.dlon, g.dlat}) w.f64(v);
  w.u32(static_cast<uint32_t>(g.width));
  w.u32(static_cast<uint32_t>(g.height));
  for (int row = 0; row < g.height; ++row) {
    w.u32(static_cast<uint32_t>(m.row(row).size()));
    for (const auto& [b, e] : m.row(row)) {
      w.u32(b);
      w.u32(e);
    }
  }
}

// Untrusted bytes: every count is checked against what is left before anything is allocated.
std::optional<HoleMask> decode_holes(ByteReader& r, std::string* error) {
  HoleMask::Grid g;
  g.lon0 = r.f64();
  g.lat0 = r.f64();
  g.dlon = r.f64();
  g.dlat = r.f64();
  const uint32_t width = r.u32(), height = r.u32();
  if (!r.ok() || width > (1u << 30) || height > r.remaining() / 4) return std::nullopt;
  g.width = static_cast<int>(width);
  g.height = static_cast<int>(height);
  std::vector<HoleMask::Ranges> rows(height);
  for (HoleMask::Ranges& row : rows) {
    const uint32_t n = r.u32();
    if (!r.ok() || n > width || n > r.remaining() / 8) return std::nullopt;
    row.resize(n);
    for (auto& [b, e] : row) {
      b = r.u32();
      e = r.u32();
    }
  }
  return HoleMask::from_rows(g, std::move(rows), error);
}

std::vector<uint8_t> encode_header(const ForestHeader& h) {
  ByteWriter w;
  w.u8(static_cast<uint8_t>(h.shape));
  w.u8(static_cast<uint8_t>(h.basis));
  w.u8(static_cast<uint8_t>(h.level));
  w.u8(static_cast<uint8_t>(h.band));
  if (h.version >= 2) w.u8(static_cast<uint8_t>(h.lifting));
  w.f64(h.quantum);
  w.str(h.units);
  w.str(h.source);
  w.f64(h.min_value);
  w.f64(h.max_value);
  w.f64(h.representation_error.max);
  w.f64(h.representation_error.rms);
  w.f64(h.representation_error.relative_l1);
  w.u64(h.coefficient_count);
  w.u64(h.nonzero_count);
  w.u32(static_cast<uint32_t>(h.root_lambda.size()));
  for (double v : h.root_lambda) w.f64(v);
  if (h.version >= 3) {
    w.f64(h.tolerance);
    w.u64(h.source_samples);
  }
  if (h.version >= 4) {
    w.u8(static_cast<uint8_t>(h.deep_band));
    w.u8(static_cast<uint8_t>(h.deep_level));
    w.f64(h.base_tolerance);
  }
  if (h.version >= 5) {
    w.str(h.body);
    w.f64(h.radius);
  }
  if (h.version >= 6) {
    w.u8(h.footprint ? 1 : 0);
    if (h.footprint) {
      for (double v :
           {h.footprint->west, h.footprint->south, h.footprint->east, h.footprint->north})
        w.f64(v);
      w.u8(h.holes ? 1 : 0);
      if (h.holes) encode_holes(*h.holes, w);
    }
  }
  return w.take();
}

bool decode_header(std::span<const uint8_t> bytes, uint32_t version, ForestHeader& h,
                   std::string* error) {
  ByteReader r(bytes);
  const uint8_t shape = r.u8(), basis = r.u8(), level = r.u8(), band = r.u8();
  // Version 1 predates the choice: its files were built with the paper's rule.
  const uint8_t lifting = version >= 2 ? r.u8() : static_cast<uint8_t>(LiftingIntegrals::kFinest);
  h.quantum = r.f64();
  h.units = r.str();
  h.source = r.str();
  h.min_value = r.f64();
  h.max_value = r.f64();
  h.representation_error = {r.f64(), r.f64(), r.f64()};
  h.coefficient_count = r.u64();
  h.nonzero_count = r.u64();
  const uint32_t roots = r.u32();
  if (r.ok() && roots <= 64) {
    h.root_lambda.resize(roots);
    for (double& v : h.root_lambda) v = r.f64();
  }
  if (version >= 3) {
    h.tolerance = r.f64();
    h.source_samples = r.u64();
  }
  uint8_t deep_band = 3, deep_level = level;
  if (version >= 4) {
    deep_band = r.u8();
    deep_level = r.u8();
    h.base_tolerance = r.f64();
  } else {
    h.base_tolerance = h.tolerance;
  }
  if (version >= 5) {
    h.body = r.str();
    h.radius = r.f64();
  }
  const uint8_t regional = version >= 6 ? r.u8() : 0;
  uint8_t has_holes = 0;
  std::string holes_error;
  if (regional == 1) {
    const double west = r.f64(), south = r.f64(), east = r.f64(), north = r.f64();
    h.footprint = LatLonBox{west, south, east, north};
    has_holes = r.u8();
    if (has_holes == 1) h.holes = decode_holes(r, &holes_error);
  }
  const char* why = nullptr;
  if (!r.ok() || roots > 64)
    why = "its header is truncated";
  else if (!r.at_end())
    why = "its header has trailing bytes";
  else if (shape > static_cast<uint8_t>(ShapeKind::kHemisphere))
    why = "its shape is unknown";
  else if (basis > static_cast<uint8_t>(Basis::kLiftedBioHaar))
    why = "its basis is unknown";
  else if (lifting > static_cast<uint8_t>(max_lifting(version)))
    why = "its lifting rule is unknown";
  else if (level < 1 || level > 16 || band < 1 || band > level)
    why = "its levels are invalid";
  else if (!(h.quantum > 0) || !std::isfinite(h.quantum))
    why = "its quantum is invalid";
  else if (!(h.tolerance >= 0) || !(h.base_tolerance >= 0))
    why = "its tolerance is invalid";
  else if (deep_band < 1 || deep_band > 6 || deep_level < level ||
           deep_level > TriangleId::kMaxLevel)
    why = "its deep levels are invalid";
  else if (!(h.radius > 0) || !std::isfinite(h.radius) || h.body.empty())
    why = "its body or radius is invalid";
  else if (regional > 1 || (h.footprint && check_box(*h.footprint)))
    why = "its footprint is invalid";
  else if (has_holes > 1 || (has_holes == 1 && !h.holes))
    why = holes_error.empty() ? "its hole mask is invalid" : holes_error.c_str();
  if (why) {
    if (error) *error = why;
    return false;
  }
  h.shape = static_cast<ShapeKind>(shape);
  h.basis = static_cast<Basis>(basis);
  h.lifting = static_cast<LiftingIntegrals>(lifting);
  h.level = level;
  h.band = band;
  h.deep_band = deep_band;
  h.deep_level = deep_level;
  const size_t want = is_vertex_basis(h.basis) ? base_shape(h.shape).vertices.size()
                                               : base_shape(h.shape).root_count();
  if (h.root_lambda.size() != want) {
    if (error) *error = "its root coefficients do not match its shape";
    return false;
  }
  return true;
}

std::vector<uint8_t> encode_deep_index(const ForestPatches& p) {
  ByteWriter w;
  uint64_t offset = 0;
  for (const auto& e : p.deep) {
    w.u64(e.id.raw());
    w.u64(offset);
    w.u32(static_cast<uint32_t>(e.mask.size()));
    w.u32(static_cast<uint32_t>(e.coefficients.size()));
    w.u32(e.coefficient_count);
    w.f32(e.stop_bound);
    w.f32(e.applied_bound);
    offset += e.mask.size() + e.coefficients.size();
  }
  return w.take();
}

std::vector<uint8_t> encode_index(const ForestPatches& p, uint32_t version) {
  ByteWriter w;
  uint64_t offset = 0;
  for (const auto& level : p.entries) {
    for (const auto& e : level) {
      w.u64(offset);
      w.u32(static_cast<uint32_t>(e.coefficients.size()));
      w.u32(e.coefficient_count);
      w.f32(e.stop_bound);
      if (version >= 3) w.f32(e.applied_bound);
      offset += e.coefficients.size();
    }
  }
  return w.take();
}

bool fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

}  // namespace

uint8_t encode_bound(double bound) {
  if (!(bound > 0)) return 0;
  const double c = std::ceil(8 * std::log2(bound) + 128);
  if (c < 1) return 1;
  if (c > 254) return 255;  // beyond 2^15.75 units: "unbounded", never an understatement
  uint8_t code = static_cast<uint8_t>(c);
  // log2 rounding may land one step low; never encode below the bound.
  while (code < 255 && decode_bound(code) < bound) ++code;
  return code;
}

double decode_bound(uint8_t code) {
  if (code == 255) return std::numeric_limits<double>::infinity();
  return code == 0 ? 0.0 : std::exp2((static_cast<int>(code) - 128) / 8.0);
}

bool write_forest(const std::string& path, const ForestHeader& header, const ForestPatches& patches,
                  std::string* error) {
  if (header.version < 1 || header.version > ForestHeader::kVersion ||
      (header.version == 1 && header.lifting != LiftingIntegrals::kFinest) ||
      (header.version >= 2 && header.lifting > max_lifting(header.version))) {
    return fail(error, "format version " + std::to_string(header.version) +
                           " cannot record this forest (version 1 holds the finest lifting rule "
                           "only, version 2 finest and local, version 3 local-refined too; this "
                           "spherelet writes versions 1 to " +
                           std::to_string(ForestHeader::kVersion) + ")");
  }
  if (header.version >= 5 &&
      (!(header.radius > 0) || !std::isfinite(header.radius) || header.body.empty())) {
    return fail(error, "the body's name and radius must be given (a radius > 0 metres)");
  }
  if (header.version < 5 && (header.body != "Earth" || header.radius != ForestHeader{}.radius)) {
    return fail(error, "format version " + std::to_string(header.version) +
                           " cannot record a body other than the earth (version 5 can)");
  }
  if (header.footprint && header.version < 6) {
    return fail(error, "format version " + std::to_string(header.version) +
                           " cannot record a regional forest's footprint (version 6 can)");
  }
  if (header.holes && !header.footprint) {
    return fail(error, "a hole mask belongs to a regional forest (give its footprint)");
  }
  if (header.footprint && check_box(*header.footprint)) {
    return fail(error, "the footprint is not a box: " + *check_box(*header.footprint));
  }
  const std::vector<uint8_t> head = encode_header(header);
  const std::vector<uint8_t> index = encode_index(patches, header.version);
  std::vector<uint8_t> data;
  for (const auto& level : patches.entries) {
    for (const auto& e : level)
      data.insert(data.end(), e.coefficients.begin(), e.coefficients.end());
  }
  if (header.version < 4 && !patches.deep.empty())
    return fail(error, "format version " + std::to_string(header.version) +
                           " cannot record deep patches (version 4 can)");
  const std::vector<uint8_t> deep_index = encode_deep_index(patches);
  std::vector<uint8_t> deep_data;
  for (const auto& e : patches.deep) {
    deep_data.insert(deep_data.end(), e.mask.begin(), e.mask.end());
    deep_data.insert(deep_data.end(), e.coefficients.begin(), e.coefficients.end());
  }
  const uint32_t count = section_count(header.version);
  ByteWriter pre;
  for (char c : kMagic) pre.u8(static_cast<uint8_t>(c));
  pre.u32(header.version);
  pre.u32(count);
  uint64_t offset = kPreamble + kTableEntry * count + 4;
  const std::pair<Section, const std::vector<uint8_t>*> all[] = {{kHeaderSection, &head},
                                                                 {kIndexSection, &index},
                                                                 {kDataSection, &data},
                                                                 {kDeepIndexSection, &deep_index},
                                                                 {kDeepDataSection, &deep_data}};
  const std::span sections(all, count);
  for (const auto& [kind, bytes] : sections) {
    pre.u32(kind);
    pre.u32(crc(*bytes));
    pre.u64(offset);
    pre.u64(bytes->size());
    offset += bytes->size();
  }
  std::vector<uint8_t> table = pre.take();
  ByteWriter table_crc;
  table_crc.u32(crc(table));
  const std::vector<uint8_t> tc = table_crc.take();

  const std::vector<uint8_t>* chunks[] = {&table, &tc,         &head,     &index,
                                          &data,  &deep_index, &deep_data};
  std::vector<std::span<const uint8_t>> order;
  for (size_t k = 0; k < 2 + count; ++k) order.emplace_back(*chunks[k]);
  return write_atomically(path, order, error);
}

ForestStore::~ForestStore() {
  if (mapping_) ::munmap(mapping_, size_);
}

std::unique_ptr<ForestStore> ForestStore::open(const std::string& path, std::string* error) {
  std::unique_ptr<ForestStore> s(new ForestStore());
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    fail(error, "cannot open " + path + ": " + std::strerror(errno));
    return nullptr;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    fail(error, path + " is not a regular file");
    return nullptr;
  }
  s->size_ = static_cast<size_t>(st.st_size);
  if (s->size_ > 0) {
    void* m = ::mmap(nullptr, s->size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (m == MAP_FAILED) {
      ::close(fd);
      fail(error, "cannot map " + path + ": " + std::strerror(errno));
      return nullptr;
    }
    s->mapping_ = m;
    s->data_ = static_cast<const uint8_t*>(m);
  }
  ::close(fd);
  std::string why;
  if (!s->parse(&why)) {
    fail(error, path + " is refused: " + why);
    return nullptr;
  }
  return s;
}

bool ForestStore::parse(std::string* error) {
  const std::span<const uint8_t> file(data_, size_);
  if (size_ < kPreamble || std::memcmp(data_, kMagic, sizeof kMagic) != 0) {
    return fail(error, "it is not a spherelet forest (bad magic)");
  }
  ByteReader pre(file.subspan(8, 8));
  const uint32_t version = pre.u32(), sections = pre.u32();
  if (version > ForestHeader::kVersion) {
    return fail(error, "it was written by a newer spherelet (format version " +
                           std::to_string(version) + "; this one reads " +
                           std::to_string(ForestHeader::kVersion) + ")");
  }
  if (version == 0 || sections != section_count(version))
    return fail(error, "its preamble is corrupt");
  const size_t table_end = kPreamble + kTableEntry * sections;
  if (size_ < table_end + 4) return fail(error, "it is truncated (no section table)");
  ByteReader tc(file.subspan(table_end, 4));
  if (tc.u32() != crc(file.first(table_end))) {
    return fail(error, "its section table fails its checksum (corrupt)");
  }
  ByteReader table(file.subspan(kPreamble, kTableEntry * sections));
  std::span<const uint8_t> parts[kMaxSections];
  for (uint32_t i = 0; i < sections; ++i) {
    const uint32_t kind = table.u32(), sum = table.u32();
    const uint64_t off = table.u64(), len = table.u64();
    if (kind != i + 1) return fail(error, "its section table is corrupt");
    if (off > size_ || len > size_ - off) {
      return fail(error, "it is truncated (section " + std::to_string(kind) + " ends past " +
                             std::to_string(size_) + " bytes)");
    }
    parts[i] = file.subspan(off, len);
    if (crc(parts[i]) != sum) {
      static const char* names[] = {"header", "index", "coefficient", "deep index", "deep patch"};
      return fail(error, std::string("its ") + names[i] + " section fails its checksum (corrupt)");
    }
  }
  if (!decode_header(parts[0], version, header_, error)) return false;
  header_.version = version;
  // The patch levels follow from the header exactly as PatchLayout makes them.
  const int L = header_.level;
  band_end_.assign(L + 1, -1);
  for (int end = L; end > 0; end -= header_.band) {
    const int start = std::max(0, end - header_.band);
    patch_levels_.insert(patch_levels_.begin(), start);
    band_end_[start] = end;
  }
  index_offset_.assign(L + 1, 0);
  index_entry_ = index_entry_size(version);
  const uint64_t roots = base_shape(header_.shape).root_count();
  uint64_t entries = 0;
  for (int a : patch_levels_) {
    index_offset_[a] = static_cast<size_t>(parts[1].data() - data_) + entries * index_entry_;
    entries += roots << (2 * a);
  }
  if (parts[1].size() != entries * index_entry_) return fail(error, "its index has the wrong size");
  data_offset_ = static_cast<size_t>(parts[2].data() - data_);
  // Every entry must point inside the coefficient section, and count no more gammas than its
  // band has new vertices inside the triangle (4^(b-a) - 1: 3 x 4^(l-1-a) edge midpoints at each
  // level l of (a, b]), so that decoding a patch never allocates what the file merely claims.
  ByteReader idx(parts[1]);
  for (int a : patch_levels_) {
    const uint64_t most = (uint64_t{1} << (2 * (band_end_[a] - a))) - 1;
    for (uint64_t i = 0; i < roots << (2 * a); ++i) {
      const uint64_t off = idx.u64();
      const uint32_t len = idx.u32();
      const uint32_t count = idx.u32();
      const float stop = idx.f32();
      const float applied = version >= 3 ? idx.f32() : 0.0f;
      if (off > parts[2].size() || len > parts[2].size() - off || !(stop >= 0) || !(applied >= 0)) {
        return fail(error, "its index points outside its coefficients (corrupt)");
      }
      if (count > most) return fail(error, "its index claims too many coefficients (corrupt)");
    }
  }
  if (version >= 4 && !parse_deep(parts[3], parts[4], error)) return false;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%08x%08x", crc(file.first(table_end)),
                crc(parts[2]) ^ crc(parts[1]));
  digest_ = hex;
  return true;
}

// Every deep entry: ids strictly increasing, each a face of the shape at a deep patch level no
// deeper than the header says, its bytes inside the section, and no more mask bytes and gammas
// than a patch of the deep band can have, so that decoding never allocates what the file claims.
bool ForestStore::parse_deep(std::span<const uint8_t> index, std::span<const uint8_t> data,
                             std::string* error) {
  if (index.size() % kDeepEntry != 0) return fail(error, "its deep index has the wrong size");
  deep_index_offset_ = static_cast<size_t>(index.data() - data_);
  deep_data_offset_ = static_cast<size_t>(data.data() - data_);
  deep_count_ = index.size() / kDeepEntry;
  const int L = header_.level, band = header_.deep_band;
  const uint64_t faces = ((uint64_t{1} << (2 * band)) - 1) / 3;  // levels a .. a + band - 1
  ByteReader r(index);
  uint64_t previous = 0;
  for (size_t i = 0; i < deep_count_; ++i) {
    const uint64_t raw = r.u64(), off = r.u64();
    const uint32_t mask = r.u32(), len = r.u32(), count = r.u32();
    const float stop = r.f32(), applied = r.f32();
    const TriangleId id = TriangleId::from_raw(raw);
    const int a = id.valid() ? id.level() : -1;
    if (!id.valid() || raw <= previous || a < L || a >= header_.deep_level || (a - L) % band != 0 ||
        id.root_index() >= base_shape(header_.shape).root_count())
      return fail(error, "its deep index names a face it cannot hold (corrupt)");
    if (off > data.size() || uint64_t{mask} + len > data.size() - off || !(stop >= 0) ||
        !(applied >= 0))
      return fail(error, "its deep index points outside its deep patches (corrupt)");
    if (mask > deep_mask_bytes(faces) || count > 3 * faces)
      return fail(error, "its deep index claims too large a patch (corrupt)");
    previous = raw;
  }
  return true;
}

std::optional<DeepPatchView> ForestStore::deep_patch(TriangleId id) const {
  if (deep_count_ == 0 || !id.valid()) return std::nullopt;
  const uint8_t* base = data_ + deep_index_offset_;
  auto raw_at = [&](size_t i) { return ByteReader({base + i * kDeepEntry, 8}).u64(); };
  size_t lo = 0, hi = deep_count_;
  while (lo < hi) {  // the first entry whose id is not below id
    const size_t mid = lo + (hi - lo) / 2;
    if (raw_at(mid) < id.raw()) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  if (lo == deep_count_ || raw_at(lo) != id.raw()) return std::nullopt;
  return deep_patch_entry(lo);
}

DeepPatchView ForestStore::deep_patch_entry(size_t i) const {
  assert(i < deep_count_);
  ByteReader e({data_ + deep_index_offset_ + i * kDeepEntry, kDeepEntry});
  DeepPatchView v;
  v.id = TriangleId::from_raw(e.u64());
  const uint64_t off = e.u64();
  const uint32_t mask = e.u32(), len = e.u32();
  v.coefficient_count = e.u32();
  v.stop_bound = e.f32();
  v.applied_bound = e.f32();
  v.mask = {data_ + deep_data_offset_ + off, mask};
  v.coefficients = {data_ + deep_data_offset_ + off + mask, len};
  return v;
}

bool ForestStore::is_patch_level(int level) const {
  return level >= 0 && level <= header_.level && band_end_[level] >= 0 && level < header_.level;
}

std::optional<PatchView> ForestStore::patch_coefficients(TriangleId id) const {
  if (!id.valid() || id.level() > header_.level || !is_patch_level(id.level())) return std::nullopt;
  if (id.root_index() >= base_shape(header_.shape).root_count()) return std::nullopt;
  const int a = id.level();
  ByteReader e({data_ + index_offset_[a] + id.index() * index_entry_, index_entry_});
  PatchView p;
  p.id = id;
  p.first_level = a + 1;
  p.last_level = band_end_[a];
  const uint64_t off = e.u64();
  const uint32_t len = e.u32();
  p.coefficient_count = e.u32();
  p.coefficients = {data_ + data_offset_ + off, len};
  return p;
}

std::optional<PatchView> ForestStore::patch(TriangleId id) const {
  std::optional<PatchView> p = patch_coefficients(id);
  if (!p) return p;
  // Whether refining further lowers the error, and to what, per child of the triangle: the
  // largest stop bound of the faces at the band's end under it (the contract's "for each child";
  // one byte a child, where one per face at the band's end cost a region stream a third of its
  // bytes). The finest band has none to offer from version 3 (nothing is finer).
  const int a = id.level();
  const int b = p->last_level;
  p->bound = applied_bound(id);
  if (b == header_.level && header_.bounds_against_source()) return p;
  const uint64_t per = uint64_t{1} << (2 * (b - a - 1));  // faces at b under one child
  p->child_bounds.resize(4);
  for (uint64_t c = 0; c < 4; ++c) {
    double worst = 0;
    for (uint64_t k = 0; k < per; ++k) {
      const uint64_t face = (id.index() * 4 + c) * per + k;
      worst = std::max(worst, stop_bound(TriangleId::from_index(b, face)));
    }
    p->child_bounds[c] = encode_bound(worst);
  }
  return p;
}

double ForestStore::stop_bound(TriangleId id) const {
  const int a = id.level();
  if (a == header_.level) {
    if (!header_.bounds_against_source()) return 0;
    return applied_bound(id.parent(patch_levels_.back()));
  }
  assert(is_patch_level(a));
  ByteReader e({data_ + index_offset_[a] + id.index() * index_entry_ + 16, 4});
  return e.f32();
}

double ForestStore::applied_bound(TriangleId id) const {
  const int a = id.level();
  assert(is_patch_level(a));
  if (header_.bounds_against_source()) {
    ByteReader e({data_ + index_offset_[a] + id.index() * index_entry_ + 20, 4});
    return e.f32();
  }
  // Before version 3: the largest stop bound of the faces the patch refines to.
  const int b = band_end_[a];
  const uint64_t per = uint64_t{1} << (2 * (b - a));
  double bound = 0;
  for (uint64_t c = 0; c < per; ++c) {
    bound = std::max(bound, stop_bound(TriangleId::from_index(b, id.index() * per + c)));
  }
  return bound;
}

bool load_coefficients(const ForestStore& store, const GeodesicForest& forest,
                       FlatVector<double>& c, std::string* error) {
  const ForestHeader& h = store.header();
  assert(h.shape == forest.shape_kind() && h.level == forest.level());
  const PatchLayout layout(forest, h.band);
  c.assign(forest.vertex_count(h.level), 0.0);
  std::copy(h.root_lambda.begin(), h.root_lambda.end(), c.begin());
  const uint32_t roots = forest.shape().root_count();
  for (int a : layout.patch_levels()) {
    for (uint64_t f = 0; f < roots * PatchLayout::faces_per_root(a); ++f) {
      const auto p = store.patch(TriangleId::from_index(a, f));
      if (!p) {
        if (error) *error = "the store lacks a patch of level " + std::to_string(a);
        return false;
      }
      std::string why;
      if (!apply_patch(layout, p->id, p->coefficients, p->coefficient_count, h.quantum, c, &why)) {
        if (error) *error = "patch " + p->id.to_string() + ": " + why;
        return false;
      }
    }
  }
  return true;
}

}  // namespace spherelet
