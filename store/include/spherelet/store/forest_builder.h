#pragma once

// Building a forest file's content from a function on the sphere: sample onto the dense forest
// (vertex bases: point values at the finest vertices, which is also the paper's one-point
// quadrature for the lifted ones; face bases: area averages by quadrature.h's face rule), analyse,
// quantize the gammas to multiples of the quantum, cut them into patches (patch_layout.h) and
// compute each patch triangle's stop bound (error_bound.h).
//
// The full-resolution representation is the synthesis of the quantized coefficients: that is what
// a client holding every patch synthesises, so the promise of DESIGN.md is exact from the file
// alone; the quantization's own error is part of the representation error against the source,
// measured by the caller (it knows the source's samples) and published in the header.

#include <functional>
#include <memory>
#include <string>

#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/store/forest_store.h"

namespace spherelet {

struct BuildOptions {
  ShapeKind shape = ShapeKind::kIcosahedron;
  Basis basis = Basis::kLiftedButterfly;
  // Forest files use the local rule by default: a client holding only some patches computes the
  // same lifting weights from triangle ids (basis.h, docs/core.md).
  LiftingIntegrals lifting = LiftingIntegrals::kLocal;
  int level = 10;
  int band = 3;
  double quantum = 1;  // in the source's units
  std::string units = "m";
  std::string source;
};

struct BuiltForest {
  ForestHeader header;
  ForestPatches patches;
  std::unique_ptr<GeodesicForest> forest;
  FlatVector<double> representation;  // finest scaling coefficients of the synthesis
};

// `progress(stage)` is told each stage as it starts. The stages split over the cores
// (parallel.h), so f is called from several threads at once and must allow it (a pure function
// does); the result does not depend on the number of cores. Throws std::invalid_argument for
// options out of range (face bases are not served yet: their stop bounds are not implemented).
BuiltForest build_forest(const BuildOptions& options, const SphereFunction& f,
                         const std::function<void(const char*)>& progress = {});

}  // namespace spherelet
