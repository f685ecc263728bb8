#pragma once

// The predictions of the vertex bases (section 3.4): the value at a new vertex m, the midpoint of
// an edge (v1, v2), from its coarse neighbours, Figure 5's sites v1, v2, f1, f2, e1..e4 in this
// order. One home for the weights and for the order of the sums: the dense transform
// (vertex_transform.h), the sparse transform (sparse_transform.h) and point synthesis
// (point_synthesis.h) all predict through these, so the three agree to the last bit.

#include <array>
#include <cstdint>

#include "spherelet/core/basis.h"
#include "spherelet/core/vec3.h"

namespace spherelet {

// Linear: the hat functions' midpoint rule, 1/2 at each end of the edge.
inline double linear_prediction(double v1, double v2) {
  return 0.5 * (v1 + v2);
}

// Butterfly (after Dyn et al.): 1/2 at the edge's ends, 1/8 at the two opposite corners, -1/16
// at the four far corners, summed by group.
inline constexpr std::array<double, 8> kButterflyWeights = {0.5,     0.5,     0.125,   0.125,
                                                            -0.0625, -0.0625, -0.0625, -0.0625};
inline double butterfly_prediction(double v1, double v2, double f1, double f2, double e1, double e2,
                                   double e3, double e4) {
  const double near = v1 + v2;
  const double opposite = f1 + f2;
  const double far = e1 + e2 + e3 + e4;
  return 0.5 * near + 0.125 * opposite - 0.0625 * far;
}

// Quadratic: weights solved per vertex so that constants are reproduced and x^2, y^2, z^2 in the
// least-squares sense (moment_system.h), from the sites v1, v2, f1 and f2 (or its replacement).
inline double quadratic_prediction(const std::array<double, 4>& w, double v1, double v2, double f1,
                                   double f2) {
  return w[0] * v1 + w[1] * v2 + w[2] * f1 + w[3] * f2;
}
// The weights at m from the positions of its four sites. The moments are written relative to m,
// x_p^2 - x_m^2 = (x_p - x_m)(x_p + x_m), without the cancellation of squaring first.
std::array<double, 4> quadratic_weights(const Vec3& m, const std::array<Vec3, 4>& site);

// A prediction with its sites chosen (after the hemisphere's boundary rules, section 4.2):
// `count` sites, site k being the stencil's site raw[k], with weight[k].
struct SitePrediction {
  Predictor kind = Predictor::kLazy;
  int count = 0;
  std::array<uint8_t, 8> raw{};
  std::array<double, 8> weight{};
};

// sum_k weight[k] value[k], in the order of the functions above. `value[k]` is the value at
// prediction site k.
inline double predicted_value(const SitePrediction& p, const std::array<double, 8>& v) {
  switch (p.kind) {
    case Predictor::kLazy:
      return 0;
    case Predictor::kLinear:
      return linear_prediction(v[0], v[1]);
    case Predictor::kQuadratic:
      return quadratic_prediction({p.weight[0], p.weight[1], p.weight[2], p.weight[3]}, v[0], v[1],
                                  v[2], v[3]);
    case Predictor::kButterfly:
      return butterfly_prediction(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]);
  }
  return 0;
}

// The number of sites a predictor reads: 0 (Lazy), 2 (Linear), 4 (Quadratic), 8 (Butterfly).
constexpr int prediction_sites(Predictor kind) {
  switch (kind) {
    case Predictor::kLinear:
      return 2;
    case Predictor::kQuadratic:
      return 4;
    case Predictor::kButterfly:
      return 8;
    case Predictor::kLazy:
      break;
  }
  return 0;
}

}  // namespace spherelet
