#include "spherelet/core/prediction.h"

#include "spherelet/core/moment_system.h"

namespace spherelet {

std::array<double, 4> quadratic_weights(const Vec3& m, const std::array<Vec3, 4>& site) {
  std::array<MomentColumn, 4> d;
  for (int k = 0; k < 4; ++k) {
    const Vec3& p = site[k];
    d[k] = {(p.x - m.x) * (p.x + m.x), (p.y - m.y) * (p.y + m.y), (p.z - m.z) * (p.z + m.z)};
  }
  return min_norm_moment_weights(d, 1.0, {0, 0, 0});
}

}  // namespace spherelet
