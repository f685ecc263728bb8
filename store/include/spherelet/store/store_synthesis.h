#pragma once

// Point synthesis straight from a forest store (forest_store.h), without a dense forest, a dense
// transform or a dense coefficient array: what a server needs to answer /v1/elevation in memory
// proportional to the file, not to 4^level.
//
// The answer is core's point synthesis walker (point_synthesis.h's PointSynthesis) reading the
// store's coefficients through StoreGammas: the gammas come from the store's patches, decoded on
// demand (the few on the point's path) into a small bounded cache shared by all threads. It equals
// the dense synthesis of the store's coefficients (load_coefficients) to rounding.
//
// Bases: the unlifted vertex bases (Lazy, Linear, Quadratic, Butterfly), and the lifted ones
// (lifted Linear, Quadratic, Butterfly) when the store records a local lifting rule (basis.h's
// LiftingIntegrals::kLocal or kLocalRefined, the default of spherelet build), whose weights the
// walker takes from ids (lifting_integrals.h for the refined one). The paper's rule (kFinest)
// takes its integrals from the whole forest down to level L; supports() says false for it, and the
// service keeps a dense synthesis for such a (version 1) file.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <vector>

#include "spherelet/core/basis.h"
#include "spherelet/core/point_synthesis.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/triangle_id.h"
#include "spherelet/core/vec3.h"
#include "spherelet/store/forest_store.h"

namespace spherelet {

// The dequantized gammas of a store's patches, by the face of level l-1 that owns the vertex new
// at level l and the edge it is the midpoint of (patch_layout.h's ownership). Decoded patches are
// kept in a direct-mapped cache of `slots` entries (rounded up to a power of two; a few hundred
// bytes each). Thread-safe.
class StoreGammas final : public CoefficientSource {
 public:
  // REQUIRES: the store outlives this; slots >= 1.
  explicit StoreGammas(const ForestStore& store, size_t slots = 1024);

  // gamma of the vertex new at level owner.level() + 1 on edge `edge` of `owner`, which must own
  // it. Throws std::runtime_error when its patch does not decode or has the wrong count (a
  // damaged file that passed its checksums).
  double gamma(TriangleId owner, int edge) const;

  // CoefficientSource: the header's root lambdas, and gamma().
  double base_lambda(uint32_t k) const override;
  double vertex_gamma(TriangleId owner, int edge) const override { return gamma(owner, edge); }

  // Patches decoded since construction (misses of the cache), for tests and benchmarks.
  size_t decoded_count() const;
  size_t memory_bytes() const;

 private:
  struct Decoded {
    TriangleId id;
    std::vector<double> value;  // 3 per face of each level of the band, by level, face, edge
  };
  std::shared_ptr<const Decoded> decode(TriangleId patch) const;

  const ForestStore* store_;
  std::vector<int> patch_level_of_;  // per wavelet level l = 1..L: the patch level holding it
  mutable std::mutex mutex_;
  int bits_ = 0;  // log2(slots)
  mutable std::vector<std::shared_ptr<const Decoded>> slot_;
  mutable size_t decoded_ = 0;
};

class StoreSynthesis {
 public:
  // True for what this class synthesises: the vertex bases, lifted ones with a local rule.
  static bool supports(Basis basis, LiftingIntegrals lifting);

  // The store outlives this. Throws std::invalid_argument unless supports() its header's basis
  // and lifting rule.
  explicit StoreSynthesis(const ForestStore& store, size_t cache_slots = 1024);

  // synthesise_at(transform, dense coefficients of the store, p, cut_level): the value at p with
  // every gamma new at levels > cut_level taken as zero. nullopt outside the shape or for a
  // non-finite point. Throws std::invalid_argument for cut_level outside 0..L, std::runtime_error
  // for a patch that does not decode. Thread-safe.
  std::optional<double> value_at(LatLon p, int cut_level) const;
  std::optional<double> value_at(const Vec3& p, int cut_level) const;
  // lambda at t's level at its three corners, with the gammas above cut_level zero
  // (PointSynthesis::corner_values). REQUIRES: t a triangle of the shape at a level <= L.
  std::array<double, 3> corner_values(TriangleId t, int cut_level) const;
  // The same for each of `tops`, all of one level, in one walk (PointSynthesis's batch
  // corner_values). REQUIRES: as there.
  std::vector<std::array<double, 3>> corner_values(std::span<const TriangleId> tops,
                                                   int cut_level) const;

  const StoreGammas& gammas() const { return gammas_; }

 private:
  StoreGammas gammas_;
  PointSynthesis walk_;
};

}  // namespace spherelet
