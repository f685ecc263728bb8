#pragma once

// Thresholding as in section 5: the bases are normalised in L-infinity, so L2 thresholding
// against a user tolerance eps becomes
//   |gamma_{j,m}| * sqrt(supp(psi_{j,m})) < eps * (max f - min f)   =>   gamma_{j,m} := 0.
// supp(psi) is taken as the area of the level-j faces the wavelet is built on: the two faces
// sharing the edge of a vertex wavelet, the parent face of a face wavelet.

#include <cstddef>
#include <span>

#include "spherelet/core/wavelet_transform.h"

namespace spherelet {

struct ThresholdCount {
  size_t kept = 0;   // nonzero wavelet coefficients left, plus the root scaling coefficients
  size_t total = 0;  // all coefficients
};

// Zeroes the small gammas of an analysed array c of level `level` in place.
ThresholdCount apply_threshold(const WaveletTransform& t, std::span<double> c, int level,
                               double eps, double range);

}  // namespace spherelet
