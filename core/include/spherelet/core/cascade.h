#pragma once

// The cascade algorithm (section 3.7): a single scaling function or wavelet, synthesised from one
// unit coefficient down to a finer level, for pictures and for tests of the bases' properties.

#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {

// phi_{j,k} sampled as lambda_{level,.}: vertex values or face averages.
// REQUIRES: j <= level <= forest level, k < coefficient_count(j).
FlatVector<double> cascade_scaling_function(const WaveletTransform& t, int j, size_t k, int level);

// psi_{j,m} as lambda_{level,.}. For vertex bases m is the vertex new at level j+1
// (vertex_count(j) <= m < vertex_count(j+1)); for face bases m = 3 f + (child - 1) for face f of
// level j and child 1..3. REQUIRES: j < level <= forest level.
FlatVector<double> cascade_wavelet(const WaveletTransform& t, int j, size_t m, int level);

}  // namespace spherelet
