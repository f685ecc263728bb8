#pragma once

// ForestStore: a built forest on disk, memory-mapped for serving (format: docs/format.md).
//
// The file holds a header (shape, basis, levels, quantum, units, source, value range, the error of
// the representation against its source raster), the root scaling coefficients, one index entry
// per patch triangle (where its bytes are, how many coefficients it has, its error bound), and the
// packed coefficients (coefficient_codec.h). Every section carries a CRC-32; opening checks them
// all, so a truncated, corrupt or future-version file is refused with a message that says which.
//
// Files are written atomically (temporary file, fsync, rename) and deterministically: the same
// input and options give the same bytes, so replicas serve the same ETags.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/basis.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/hole_mask.h"
#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/region.h"
#include "spherelet/core/triangle_id.h"

namespace spherelet {

struct ErrorSummary {
  double max = 0, rms = 0, relative_l1 = 0;
};

struct ForestHeader {
  // 3: bounds against the source raster (source_bound.h), the tolerance, and each patch's bound
  // once applied in its index entry, and the lifting rule's third value, kLocalRefined (a version-2
  // file holds kFinest or kLocal only). 2: the header records the lifting rule. Version 1 files are
  // read as kFinest, the rule every spherelet used before the choice existed (docs/format.md,
  // "Evolving"). Versions 1 and 2 are still read and written (their bounds are against the
  // representation itself).
  // 4: the deep patches below the base level L (deep_patch.h; source_refinement.h), the deep band
  // and level, and the base's own tolerance beside the whole forest's.
  // 5: the body the forest lies on and its radius (from the raster's CRS; version 4 and older
  // files are read as the earth's).
  // 6: the footprint of a regional forest (none for a global one, and for older files).
  static constexpr uint32_t kVersion = 6;
  uint32_t version = kVersion;
  ShapeKind shape = ShapeKind::kIcosahedron;
  Basis basis = Basis::kLiftedButterfly;
  // How the lifted bases' weights were computed (basis.h): everything that synthesises the file's
  // coefficients must use the same rule to get the same surface.
  LiftingIntegrals lifting = LiftingIntegrals::kLocal;
  int level = 0;       // finest level L
  int band = 3;        // levels per patch (patch_layout.h)
  double quantum = 1;  // gamma = q * quantum
  std::string units = "m";
  std::string source;                   // what was read, and how
  double min_value = 0, max_value = 0;  // of the representation at its finest vertices
  ErrorSummary representation_error;    // against the source raster at its own samples
  // Version 3: every stored bound holds against the source (at its samples and at the finest
  // vertices); the tolerance T is the largest bound at the finest level, what a client holding
  // everything draws. `source_samples`: how many samples the bounds were measured at (0: only the
  // source's values at the finest vertices were known).
  double tolerance = 0;
  uint64_t source_samples = 0;
  // Version 4: below L the forest is refined to the tolerance where the source needs it, in deep
  // patches of `deep_band` levels from L, down to `deep_level` (L when nothing is refined; level
  // stays the base level L). `base_tolerance`: what a client that holds no deep patch draws, the
  // largest bound at level L before the deep vertices are counted (the stored base bounds hold with
  // any deep patches held, and can be larger); `tolerance` is then the whole forest's, with every
  // deep patch.
  int deep_band = 3;
  int deep_level = 0;
  double base_tolerance = 0;
  uint64_t coefficient_count = 0;   // gammas in all patches
  uint64_t nonzero_count = 0;       // of which non-zero after quantization
  std::vector<double> root_lambda;  // lambda_0: one per base vertex (or root face)
  // Version 5: the celestial body and its mean radius in metres, on which every distance and
  // ground size of the forest is measured (ingest/body.h); the earth for older files.
  std::string body = "Earth";
  double radius = 6371008.8;
  // Version 6: where a regional forest has data, the box of its raster's sample centres
  // (docs/design.md, "Regional forests"); none for a forest of the whole sphere. Outside it nothing
  // is served: the forest's values there only continue its edge, so that the wavelets see no step.
  std::optional<LatLonBox> footprint;
  // Version 6, a regional forest only: where its raster had no data, answered null (none when it
  // had no hole).
  std::optional<HoleMask> holes;

  // Whether the bounds hold against the source raster (version 3) or against the representation.
  bool bounds_against_source() const { return version >= 3; }
  // Whether the forest has levels below L (version 4).
  bool has_deep_levels() const { return version >= 4 && deep_level > level; }
};

// One patch as stored: views into the mapped file, valid while the store lives.
struct PatchView {
  TriangleId id;
  int first_level = 0, last_level = 0;  // the gammas of levels first..last (first = level + 1)
  uint32_t coefficient_count = 0;       // n for decode_coefficients
  std::span<const uint8_t> coefficients;
  // The error bound in this triangle once the patch is applied (with all that the region rule
  // sends with it), and for each of its four children in quadtree order the largest stop bound of
  // the faces at last_level under it, as bound codes (encode_bound below); none at the finest
  // band of a forest with bounds against the source.
  double bound = 0;
  std::vector<uint8_t> child_bounds;
};

// Bounds travel as one byte: 0 is exactly 0, code 1 <= c <= 254 stands for 2^((c - 128) / 8)
// (in the forest's units), 255 for unbounded; encoding rounds up, so a decoded bound is never
// below the true one.
uint8_t encode_bound(double bound);
double decode_bound(uint8_t code);

// What a build hands to write_forest: the header, and for each patch level (PatchLayout order)
// one entry per face of that level in quadtree order: its packed coefficients and stop bound.
struct ForestPatches {
  struct Entry {
    std::vector<uint8_t> coefficients;  // coefficient_codec.h
    uint32_t coefficient_count = 0;
    float stop_bound = 0;
    // Version 3: the bound in the triangle once this patch is applied (the largest stop bound of
    // the faces it refines to; at the finest band, of the finest faces).
    float applied_bound = 0;
  };
  std::vector<int> patch_levels;
  std::vector<std::vector<Entry>> entries;  // per patch level
  // Version 4: the deep patches (deep_patch.h), in increasing order of their ids' raw values.
  struct DeepEntry {
    TriangleId id;
    std::vector<uint8_t> mask;
    std::vector<uint8_t> coefficients;  // coefficient_codec.h
    uint32_t coefficient_count = 0;
    float stop_bound =
        0;  // the bound in id when a client draws it flat (holds no deep patch of it)
    float applied_bound = 0;  // the bound in id once this patch is applied and none finer
  };
  std::vector<DeepEntry> deep;
};

// One deep patch as stored: views into the mapped file, valid while the store lives.
struct DeepPatchView {
  TriangleId id;
  std::span<const uint8_t> mask, coefficients;
  uint32_t coefficient_count = 0;
  double stop_bound = 0, applied_bound = 0;
};

// Writes the forest atomically: a temporary `.NAME.XXXXXX` beside `path` (flock-ed while named;
// first removes those of killed writers), fsync, rename, fsync of the folder. On failure: false,
// one sentence in *error, any old file intact. Writes format header.version: kVersion, or 1
// (what older readers take) if the lifting rule is kFinest, which version 1 implies.
bool write_forest(const std::string& path, const ForestHeader& header, const ForestPatches& patches,
                  std::string* error);

class ForestStore {
 public:
  // Maps and checks `path`. Nullopt with one sentence in *error if it cannot be read, is not a
  // spherelet forest, is from a future version, is truncated or fails a checksum.
  static std::unique_ptr<ForestStore> open(const std::string& path, std::string* error);
  ~ForestStore();
  ForestStore(const ForestStore&) = delete;
  ForestStore& operator=(const ForestStore&) = delete;

  const ForestHeader& header() const { return header_; }
  // A short hex digest of the whole file: the forest's version for ETags.
  const std::string& digest() const { return digest_; }
  size_t file_size() const { return size_; }

  // Patch levels coarse to fine, as in PatchLayout.
  const std::vector<int>& patch_levels() const { return patch_levels_; }
  bool is_patch_level(int level) const;
  // The patch of `id`; nullopt if id is not a face of this forest's shape at a patch level.
  std::optional<PatchView> patch(TriangleId id) const;
  // The same without the bounds (bound 0, child_bounds empty): what synthesis needs, without
  // reading and encoding 4^band stop bounds per patch.
  std::optional<PatchView> patch_coefficients(TriangleId id) const;
  // The error bound in `id` (a face at a patch level, or at level L) when a client holds every
  // coefficient of the bands above it near it and nothing finer: the "stop" bound of the region
  // rule. At level L: 0 before version 3 (the representation itself), from version 3 the bound
  // once the finest band's patch holding it is applied. REQUIRES: id a face of the shape at a
  // patch level or L.
  double stop_bound(TriangleId id) const;
  // The bound in `id` (a face at a patch level) once its patch is applied: the largest stop bound
  // of the faces it refines to. REQUIRES: as stop_bound, below L.
  double applied_bound(TriangleId id) const;

  // Version 4: the deep patch of `id`, nullopt when there is none (id not subdivided below L, or
  // not at a deep patch level L + k deep_band). Any id may be asked.
  std::optional<DeepPatchView> deep_patch(TriangleId id) const;
  size_t deep_patch_count() const { return deep_count_; }
  // The i-th deep patch in the order of their ids' raw values. REQUIRES: i < deep_patch_count().
  DeepPatchView deep_patch_entry(size_t i) const;

 private:
  ForestStore() = default;
  bool parse(std::string* error);
  bool parse_deep(std::span<const uint8_t> index, std::span<const uint8_t> data,
                  std::string* error);

  ForestHeader header_;
  std::string digest_;
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
  std::vector<int> patch_levels_;
  std::vector<int> band_end_;         // per level 0..L: last level of its band, or -1
  std::vector<size_t> index_offset_;  // per level 0..L: byte offset of its index entries, or 0
  size_t index_entry_ = 20;           // bytes per index entry: 20, from version 3 24
  size_t data_offset_ = 0;
  size_t deep_index_offset_ = 0, deep_count_ = 0, deep_data_offset_ = 0;
  void* mapping_ = nullptr;
};

// The dense coefficient array (prefix layout) a store holds: the root lambdas and every patch's
// dequantized gammas. False with a reason if a patch does not decode. The service and the tests
// both start from it, so that they mean the same surface. REQUIRES: the store's shape and level
// are the forest's.
bool load_coefficients(const ForestStore& store, const GeodesicForest& forest,
                       FlatVector<double>& c, std::string* error);

}  // namespace spherelet
