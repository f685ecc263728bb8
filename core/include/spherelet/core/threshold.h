#pragma once

// Thresholding as in section 5: the bases are normalised in L-infinity, so L2 thresholding
// against a user tolerance eps becomes
//   |gamma_{j,m}| * sqrt(supp(psi_{j,m})) < eps * (max f - min f)   =>   gamma_{j,m} := 0.
// supp(psi) is taken as the area of the level-j faces the wavelet is built on: the two faces
// sharing the edge of a vertex wavelet, the parent face of a face wavelet.

#include <cstddef>
#include <cstdint>
#include <span>

#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {

// Section 5's rule weighs |gamma| by sqrt(supp psi), the wavelet's L2 norm (L-infinity normalised
// bases); kL1 weighs it by supp(psi) / sqrt(s), the wavelet's l1 norm up to a constant, with s the
// mean support of the finest wavelets so that both rules agree there. Dropping a wavelet changes
// the l1 error by about |gamma| times its l1 norm, so kL1 keeps what costs the l1 error most, and
// more coarse coefficients than kL2 (twice as much weight per level coarser).
enum class ThresholdRule : uint8_t { kL2, kL1 };

struct ThresholdCount {
  size_t kept = 0;   // nonzero wavelet coefficients left, plus the root scaling coefficients
  size_t total = 0;  // all coefficients
};

// sqrt(supp(psi)) for every wavelet coefficient of an expansion to `level`, computed once, so
// that trying many thresholds is one streaming pass each.
class Thresholder {
 public:
  // REQUIRES: 0 <= level <= t.forest().level(); t outlives the thresholder.
  Thresholder(const WaveletTransform& t, int level, ThresholdRule rule = ThresholdRule::kL2);

  // Zeroes the small gammas of an analysed array c (at least coefficient_count(level) long).
  ThresholdCount apply(std::span<double> c, double eps, double range) const;

 private:
  size_t roots_;
  FlatVector<double> root_support_;  // indexed like the coefficients from roots_ on
};

// One-off convenience: Thresholder(t, level).apply(c, eps, range).
ThresholdCount apply_threshold(const WaveletTransform& t, std::span<double> c, int level,
                               double eps, double range);

}  // namespace spherelet
