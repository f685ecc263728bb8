#include "spherelet/experiments/earth.h"

#include <gtest/gtest.h>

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
