#include "spherelet/experiments/earth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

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

// Figure 11 (middle): the oracle one level deeper follows the dense curve (the paper: "the curves
// are identical"), and its own memory follows what it keeps.
TEST(Earth, DeepRefinementFollowsTheDenseCurveWithMemoryThatFollowsTheOutput) {
  EarthOptions o;
  o.raster = kEtopo60;
  o.level = 6;
  o.halve_resolution = false;
  o.bases = {Basis::kLiftedButterfly};
  o.max_exponent = 8;
  o.picture_coefficients = {};
  o.deep_level = 7;
  o.deep_max_exponent = 8;
  const EarthResult r = run_earth(o);
  ASSERT_EQ(r.deep.size(), 9u);
  for (size_t i = 1; i < r.deep.size(); ++i) {
    const auto &a = r.deep[i - 1], &b = r.deep[i];
    EXPECT_LE(a.point.coefficients, b.point.coefficients) << i;
    EXPECT_LE(a.stats.peak_bytes, b.stats.peak_bytes) << i;
    EXPECT_EQ(b.stats.visited, a.stats.visited);  // every triangle, whatever the threshold
  }
  std::vector<CurvePoint> deep;
  for (const auto& d : r.deep) deep.push_back(d.point);
  for (double e : {0.3, 0.2, 0.1}) {
    const double dense = coefficients_for_error(r.points, e);
    const double oracle = coefficients_for_error(deep, e);
    ASSERT_GT(dense, 0) << e;
    ASSERT_GT(oracle, 0) << e;
    EXPECT_LT(oracle, 1.25 * dense) << e;
    EXPECT_GT(oracle, 0.8 * dense) << e;
  }
  const std::string csv = deep_refinement_csv(r, o);
  EXPECT_EQ(csv.rfind("curve,basis,threshold_exponent,coefficients,relative_l1", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 9 + 9);
  EXPECT_NE(csv.find("lifted-butterfly oracle to level 7,lifted-butterfly,8,"), std::string::npos);
  EXPECT_NE(csv.find("lifted-butterfly dense to level 6 from level-7 samples,lifted-butterfly,8,"),
            std::string::npos);
}

// Sampled at the expansion's level, the deep-refinement CSV says so in the dense curve's name.
TEST(Earth, DeepRefinementCsvNamesTheDenseCurvesSamples) {
  EarthOptions o;
  o.raster = kEtopo60;
  o.level = 3;
  o.halve_resolution = false;
  o.bases = {Basis::kLiftedButterfly};
  o.max_exponent = 2;
  o.picture_coefficients = {};
  o.deep_level = 4;
  o.deep_max_exponent = 2;
  o.curve.sampling = Sampling::kExpansionLevel;
  o.curve.lifting = LiftingIntegrals::kLocal;
  const std::string csv = deep_refinement_csv(run_earth(o), o);
  EXPECT_NE(csv.find("lifted-butterfly dense to level 3 from level-3 samples (local lifting),"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find("lifted-butterfly oracle to level 4,"), std::string::npos) << csv;
  // Every line has the header's fields: no name carries a comma.
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  const auto fields = std::count(line.begin(), line.end(), ',');
  while (std::getline(lines, line))
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), fields) << line;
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
