#pragma once

// The small singular systems of the Quadratic basis (section 3.4) and of the lifted Bio-Haar basis
// (section 3.6). Both ask for four weights s_k that reproduce the moments of {1, x^2, y^2, z^2}.
// On the sphere x^2 + y^2 + z^2 = 1, so the four equations are dependent ("singular but
// solvable") and the paper takes the solution of minimum l2 norm.
//
// Written relative to a reference site, the equations become
//   sum_k s_k = r0,    sum_k s_k D(i, k) = r(i)  for i = x^2, y^2, z^2,
// where each column of D and the vector r sum to zero over i (that is the dependency). The
// differences are small (of the order of the triangle size), which keeps the system well
// conditioned at deep levels where the raw moments of nearby sites are nearly equal.

#include <array>

namespace spherelet {

using MomentColumn = std::array<double, 3>;  // differences of the x^2, y^2, z^2 moments

// The minimum-norm solution of the system above. The constant row always holds exactly; where
// the squares cannot all be matched (moments that coincide by symmetry, as on the octahedron's
// roots) the squares are matched in the least-squares sense.
std::array<double, 4> min_norm_moment_weights(const std::array<MomentColumn, 4>& d, double r0,
                                              const MomentColumn& r);

}  // namespace spherelet
