#pragma once

// Readable names for parameterised tests (a named function: gtest's macro shadows a lambda's
// `info` parameter, which -Wshadow rejects).

#include <gtest/gtest.h>

#include <string>

#include "spherelet/core/base_shape.h"

namespace spherelet::testing_names {

inline std::string shape_param_name(const ::testing::TestParamInfo<ShapeKind>& param) {
  return std::string(shape_name(param.param));
}

}  // namespace spherelet::testing_names
