#include "spherelet/experiments/earth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

namespace spherelet::experiments {
namespace {

const char* kEtopo60 = "NETCDF:\"/usr/share/ferret-vis/data/etopo60.cdf\":ROSE";

TEST(Earth, LiftingLowersTheCoefficientCountOfEveryBasisOnRealRelief) {
  EarthOptions o;
  o.raster = kEtopo60;
  o.level = 6;
  o.halve_resolution = false;
  o.max_exponent = 14;
  o.picture_coefficients = {};
  const EarthResult r = run_earth(o);
  ASSERT_EQ(r.rows.size(), 8u);
  EXPECT_EQ(r.points.size(), 8u * 15u);
  auto at7 = [&](Basis b) {
    for (const auto& row : r.rows) {
      if (row.basis == b) return row.at_7_percent;
    }
    return 0.0;
  };
  for (auto [plain, lifted] : {std::pair{Basis::kLinear, Basis::kLiftedLinear},
                               {Basis::kButterfly, Basis::kLiftedButterfly},
                               {Basis::kBioHaar, Basis::kLiftedBioHaar}}) {
    ASSERT_GT(at7(plain), 0) << basis_name(plain);
    ASSERT_GT(at7(lifted), 0) << basis_name(lifted);
    EXPECT_LT(at7(lifted), at7(plain)) << basis_name(lifted);
  }
  EXPECT_NE(r.raster.find("360 x 180"), std::string::npos) << r.raster;
}

TEST(Earth, PicturesKeepTheAskedNumberOfCoefficientsAndShowOceansAndLand) {
  EarthOptions o;
  o.raster = kEtopo60;
  o.level = 6;
  o.halve_resolution = false;
  o.bases = {Basis::kButterfly};
  o.max_exponent = 4;
  o.picture_coefficients = {2000};
  o.picture_width = 144;
  const EarthResult r = run_earth(o);
  ASSERT_EQ(r.pictures.size(), 1u);
  const auto& p = r.pictures[0];
  EXPECT_NEAR(static_cast<double>(p.point.coefficients), 2000.0, 100.0);
  ASSERT_EQ(p.metres.size(), 144u * 72u);
  EXPECT_LT(*std::min_element(p.metres.begin(), p.metres.end()), -4000);  // deep ocean
  EXPECT_GT(*std::max_element(p.metres.begin(), p.metres.end()), 3000);   // mountains
  // Row 36 of 72 is the equator's south side; column 0 is at 179.5 W: the Pacific.
  EXPECT_LT(p.metres[36 * 144 + 0], 0);
  EXPECT_GT(p.point.error.relative_l1, 0);
}

TEST(Earth, ARasterThatIsNotThereIsRefusedWithItsName) {
  EarthOptions o;
  o.raster = "/nonexistent/relief.tif";
  try {
    run_earth(o);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/relief.tif"), std::string::npos);
  }
}

}  // namespace
}  // namespace spherelet::experiments
