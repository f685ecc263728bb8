#include "spherelet/core/basis.h"

#include <gtest/gtest.h>

namespace spherelet {
namespace {

TEST(Basis, NineBasesWithTheDesignNames) {
  EXPECT_EQ(all_bases().size(), 9u);
  for (Basis b : all_bases()) EXPECT_EQ(parse_basis(basis_name(b)), b);
  EXPECT_EQ(parse_basis("lifted-butterfly"), Basis::kLiftedButterfly);
  EXPECT_EQ(parse_basis("bio-haar"), Basis::kBioHaar);
}

TEST(Basis, UnknownNamesAreRefused) {
  EXPECT_FALSE(parse_basis(""));
  EXPECT_FALSE(parse_basis("Linear"));
  EXPECT_FALSE(parse_basis("lifted-lazy"));
  EXPECT_FALSE(parse_basis("butterfly "));
}

TEST(Basis, FamiliesAndLifting) {
  EXPECT_TRUE(is_face_basis(Basis::kBioHaar));
  EXPECT_TRUE(is_face_basis(Basis::kLiftedBioHaar));
  EXPECT_TRUE(is_vertex_basis(Basis::kLazy));
  EXPECT_TRUE(is_lifted(Basis::kLiftedQuadratic));
  EXPECT_FALSE(is_lifted(Basis::kQuadratic));
  EXPECT_EQ(predictor(Basis::kLiftedButterfly), Predictor::kButterfly);
  EXPECT_EQ(predictor(Basis::kLinear), Predictor::kLinear);
  EXPECT_EQ(predictor(Basis::kLazy), Predictor::kLazy);
}

}  // namespace
}  // namespace spherelet
