#pragma once

// From a sparse expansion to a dense forest: the bridge that measures sparse forests against the
// dense ones (errors of small expansions, the deep-refinement oracle's tests).

#include <span>

#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/sparse_transform.h"

namespace spherelet {

// The function a sparse expansion stands for, as finest-level scaling coefficients of a dense
// forest (vertex or face values): the dense synthesis of the coefficients with every absent one
// zero, where the present vertices and faces lift with the sparse transform's weights and the
// rest with the dense ones. At present vertices (leaf averages for face bases) it agrees with
// t.synthesise. For measuring errors of small expansions; the dense forest costs 4^level.
// REQUIRES (throws std::invalid_argument): same shape, dense.level() >= t.forest().level(),
// c.size() >= t.coefficient_count().
FlatVector<double> synthesise_on_dense(const SparseTransform& t, std::span<const double> c,
                                       const GeodesicForest& dense);

}  // namespace spherelet
