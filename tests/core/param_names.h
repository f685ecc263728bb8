#pragma once

// Readable names for parameterised tests (a named function: gtest's macro shadows a lambda's
// `info` parameter, which -Wshadow rejects).

#include <gtest/gtest.h>

#include <string>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/basis.h"

namespace spherelet::testing_names {

inline std::string shape_param_name(const ::testing::TestParamInfo<ShapeKind>& param) {
  return std::string(shape_name(param.param));
}

// "lifted-butterfly" -> "lifted_butterfly": test names take letters, digits and underscores.
inline std::string basis_param_name(const ::testing::TestParamInfo<Basis>& param) {
  std::string name(basis_name(param.param));
  for (char& c : name) c = c == '-' ? '_' : c;
  return name;
}

}  // namespace spherelet::testing_names
