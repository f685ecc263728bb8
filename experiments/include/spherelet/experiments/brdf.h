#pragma once

// Section 5.2, Figure 11 (right) and Figure 13: Schlick's BRDF for one incoming direction,
// expanded over the outgoing directions of the hemisphere with every basis (all but Lazy) and
// thresholded at 2^-i. The paper's setting: theta_i = pi/3, roughness r = 0.05, isotropy p = 1,
// the lifted Butterfly keeping 19, 73 and 203 coefficients (relative l1 0.35, 0.065, 0.015) at
// thresholds 2^-3, 2^-6 and 2^-9. As the paper (following Westin et al.), the function expanded
// is cos(theta_o) f_r, not f_r.
//
// The paper drove this experiment with its deep-refinement oracle (section 4.3); here the curves
// come from the section 5.1 threshold oracle on a dense forest (compression_curve.h), and, with
// BrdfOptions::deep_refinement, the lifted Butterfly also from the deep-refinement oracle to the
// same level (deep_refinement.h), as the paper's Figure 13. The hemisphere is the
// octahedron's four northern faces, with core's boundary rules of section 4.2.

#include <array>
#include <vector>

#include "spherelet/core/basis.h"
#include "spherelet/core/deep_refinement.h"
#include "spherelet/core/vec3.h"
#include "spherelet/experiments/compression_curve.h"

namespace spherelet::experiments {

// Schlick, "An Inexpensive BRDF Model for Physically-based Rendering", Eurographics 1994
// (Computer Graphics Forum 13(3)), with one slope and, as section 5.2 says, no Fresnel factor
// (S(u) = 1). Directions are unit vectors pointing away from the surface, whose normal is z and
// whose tangent (for the azimuth factor) is x. With t = N.H, v = N.V, v' = N.V' and w = T.(H's
// projection on the tangent plane, normalised):
//   Z(t) = r / (1 + r t^2 - t^2)^2,  A(w) = sqrt(p / (p^2 - p^2 w^2 + w^2)),
//   G(v) = v / (r - r v + v),
//   f_r = G(v) G(v') Z(t) A(w) / (4 pi v v') + (1 - G(v) G(v')) / (4 pi v v')   (Schlick Eq. 30)
// Z A / pi integrates to 1 against t over the half vectors; the second term re-emits the light
// that the self-shadowing factor G G' removes.
struct SchlickBrdf {
  double roughness = 0.05;  // r in (0, 1]: 0 would be a Dirac mirror, 1 perfectly diffuse
  double isotropy = 1.0;    // p in (0, 1]: 0 would be Dirac anisotropy, 1 isotropic
  Vec3 incoming{0, 0, 1};   // omega_i, towards the light; REQUIRES: unit, z > 0
  // Eq. 30's second term. Section 5.2 names shadowing, the slope distribution and no Fresnel
  // term, not whether the light shadowing removes was re-emitted: false drops the term (Eq. 22
  // with the shadowing factor G(v) G(v') of Eq. 30).
  bool reemission = true;

  // f_r(omega_i, omega_o). REQUIRES: outgoing unit with z > 0 (f_r grows as 1/v at the horizon).
  double value(const Vec3& outgoing) const;
  // cos(theta_o) f_r(omega_i, omega_o), the function section 5.2 expands: the 1/v of f_r
  // cancelled by hand, so that it stays finite, 1 / (4 pi v') at the horizon v = 0, where the
  // hemisphere's boundary vertices sit. REQUIRES: outgoing unit with z >= 0 (z < 0 counts as 0).
  double cosine_weighted(const Vec3& outgoing) const;
};

// The unit direction at zenith angle theta and azimuth phi (radians) from the normal z.
Vec3 hemisphere_direction(double theta, double phi);
// Mirror reflection about the normal z: (x, y, z) -> (-x, -y, z).
constexpr Vec3 mirror_direction(const Vec3& d) {
  return {-d.x, -d.y, d.z};
}

struct BrdfOptions {
  int level = 9;                        // of the expansion; errors are measured at level + 1
  double theta_i = 1.0471975511965976;  // pi / 3
  // The azimuth of the incoming direction from x. The paper does not give it; pi / 6 puts the
  // plane of incidence through two opposite base vertices (longitudes 30 and 210: base_shape.h
  // turns the octahedron by 30 degrees), where it lies on the usual axis-aligned octahedron
  // lit in its x-z plane. The mirror lobe then sits on the base edge from the pole to the
  // vertex at longitude 210.
  double phi_i = 0.5235987755982988;  // pi / 6
  double roughness = 0.05;
  double isotropy = 1.0;
  bool reemission = true;    // SchlickBrdf::reemission
  std::vector<Basis> bases;  // empty: the paper's eight (all but Lazy)
  int max_exponent = 17;
  // Lifting integrals, sampling and threshold scale of the curves, pictures and regions
  // (compression_curve.h; the rule stays section 5's L2 unless set).
  CurveOptions curve;
  // Figure 13: lifted Butterfly expansions at these thresholds 2^-i, rendered as pictures.
  std::vector<int> picture_exponents = {3, 6, 9};
  int picture_width = 360;  // longitudes of the polar grid; latitudes are width / 4
  // Where the lifted Butterfly's error and kept wavelets sit at these thresholds 2^-i: the mirror
  // lobe (directions within lobe_degrees of the mirror direction), the band within
  // horizon_degrees of the horizon outside the lobe, and the rest of the hemisphere.
  std::vector<int> region_exponents = {3, 6, 9, 12};
  double lobe_degrees = 34;
  double horizon_degrees = 6;
  // The deep-refinement oracle (section 4.3) to `level` with the lifted Butterfly at
  // curve.threshold_scale x 2^-i, i = 0..deep_max_exponent, errors at level + 1 as the dense
  // curves'; section 5's range is the dense curve's (max - min of f at level + 1).
  bool deep_refinement = false;
  int deep_max_exponent = 12;
  int lifting_depth = 2;  // DeepRefinementOptions::lifting_depth (0: the paper's procedure)
};

struct BrdfResult {
  std::vector<CurvePoint> points;
  struct Row {
    int exponent;
    CurvePoint lifted_butterfly;  // ours at threshold 2^-exponent
    size_t paper_coefficients;    // Figure 13
    double paper_relative_l1;
  };
  std::vector<Row> paper_rows;  // the thresholds 2^-3, 2^-6, 2^-9 when the curves reach them
  // Coefficients each basis needs for the paper's three errors 0.35, 0.065 and 0.015,
  // interpolated along its curve (coefficients_for_error; 0 where the curve does not get there).
  struct BasisRow {
    Basis basis;
    std::array<double, 3> at_paper_errors;
  };
  std::vector<BasisRow> bases;
  // A function on a polar grid over the hemisphere: rows from the pole (zenith angle 90 / rows
  // * (row + 0.5) degrees) to the horizon, columns at longitudes -180 + 360 / cols * (col + 0.5).
  struct Picture {
    CurvePoint point;  // coefficients kept and the error, as for the curves (exact: empty)
    int rows = 0, cols = 0;
    std::vector<float> values;
  };
  Picture exact;                  // cos(theta_o) f_r itself
  std::vector<Picture> pictures;  // one per picture exponent the curve reaches
  // The lifted Butterfly at each region exponent (when it is among the bases and the exponent
  // within max_exponent). A wavelet sits at the vertex it is the detail of; the error is summed
  // over the error level's vertices, so that the parts' relative l1 add up to point's.
  struct Region {
    double relative_l1 = 0;  // sum over the part of w |f - g|, over sum of w |f| everywhere
    size_t wavelets = 0;     // kept gammas whose vertex lies in the part
  };
  struct RegionRow {
    CurvePoint point;
    size_t roots = 0;            // the root scaling coefficients point.coefficients counts too
    std::array<Region, 3> part;  // lobe, horizon band, the rest
  };
  std::vector<RegionRow> regions;
  struct DeepPoint {
    CurvePoint point;        // kept coefficients (ThresholdCount::kept) and errors
    uint32_t vertices = 0;   // present in the oracle's sparse forest (each holds a coefficient)
    uint32_t triangles = 0;  // present in it
    DeepRefinementStats stats;
    double seconds = 0;  // the oracle's wall time
  };
  std::vector<DeepPoint> deep;
};

// CSV of the deep-refinement points beside the dense lifted Butterfly curve, as
// deep_refinement_csv (earth.h) with a `vertices` column (the sparse forest's) before `seconds`.
std::string brdf_deep_refinement_csv(const BrdfResult& result, const BrdfOptions& options);

// Throws std::invalid_argument unless level >= 1, 0 <= theta_i < pi / 2, phi_i is finite,
// roughness and isotropy lie in (0, 1], max_exponent >= 0 and picture_width is a positive
// multiple of 4.
BrdfResult run_brdf(const BrdfOptions& options);

}  // namespace spherelet::experiments
