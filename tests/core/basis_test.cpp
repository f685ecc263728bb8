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

TEST(Basis, LiftingIntegralRulesHaveNamesAndUnknownOnesAreRefused) {
  EXPECT_EQ(all_lifting_integrals().size(), 3u);
  for (LiftingIntegrals r : all_lifting_integrals()) {
    EXPECT_EQ(parse_lifting_integrals(lifting_integrals_name(r)), r);
  }
  EXPECT_EQ(parse_lifting_integrals("local"), LiftingIntegrals::kLocal);
  EXPECT_EQ(parse_lifting_integrals("finest"), LiftingIntegrals::kFinest);
  EXPECT_FALSE(parse_lifting_integrals("Local"));
  EXPECT_FALSE(parse_lifting_integrals(""));
}

// The refined local rule has its name and is the third rule a forest file records, after the two
// of format version 2, in the order of the header's byte (docs/format.md, version 3).
TEST(Basis, TheRefinedLocalRuleIsNamedAndRecordedThird) {
  EXPECT_EQ(lifting_integrals_name(LiftingIntegrals::kLocalRefined), "local-refined");
  EXPECT_EQ(parse_lifting_integrals("local-refined"), LiftingIntegrals::kLocalRefined);
  EXPECT_FALSE(parse_lifting_integrals("local-3"));
  ASSERT_EQ(all_lifting_integrals().size(), 3u);
  EXPECT_EQ(all_lifting_integrals()[0], LiftingIntegrals::kFinest);
  EXPECT_EQ(all_lifting_integrals()[1], LiftingIntegrals::kLocal);
  EXPECT_EQ(all_lifting_integrals()[2], LiftingIntegrals::kLocalRefined);
  EXPECT_EQ(static_cast<int>(LiftingIntegrals::kLocalRefined), 2);  // the header's byte
}

}  // namespace
}  // namespace spherelet
