#include "spherelet/experiments/brdf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace spherelet::experiments {
namespace {

constexpr double kPi = std::numbers::pi;

// The paper's setting: theta_i = pi / 3, r = 0.05, p = 1.
SchlickBrdf paper_brdf() {
  return {0.05, 1.0, hemisphere_direction(kPi / 3, 0)};
}

TEST(SchlickBrdf, MatchesHandComputedValuesAtTheMirrorTheNormalAndTheHorizon) {
  const SchlickBrdf b = paper_brdf();
  // Mirror: t = 1, Z = 1 / r = 20; v = v' = 1/2, G = 0.5 / 0.525 = 0.952381.
  // (G^2 * 20 + 1 - G^2) / (4 pi 0.5) = 2.901961.
  const Vec3 mirror = mirror_direction(b.incoming);
  EXPECT_NEAR(b.cosine_weighted(mirror), 2.9019612186, 1e-9);
  EXPECT_NEAR(b.value(mirror), 2 * 2.9019612186, 1e-9);  // divided by cos(theta_o) = 1/2
  // Normal: v = 1, G(1) = 1; t = cos(30 deg), Z = 0.05 / (1 - 0.95 * 0.75)^2 = 0.604915.
  // (G' Z + 1 - G') / (2 pi) = 0.099269.
  EXPECT_NEAR(b.cosine_weighted({0, 0, 1}), 0.0992694752618, 1e-9);
  // Horizon: G(0) = 0 leaves the re-emission term alone, 1 / (4 pi v') = 1 / (2 pi).
  EXPECT_NEAR(b.cosine_weighted({0, 1, 0}), 1 / (2 * kPi), 1e-12);
}

TEST(SchlickBrdf, WithoutReemissionOnlyTheShadowedLobeRemains) {
  SchlickBrdf b = paper_brdf();
  b.reemission = false;
  // G^2 * 20 / (4 pi 0.5) at the mirror; nothing at the horizon, where G(0) = 0.
  const double g = 0.5 / 0.525;
  EXPECT_NEAR(b.cosine_weighted(mirror_direction(b.incoming)), g * g * 20 / (2 * kPi), 1e-12);
  EXPECT_EQ(b.cosine_weighted({0, 1, 0}), 0.0);
  EXPECT_LT(b.cosine_weighted({0, 0, 1}), paper_brdf().cosine_weighted({0, 0, 1}));
}

TEST(SchlickBrdf, IsPositiveAndFiniteOverTheWholeHemisphereHorizonIncluded) {
  const SchlickBrdf b = paper_brdf();
  for (int i = 0; i <= 90; ++i) {
    for (int k = 0; k < 72; ++k) {
      const Vec3 d = hemisphere_direction(i * kPi / 180, k * kPi / 36);
      const double h = b.cosine_weighted(d);
      EXPECT_TRUE(std::isfinite(h) && h > 0) << "theta " << i << " deg, phi " << 5 * k << " deg";
    }
  }
}

TEST(SchlickBrdf, PeaksAtTheMirrorDirectionForSmallRoughness) {
  // The shadowing factor G(v) grows towards the normal while Z is flat at the mirror, so the
  // true maximum of cos(theta_o) f_r sits a little off the mirror: within a degree, and no more
  // than 0.1 % above the mirror's value (0.5 degrees and 0.06 % by a fine grid).
  const SchlickBrdf b = paper_brdf();
  const Vec3 mirror = mirror_direction(b.incoming);
  const double at_mirror = b.cosine_weighted(mirror);
  double best = 0;
  Vec3 best_at;
  for (int i = 0; i <= 900; ++i) {
    for (int k = 0; k < 720; ++k) {
      const Vec3 d = hemisphere_direction(i * kPi / 1800, k * kPi / 360);
      if (const double h = b.cosine_weighted(d); h > best) best = h, best_at = d;
    }
  }
  EXPECT_GE(best, at_mirror);
  EXPECT_LT(best, at_mirror * 1.001);
  EXPECT_GT(dot(best_at, mirror), std::cos(kPi / 180));
  // Away from the lobe the function is a hundred times smaller.
  EXPECT_LT(b.cosine_weighted(b.incoming), at_mirror / 50);
}

TEST(SchlickBrdf, ReflectsAboutAllTheLightItReceives) {
  // The albedo, the integral of cos(theta_o) f_r over the hemisphere, by a midpoint rule in
  // (theta, phi). Schlick's re-emission term returns what G G' shadows, so the total stays near
  // 1 (1.020 here); the specular lobe alone carries 0.86.
  const SchlickBrdf b = paper_brdf();
  const int n = 600;
  const double dt = kPi / 2 / n, dp = 2 * kPi / (4 * n);
  double albedo = 0;
  for (int i = 0; i < n; ++i) {
    const double theta = (i + 0.5) * dt;
    for (int k = 0; k < 4 * n; ++k) {
      albedo += b.cosine_weighted(hemisphere_direction(theta, (k + 0.5) * dp)) * std::sin(theta) *
                dt * dp;
    }
  }
  EXPECT_NEAR(albedo, 1.02, 0.01);
}

TEST(SchlickBrdf, IsotropicLobeIsSymmetricAboutThePlaneOfIncidence) {
  const SchlickBrdf b{0.05, 1.0, hemisphere_direction(kPi / 3, 0.7)};
  const Vec3 d = hemisphere_direction(0.9, 0.7 + kPi - 0.3);
  const Vec3 e = hemisphere_direction(0.9, 0.7 + kPi + 0.3);
  EXPECT_NEAR(b.cosine_weighted(d), b.cosine_weighted(e), 1e-12);
}

TEST(SchlickBrdf, AnisotropyWeighsHalfVectorsByTheirAzimuthFromTheTangent) {
  // Light from the normal; two outgoing directions at the same zenith angle share t, v and v'
  // and differ only in w: 1 along the tangent x, where A = sqrt(p), and 0 across it, where
  // A = 1 / sqrt(p). With p = 1/4 the specular parts are G G' Z / 2 and 2 G G' Z, and the
  // isotropic BRDF (A = 1) has G G' Z; the re-emission 1 - G G' is the same for all three.
  const double r = 0.05;
  const SchlickBrdf aniso{r, 0.25, {0, 0, 1}}, iso{r, 1.0, {0, 0, 1}};
  const Vec3 along = hemisphere_direction(0.2, 0), across = hemisphere_direction(0.2, kPi / 2);
  const double v = std::cos(0.2), g = v / (r - r * v + v);  // G(v) G(1), G(1) = 1
  const double reemission = (1 - g) / (4 * kPi);
  const double specular = iso.cosine_weighted(along) - reemission;
  EXPECT_NEAR(iso.cosine_weighted(across), iso.cosine_weighted(along), 1e-12);
  EXPECT_NEAR(aniso.cosine_weighted(along), specular / 2 + reemission, 1e-12);
  EXPECT_NEAR(aniso.cosine_weighted(across), specular * 2 + reemission, 1e-12);
}

// The experiment at level 6 (error at level 7), thresholds 2^0 .. 2^-14: about a second.
const BrdfResult& small_experiment() {
  static const BrdfResult r = [] {
    BrdfOptions o;
    o.level = 6;
    o.max_exponent = 14;
    o.picture_exponents = {};
    o.picture_width = 8;
    return run_brdf(o);
  }();
  return r;
}

std::map<Basis, std::vector<CurvePoint>> curves_of(const BrdfResult& r) {
  std::map<Basis, std::vector<CurvePoint>> curves;
  for (const CurvePoint& p : r.points) curves[p.basis].push_back(p);
  return curves;
}

// The kept sets grow as the threshold falls, and from 2^-4 on (a dozen coefficients and more)
// the error falls with them. Above that the first few wavelets, on the coarse levels of the
// lobe's root faces, can overshoot the lobe: the error may rise before it falls.
TEST(Brdf, ErrorFallsAsTheThresholdFallsForEveryBasis) {
  const auto curves = curves_of(small_experiment());
  ASSERT_EQ(curves.size(), 8u);
  for (const auto& [basis, curve] : curves) {
    ASSERT_EQ(curve.size(), 15u) << basis_name(basis);
    for (size_t i = 1; i < curve.size(); ++i) {
      EXPECT_GE(curve[i].coefficients, curve[i - 1].coefficients) << basis_name(basis) << i;
      if (i <= 4) continue;
      EXPECT_LE(curve[i].error.relative_l1, curve[i - 1].error.relative_l1)
          << basis_name(basis) << " at 2^-" << i;
    }
    EXPECT_LT(curve.back().error.relative_l1, curve.front().error.relative_l1 / 10)
        << basis_name(basis);
  }
}

// Section 5.2's observations on Figure 11 (right), at relative l1 errors of 10 % and 5 %, where
// every curve of the small experiment gets. (At 35 %, with a dozen coefficients, lifted
// Bio-Haar still needs more than Bio-Haar; the paper's claims hold from there on.)
TEST(Brdf, LiftingSmoothnessAndDualLiftingPayAsSection52Observes) {
  auto curves = curves_of(small_experiment());
  for (double e : {0.1, 0.05}) {
    std::map<Basis, double> need;
    for (const auto& [basis, curve] : curves) {
      need[basis] = coefficients_for_error(curve, e);
      ASSERT_GT(need[basis], 0) << basis_name(basis) << " never reaches " << e;
    }
    // All lifted bases beat their unlifted versions.
    EXPECT_LT(need[Basis::kLiftedLinear], need[Basis::kLinear]) << e;
    EXPECT_LT(need[Basis::kLiftedQuadratic], need[Basis::kQuadratic]) << e;
    EXPECT_LT(need[Basis::kLiftedButterfly], need[Basis::kButterfly]) << e;
    // Smoothness (Butterfly) pays more than vanishing moments (Quadratic).
    EXPECT_LT(need[Basis::kButterfly], need[Basis::kQuadratic]) << e;
    EXPECT_LT(need[Basis::kLiftedButterfly], need[Basis::kLiftedQuadratic]) << e;
    // Dual lifting of Bio-Haar, dramatically: less than half.
    EXPECT_LT(need[Basis::kLiftedBioHaar], need[Basis::kBioHaar] / 2) << e;
    // The face bases do worse than the vertex bases: Bio-Haar than every vertex basis, lifted
    // Bio-Haar than every lifted one.
    for (Basis v : {Basis::kLinear, Basis::kQuadratic, Basis::kButterfly, Basis::kLiftedLinear,
                    Basis::kLiftedQuadratic, Basis::kLiftedButterfly}) {
      EXPECT_GT(need[Basis::kBioHaar], need[v]) << basis_name(v) << " at " << e;
    }
    for (Basis v : {Basis::kLiftedLinear, Basis::kLiftedQuadratic, Basis::kLiftedButterfly}) {
      EXPECT_GT(need[Basis::kLiftedBioHaar], need[v]) << basis_name(v) << " at " << e;
    }
    // And the check: lifted Butterfly beats Linear at equal coefficients.
    EXPECT_LT(need[Basis::kLiftedButterfly], need[Basis::kLinear]) << e;
  }
}

TEST(Brdf, ReportsTheLiftedButterflyAtThePapersThresholds) {
  const BrdfResult& r = small_experiment();
  ASSERT_EQ(r.paper_rows.size(), 3u);
  const int exponents[] = {3, 6, 9};
  const size_t paper[] = {19, 73, 203};
  for (size_t i = 0; i < 3; ++i) {
    const auto& row = r.paper_rows[i];
    EXPECT_EQ(row.exponent, exponents[i]);
    EXPECT_EQ(row.paper_coefficients, paper[i]);
    EXPECT_EQ(row.lifted_butterfly.basis, Basis::kLiftedButterfly);
    EXPECT_EQ(row.lifted_butterfly.exponent, exponents[i]);
    // Within a factor of two of the paper's counts, even at level 6.
    EXPECT_GT(row.lifted_butterfly.coefficients, paper[i] / 2) << exponents[i];
    EXPECT_LT(row.lifted_butterfly.coefficients, paper[i] * 2) << exponents[i];
  }
  ASSERT_EQ(r.bases.size(), 8u);
}

TEST(Brdf, PicturesShowTheLobeAtTheMirrorDirection) {
  BrdfOptions o;
  o.level = 5;
  o.max_exponent = 9;
  o.phi_i = 0;  // the mirror lobe at longitude 180
  o.bases = {Basis::kLiftedButterfly};
  o.picture_exponents = {3, 9};
  o.picture_width = 72;
  const BrdfResult r = run_brdf(o);
  ASSERT_EQ(r.pictures.size(), 2u);
  for (const auto* p : {&r.exact, &r.pictures[0], &r.pictures[1]}) {
    ASSERT_EQ(p->rows, 18);
    ASSERT_EQ(p->cols, 72);
    ASSERT_EQ(p->values.size(), 18u * 72u);
  }
  // Zenith 60 deg is row 11 (57.5 .. 62.5 deg); longitude 180 is the last column (177.5 deg).
  const auto at = [](const BrdfResult::Picture& p, int row, int col) {
    return p.values[static_cast<size_t>(row) * p.cols + col];
  };
  EXPECT_GT(at(r.exact, 11, 71), 2.5);
  EXPECT_GT(at(r.pictures[1], 11, 71), 2.0);
  EXPECT_LT(at(r.pictures[1], 11, 35), 0.2);  // towards the light, away from the lobe
  // Each picture is the expansion of its threshold on the curve: same count, same error.
  for (size_t i = 0; i < 2; ++i) {
    const CurvePoint& on_curve = r.points[static_cast<size_t>(o.picture_exponents[i])];
    EXPECT_EQ(r.pictures[i].point.exponent, on_curve.exponent);
    EXPECT_EQ(r.pictures[i].point.coefficients, on_curve.coefficients);
    EXPECT_DOUBLE_EQ(r.pictures[i].point.error.relative_l1, on_curve.error.relative_l1);
  }
  EXPECT_GT(r.pictures[1].point.coefficients, r.pictures[0].point.coefficients);
  EXPECT_LT(r.pictures[1].point.error.relative_l1, r.pictures[0].point.error.relative_l1);
}

// The regions split the lifted Butterfly's points: their errors add up to the point's relative
// l1, their wavelets and the roots to its count, and the point is the curve's at that threshold.
TEST(Brdf, RegionsSplitTheLiftedButterflysErrorAndCoefficients) {
  const BrdfResult& r = small_experiment();
  const auto curves = curves_of(r);
  const auto& lifted = curves.at(Basis::kLiftedButterfly);
  ASSERT_EQ(r.regions.size(), 4u);  // 2^-3, 2^-6, 2^-9, 2^-12
  for (const auto& row : r.regions) {
    const CurvePoint& on_curve = lifted[static_cast<size_t>(row.point.exponent)];
    EXPECT_EQ(row.point.coefficients, on_curve.coefficients) << row.point.exponent;
    EXPECT_DOUBLE_EQ(row.point.error.relative_l1, on_curve.error.relative_l1);
    double l1 = 0;
    size_t wavelets = row.roots;
    for (const auto& part : row.part) l1 += part.relative_l1, wavelets += part.wavelets;
    EXPECT_NEAR(l1, row.point.error.relative_l1, 1e-12) << row.point.exponent;
    EXPECT_EQ(wavelets, row.point.coefficients) << row.point.exponent;
    EXPECT_EQ(row.roots, 5u);  // the hemisphere's base vertices: the pole and four on the equator
  }
}

// Figure 13 as the paper made it: the deep-refinement oracle to the expansion's level follows the
// dense lifted Butterfly curve (within 0.8-1.25 of its count for 20 % and 10 % error), keeps no
// more coefficients than its forest has vertices, and visits every triangle at every threshold.
TEST(Brdf, DeepRefinementFollowsTheDenseLiftedButterfly) {
  BrdfOptions o;
  o.level = 5;
  o.max_exponent = 10;
  o.bases = {Basis::kLiftedButterfly};
  o.picture_exponents = {};
  o.region_exponents = {};
  o.picture_width = 8;
  o.deep_refinement = true;
  o.deep_max_exponent = 10;
  const BrdfResult r = run_brdf(o);
  ASSERT_EQ(r.deep.size(), 11u);
  std::vector<CurvePoint> deep;
  for (const auto& d : r.deep) {
    EXPECT_LE(d.point.coefficients, d.vertices) << d.point.exponent;
    EXPECT_EQ(d.stats.visited, r.deep.front().stats.visited) << d.point.exponent;
    deep.push_back(d.point);
  }
  for (double e : {0.2, 0.1}) {
    const double dense = coefficients_for_error(r.points, e),
                 oracle = coefficients_for_error(deep, e);
    ASSERT_GT(dense, 0) << e;
    ASSERT_GT(oracle, 0) << e;
    EXPECT_LT(oracle, 1.25 * dense) << e;
    EXPECT_GT(oracle, 0.8 * dense) << e;
  }
  const std::string csv = brdf_deep_refinement_csv(r, o);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 11 + 11);
  EXPECT_NE(csv.find("lifted-butterfly oracle to level 5 (lifting depth 2),lifted-butterfly,3,"),
            std::string::npos);
  EXPECT_NE(csv.find("lifted-butterfly dense to level 5 from level-6 samples,lifted-butterfly,3,"),
            std::string::npos);
  // Every line has the header's fields: no name carries a comma.
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  const auto fields = std::count(line.begin(), line.end(), ',');
  while (std::getline(lines, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), fields) << line;
  }
}

TEST(Brdf, RefusesAGrazingIncidenceWithOneClearError) {
  BrdfOptions o;
  o.theta_i = kPi / 2;
  EXPECT_THROW(run_brdf(o), std::invalid_argument);
}

}  // namespace
}  // namespace spherelet::experiments
