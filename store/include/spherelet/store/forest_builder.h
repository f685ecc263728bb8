#pragma once

// Building a forest file's content from a function on the sphere: sample onto the dense forest
// (vertex bases: point values at the finest vertices, which is also the paper's one-point
// quadrature for the lifted ones), analyse, quantize the gammas to multiples of the quantum, cut
// them into patches (patch_layout.h) and compute each patch triangle's stop bound against the
// source (error_bound.h for what a client lacks, source_bound.h for what it draws).
//
// The full-resolution representation is the synthesis of the quantized coefficients: what a
// client holding every patch synthesises. The bounds hold against the source: f at the finest
// vertices and, when given, the source raster's own samples (docs/design.md, "The error bound").

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/source_bound.h"
#include "spherelet/core/source_refinement.h"
#include "spherelet/store/forest_store.h"

namespace spherelet {

// The deepest lifted Quadratic forest built with the refined lifting rule: its integrals come from
// a temporary forest 3 levels deeper, at most icosahedron level 9 (lifting_integrals.h).
inline constexpr int kRefinedLiftedQuadraticLevels = 6;

struct BuildOptions {
  ShapeKind shape = ShapeKind::kIcosahedron;
  Basis basis = Basis::kLiftedButterfly;
  // Forest files use the refined local rule by default: a client holding only some patches
  // computes the same lifting weights from triangle ids, as with kLocal, and the wavelets'
  // integrals vanish to 1 % of their mass at every level, where kLocal leaves lifted Quadratic's at
  // 65-79 % (issue 16; basis.h, docs/core.md). It needs format version 3.
  LiftingIntegrals lifting = LiftingIntegrals::kLocalRefined;
  int level = 10;
  int band = 3;
  double quantum = 1;  // in the source's units
  std::string units = "m";
  std::string source;
  // The body the source lies on and its mean radius in metres (ForestHeader::body; format 5).
  std::string body = "Earth";
  double radius = 6371008.8;
  // A regional forest's footprint (ForestHeader::footprint; format 6), none for the whole sphere.
  std::optional<LatLonBox> footprint;
  // Where its raster had no data (ForestHeader::holes), answered null.
  std::optional<HoleMask> holes;
  // The file format to build for (forest_store.h): from 3 the bounds hold against the source;
  // 2 gives a file as spherelet wrote it before, with bounds against the representation at its
  // vertices (for tests of how older files are served).
  uint32_t format_version = ForestHeader::kVersion;
  // Refinement below `level` to a tolerance against the source (source_refinement.h; format
  // version 4, which needs the source's samples): 0 for none, else T (at least the quantum), down
  // to max_level (level < max_level <= 29), in deep patches of deep_band levels.
  double tolerance = 0;
  int max_level = 0;
  int deep_band = 3;
};

struct BuiltForest {
  ForestHeader header;
  ForestPatches patches;
  std::unique_ptr<GeodesicForest> forest;
  FlatVector<double> representation;  // finest scaling coefficients of the synthesis
  // With a tolerance: what the refinement did (the faces per level, passes, time, memory).
  std::optional<SourceRefinementStats> refinement;
};

// The stages build_forest tells, in the order it runs them: kMeasuring from format version 3, the
// last three only when it refines below the base level. (The command's progress weighs each by
// its measured cost; a new stage goes into kAll too.)
namespace build_stage {
inline constexpr const char* kSubdividing = "subdividing";
inline constexpr const char* kSampling = "sampling";
inline constexpr const char* kAnalysing = "analysing";
inline constexpr const char* kCuttingPatches = "cutting patches";
inline constexpr const char* kBounding = "bounding";
inline constexpr const char* kSynthesising = "synthesising";
inline constexpr const char* kMeasuring = "measuring against the source";
inline constexpr const char* kRefining = "refining below the base level";
inline constexpr const char* kBoundingDeep = "bounding the base's faces against the deep levels";
inline constexpr const char* kCuttingDeepPatches = "cutting deep patches";
inline constexpr std::array<const char*, 10> kAll = {
    kSubdividing,  kSampling,  kAnalysing, kCuttingPatches, kBounding,
    kSynthesising, kMeasuring, kRefining,  kBoundingDeep,   kCuttingDeepPatches};
}  // namespace build_stage

// What build_forest says as it works: each stage as it starts (share 0) and, within the refinement
// below the base level, that stage again after each of its passes with the estimated share of it
// done (0 < share <= 1; SourceRefinementOptions::progress). From the calling thread.
using BuildProgressFn = std::function<void(const char* stage, double share)>;

// `progress` is told each stage as it starts (BuildProgressFn). The stages split over the cores
// (parallel.h), so f is called from several threads at once and must allow it (a pure function
// does); the result does not depend on the number of cores. Throws std::invalid_argument for
// options out of range (face bases are not served yet: their stop bounds are not implemented).
// `samples`: the source's own samples (a raster's), against which the bounds and the header's
// error summary are measured; without them, against f at the finest vertices alone.
BuiltForest build_forest(const BuildOptions& options, const SphereFunction& f,
                         const BuildProgressFn& progress = {},
                         const SourceSamples* samples = nullptr);

// A split build (docs/design.md, "Split builds"): only the refinement below the base level
// splits, so both need a tolerance and the source's samples, and throw std::invalid_argument
// without them, as build_forest does for bad options.
// - piece_count: the pieces the refinement splits into, which bound the parts.
// - build_part: the base's values as build_forest makes them (no patches or bounds), then the
//   pieces of share `part` of `parts` refined alone (SourceRefinement::refine_part: shares
//   balanced by the source's samples). Throws unless 1 <= part <= parts <= piece_count.
// - build_forest given every part's pieces joins them: the forest the single build makes, byte
//   for byte, whatever the number of parts. Throws when a piece is missing or given twice.
uint32_t piece_count(const BuildOptions& options);
std::vector<RefinedPiece> build_part(const BuildOptions& options, const SphereFunction& f,
                                     const SourceSamples& samples, uint32_t part, uint32_t parts,
                                     const BuildProgressFn& progress = {});
BuiltForest build_forest(const BuildOptions& options, const SphereFunction& f,
                         std::span<const RefinedPiece> pieces, const BuildProgressFn& progress,
                         const SourceSamples& samples);

}  // namespace spherelet
