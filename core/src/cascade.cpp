#include "spherelet/core/cascade.h"

#include <cassert>

namespace spherelet {

FlatVector<double> cascade_scaling_function(const WaveletTransform& t, int j, size_t k, int level) {
  assert(j <= level && level <= t.forest().level() && k < t.coefficient_count(j));
  FlatVector<double> c(t.coefficient_count(level), 0.0);
  c[k] = 1;
  t.synthesise(c, j, level);
  return c;
}

FlatVector<double> cascade_wavelet(const WaveletTransform& t, int j, size_t m, int level) {
  assert(j < level && level <= t.forest().level());
  FlatVector<double> c(t.coefficient_count(level), 0.0);
  // Vertex gammas are stored at their vertex; face gammas after the level's lambdas.
  const size_t index = is_face_basis(t.basis()) ? t.coefficient_count(j) + m : m;
  assert(index < t.coefficient_count(j + 1));
  c[index] = 1;
  t.synthesise(c, j, level);
  return c;
}

}  // namespace spherelet
