#pragma once

// Readable names for parameterised tests (a named function: gtest's macro shadows a lambda's
// `info` parameter, which -Wshadow rejects).

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <tuple>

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

using BasisOnShape = std::tuple<Basis, ShapeKind>;

// "lifted-butterfly" on the icosahedron -> "lifted_butterfly_icosahedron".
inline std::string basis_on_shape_name(const ::testing::TestParamInfo<BasisOnShape>& param) {
  std::string name = std::string(basis_name(std::get<0>(param.param))) + "_" +
                     std::string(shape_name(std::get<1>(param.param)));
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

}  // namespace spherelet::testing_names
