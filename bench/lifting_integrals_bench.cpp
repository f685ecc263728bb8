// How nearly the lifted vertex wavelets' integrals vanish under each lifting rule (basis.h's
// LiftingIntegrals; issue 16, docs/core.md "The lifting rules"): for every wavelet psi_{j,m} of
// every level j = 0..J, |integral psi| / integral |psi|, measured on finer levels than the rule's
// own quadrature (cascade.h):
// - integral psi at level N (--numerator-level; J + 1 + D + 2 by default, at most 10 on the
//   icosahedron and 11 elsewhere): the integrals of the scaling functions by the one-point rule
//   of level N coarsened to levels j and j+1 (scaling_integrals, the adjoint of synthesis: the
//   same as synthesising psi to level N and integrating it there), combined with the weights;
// - integral |psi| at level j + 1 + D (D = 3 by default): psi synthesised over its support with
//   the transform's own stencils and weights, the flat-triangle integral of |psi| with spherical
//   triangle areas (WaveletIntegrals). It only scales the share.
// Quadratic's integrals converge slowly with the level (about 4x per level, from errors of 1 to
// 2 % three levels down), hence a deeper level for the numerator than for the mass.
//
//   spherelet_lifting_integrals_bench [--levels J] [--depth D] [--numerator-level N]
//                                     [--finest-level L] [--shapes s,...] [--bases b,...]
//                                     [--rules r,...]
//
// The weights of the local rules do not depend on the forest's depth (they are made on a forest
// of level J + 1); the paper's rule's do: its weights are those of a forest of level L (J + 1 by
// default, so that level J is its finest level's wavelets, as served; levels well below L show
// the rule at its best). Prints a Markdown table: rule, basis, shape, level, wavelets, the
// largest and the median share, and the vertex of the largest; on stderr, the time to make each
// rule's weights.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/cascade.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {
namespace {

struct Options {
  int levels = 6;
  int depth = 3;
  int numerator_level = -1;
  int finest_level = -1;
  std::vector<ShapeKind> shapes{all_shapes().begin(), all_shapes().end()};
  std::vector<Basis> bases{Basis::kLiftedLinear, Basis::kLiftedQuadratic, Basis::kLiftedButterfly};
  std::vector<LiftingIntegrals> rules{LiftingIntegrals::kFinest, LiftingIntegrals::kLocal,
                                      LiftingIntegrals::kLocalRefined};
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

ShapeKind parse_shape(const std::string& s) {
  for (ShapeKind k : all_shapes()) {
    if (shape_name(k) == s) return k;
  }
  throw std::invalid_argument("unknown shape " + s);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) throw std::invalid_argument("missing value after " + a);
    const std::string v = argv[++i];
    if (a == "--levels") {
      o.levels = std::stoi(v);
    } else if (a == "--depth") {
      o.depth = std::stoi(v);
    } else if (a == "--numerator-level") {
      o.numerator_level = std::stoi(v);
    } else if (a == "--finest-level") {
      o.finest_level = std::stoi(v);
    } else if (a == "--shapes") {
      o.shapes.clear();
      for (const auto& s : split(v)) o.shapes.push_back(parse_shape(s));
    } else if (a == "--bases") {
      o.bases.clear();
      for (const auto& s : split(v)) {
        const auto b = parse_basis(s);
        if (!b || !is_lifted(*b) || !is_vertex_basis(*b)) {
          throw std::invalid_argument("not a lifted vertex basis: " + s);
        }
        o.bases.push_back(*b);
      }
    } else if (a == "--rules") {
      o.rules.clear();
      for (const auto& s : split(v)) {
        const auto r = parse_lifting_integrals(s);
        if (!r) throw std::invalid_argument("unknown rule " + s);
        o.rules.push_back(*r);
      }
    } else {
      throw std::invalid_argument("unknown option " + a);
    }
  }
  if (o.finest_level < 0) o.finest_level = o.levels + 1;
  if (o.levels < 0 || o.depth < 1 || o.finest_level <= o.levels ||
      o.levels + 1 + o.depth > GeodesicForest::kMaxLevel ||
      (o.numerator_level >= 0 && (o.numerator_level < o.levels + 1 + o.depth ||
                                  o.numerator_level > GeodesicForest::kMaxLevel))) {
    throw std::invalid_argument("need 0 <= J < L, D >= 1, J + 1 + D <= N <= 12");
  }
  return o;
}

Basis unlifted(Basis b) {
  switch (b) {
    case Basis::kLiftedLinear:
      return Basis::kLinear;
    case Basis::kLiftedQuadratic:
      return Basis::kQuadratic;
    default:
      return Basis::kButterfly;
  }
}

int run(const Options& o) {
  const int mass_level = o.levels + 1 + o.depth;
  std::printf("| rule | basis | shape | level j | wavelets | max | median | at vertex |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  std::fflush(stdout);
  for (ShapeKind shape : o.shapes) {
    const int numerator =
        o.numerator_level >= 0
            ? o.numerator_level
            : std::min(mass_level + 2, shape == ShapeKind::kIcosahedron ? 10 : 11);
    std::fprintf(stderr, "%s: integrals of psi at level %d, of |psi| at j + 1 + %d\n",
                 std::string(shape_name(shape)).c_str(), numerator, o.depth);
    const GeodesicForest fine(shape, numerator);
    for (Basis basis : o.bases) {
      const VertexTransform stencils(fine, unlifted(basis), LiftingIntegrals::kFinest,
                                     StencilLayout::kShared);
      const std::vector<FlatVector<double>> phi = scaling_integrals(stencils, numerator);
      for (LiftingIntegrals rule : o.rules) {
        const int level = rule == LiftingIntegrals::kFinest ? o.finest_level : o.levels + 1;
        const GeodesicForest forest(shape, level);
        const auto start = std::chrono::steady_clock::now();
        const VertexTransform weights(forest, basis, rule, StencilLayout::kShared);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::fprintf(stderr, "%s %s %s: weights on level %d in %.2f s\n",
                     std::string(lifting_integrals_name(rule)).c_str(),
                     std::string(basis_name(basis)).c_str(), std::string(shape_name(shape)).c_str(),
                     level, seconds);
        WaveletIntegrals mass(stencils, &weights);
        for (int j = 0; j <= o.levels; ++j) {
          const PredictionStencil& p = stencils.prediction(j);
          std::vector<double> share;
          size_t worst = 0;
          double largest = -1;
          for (size_t i = 0; i < p.count; ++i) {
            const size_t m = p.first_vertex + i;
            const double s1 = weights.lift_v1(j)[i], s2 = weights.lift_v2(j)[i];
            const double integral =
                phi[j + 1][m] - s1 * phi[j][p.site[0][i]] - s2 * phi[j][p.site[1][i]];
            const double s = std::abs(integral) / mass.of(j, m, j + 1 + o.depth).mass;
            share.push_back(s);
            if (s > largest) {
              largest = s;
              worst = m;
            }
          }
          std::sort(share.begin(), share.end());
          std::printf("| %s | %s | %s | %d | %zu | %.4f %% | %.4f %% | %zu |\n",
                      std::string(lifting_integrals_name(rule)).c_str(),
                      std::string(basis_name(basis)).c_str(),
                      std::string(shape_name(shape)).c_str(), j, share.size(), 100 * share.back(),
                      100 * share[share.size() / 2], worst);
          std::fflush(stdout);
        }
      }
    }
  }
  return 0;
}

}  // namespace
}  // namespace spherelet

int main(int argc, char** argv) {
  try {
    return spherelet::run(spherelet::parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "spherelet_lifting_integrals_bench: %s\n", e.what());
    return 2;
  }
}
