#include "spherelet/core/vertex_transform.h"

#include <cassert>

#include "spherelet/core/lifting_integrals.h"
#include "spherelet/core/prediction.h"
#include "spherelet/core/quadrature.h"

namespace spherelet {
namespace {

constexpr uint32_t kNone = VertexStencils::kNone;

// A site with the hemisphere's missing ones replaced: `fallback[i]` where `raw[i]` is kNone.
// Returns the raw array itself when nothing is missing (every closed shape).
const uint32_t* substitute(const FlatVector<uint32_t>& raw, const FlatVector<uint32_t>& fallback,
                           FlatVector<uint32_t>& own) {
  bool missing = false;
  for (uint32_t v : raw) missing |= v == kNone;
  if (!missing) return raw.data();
  own = raw;
  for (size_t i = 0; i < own.size(); ++i) {
    if (own[i] == kNone) own[i] = fallback[i];
  }
  return own.data();
}

}  // namespace

VertexTransform::VertexTransform(const GeodesicForest& forest, Basis basis,
                                 LiftingIntegrals lifting, StencilLayout layout)
    : WaveletTransform(forest, basis, lifting) {
  assert(is_vertex_basis(basis));
  prediction_.resize(forest.level());
  butterfly_rows_.resize(forest.level());
  for (int j = 0; j < forest.level(); ++j) build_prediction(j, layout);
  if (!is_lifted(basis)) return;
  switch (lifting) {
    case LiftingIntegrals::kFinest:
      build_lifting_finest();
      break;
    case LiftingIntegrals::kLocal:
      build_lifting_local();
      break;
    case LiftingIntegrals::kLocalRefined:
      build_lifting_refined();
      break;
  }
}

void VertexTransform::build_prediction(int j, StencilLayout layout) {
  const VertexStencils& raw = forest().stencils(j);
  PredictionStencil& p = prediction_[j];
  p.kind = predictor(basis());
  p.first_vertex = raw.first_vertex;
  p.count = raw.size();
  p.site = {raw.v1.data(), raw.v2.data(), raw.f1.data(), raw.f2.data(),
            raw.e1.data(), raw.e2.data(), raw.e3.data(), raw.e4.data()};
  switch (p.kind) {
    case Predictor::kLazy:
      p.sites = 0;
      break;
    case Predictor::kLinear:
      p.sites = 2;
      p.fixed_weight = {0.5, 0.5};
      break;
    case Predictor::kButterfly: {
      p.sites = 8;
      p.fixed_weight = kButterflyWeights;
      // Section 4.2: missing faces are reflected across the boundary. A far corner across a
      // boundary edge mirrors the face's own corner opposite that edge; a missing face B mirrors
      // face A, so f2 -> f1 and B's far corners mirror A's.
      auto& s = p.substituted;
      p.site[4] = substitute(raw.e1, raw.v1, s[4]);
      p.site[5] = substitute(raw.e2, raw.v2, s[5]);
      FlatVector<uint32_t> e3_fallback(raw.size()), e4_fallback(raw.size());
      for (size_t i = 0; i < raw.size(); ++i) {
        const bool no_b = raw.f2[i] == kNone;
        e3_fallback[i] = no_b ? p.site[5][i] : raw.v2[i];
        e4_fallback[i] = no_b ? p.site[4][i] : raw.v1[i];
      }
      p.site[3] = substitute(raw.f2, raw.f1, s[3]);
      p.site[6] = substitute(raw.e3, e3_fallback, s[6]);
      p.site[7] = substitute(raw.e4, e4_fallback, s[7]);
      if (layout == StencilLayout::kShared) break;
      auto& rows = butterfly_rows_[j];
      rows.resize(p.count);
      for (size_t i = 0; i < p.count; ++i) {
        for (int k = 0; k < 8; ++k) rows[i][k] = p.site[k][i];
      }
      break;
    }
    case Predictor::kQuadratic: {
      p.sites = 4;
      // Section 4.2: a missing f2 is replaced by a further neighbour, the far corner e1.
      p.site[3] = substitute(raw.f2, raw.e1, p.substituted[3]);
      const auto pos = forest().positions();
      for (auto& w : p.weight) w.resize(p.count);
      for (size_t i = 0; i < p.count; ++i) {
        const auto s = quadratic_weights(
            pos[p.first_vertex + i],
            {pos[p.site[0][i]], pos[p.site[1][i]], pos[p.site[2][i]], pos[p.site[3][i]]});
        for (int k = 0; k < 4; ++k) p.weight[k][i] = s[k];
      }
      break;
    }
  }
}

// Section 3.5: I_{L,k} by the one-point rule at the finest level, then coarsened with the
// refinement relation phi_{j,k} = phi_{j+1,k} + sum_m s~_{j,k,m} phi_{j+1,m}.
void VertexTransform::build_lifting_finest() {
  const int top = forest().level();
  FlatVector<double> integral = vertex_areas(forest(), top);
  lift_v1_.resize(top);
  lift_v2_.resize(top);
  for (int j = top - 1; j >= 0; --j) {
    const PredictionStencil& p = prediction_[j];
    for (size_t i = 0; i < p.count; ++i) {
      const double im = integral[p.first_vertex + i];
      for (int k = 0; k < p.sites; ++k) integral[p.site[k][i]] += p.weight_of(k, i) * im;
    }
    auto& s1 = lift_v1_[j];
    auto& s2 = lift_v2_[j];
    s1.resize(p.count);
    s2.resize(p.count);
    for (size_t i = 0; i < p.count; ++i) {
      const double im = integral[p.first_vertex + i];
      s1[i] = im / (2 * integral[p.site[0][i]]);
      s2[i] = im / (2 * integral[p.site[1][i]]);
    }
  }
}

// The local rule: I_{j,k} and I_{j+1,m} by the one-point rule at their own levels, so a weight
// depends only on the faces around v1, v2 and m (what a sparse client can compute from ids, and
// to the bit: ring_vertex_areas sums as the sparse transform does).
void VertexTransform::build_lifting_local() {
  const int top = forest().level();
  lift_v1_.resize(top);
  lift_v2_.resize(top);
  FlatVector<double> coarse = ring_vertex_areas(forest(), 0);
  for (int j = 0; j < top; ++j) {
    FlatVector<double> fine = ring_vertex_areas(forest(), j + 1);
    const PredictionStencil& p = prediction_[j];
    auto& s1 = lift_v1_[j];
    auto& s2 = lift_v2_[j];
    s1.resize(p.count);
    s2.resize(p.count);
    for (size_t i = 0; i < p.count; ++i) {
      const double im = fine[p.first_vertex + i];
      s1[i] = im / (2 * coarse[p.site[0][i]]);
      s2[i] = im / (2 * coarse[p.site[1][i]]);
    }
    coarse = std::move(fine);
  }
}

// The refined local rule (lifting_integrals.h): I_{j,k} from the refinement relation over virtual
// vertices a few levels down, with the bits of the sparse transform's and the walker's (the rule
// on ids). Each level's integrals arrive in turn; a level's weights need it and the one above.
void VertexTransform::build_lifting_refined() {
  const int top = forest().level();
  lift_v1_.resize(top);
  lift_v2_.resize(top);
  FlatVector<double> coarse;
  refined_integrals(forest(), predictor(basis()), prediction_,
                    [&](int level, std::span<const double> fine) {
                      if (level > 0) {
                        const int j = level - 1;
                        const PredictionStencil& p = prediction_[j];
                        auto& s1 = lift_v1_[j];
                        auto& s2 = lift_v2_[j];
                        s1.resize(p.count);
                        s2.resize(p.count);
                        for (size_t i = 0; i < p.count; ++i) {
                          const double im = fine[p.first_vertex + i];
                          s1[i] = im / (2 * coarse[p.site[0][i]]);
                          s2[i] = im / (2 * coarse[p.site[1][i]]);
                        }
                      }
                      coarse.assign(fine.begin(), fine.end());
                    });
}

// gamma_m = lambda_m - P(lambda) (sign -1, analysis) or lambda_m = gamma_m + P(lambda) (sign +1,
// synthesis). All sites are coarse vertices (< first_vertex), so the loop may run in place.
void VertexTransform::predict(std::span<double> c, int j, double sign) const {
  const PredictionStencil& p = prediction_[j];
  double* out = c.data() + p.first_vertex;
  const double* lambda = c.data();
  const auto n = p.count;
  const auto& s = p.site;
  switch (p.kind) {
    case Predictor::kLazy:
      return;
    case Predictor::kLinear:
      for (size_t i = 0; i < n; ++i) {
        out[i] += sign * linear_prediction(lambda[s[0][i]], lambda[s[1][i]]);
      }
      return;
    case Predictor::kQuadratic: {
      const double *w0 = p.weight[0].data(), *w1 = p.weight[1].data(), *w2 = p.weight[2].data(),
                   *w3 = p.weight[3].data();
      for (size_t i = 0; i < n; ++i) {
        out[i] += sign * quadratic_prediction({w0[i], w1[i], w2[i], w3[i]}, lambda[s[0][i]],
                                              lambda[s[1][i]], lambda[s[2][i]], lambda[s[3][i]]);
      }
      return;
    }
    case Predictor::kButterfly: {
      if (butterfly_rows_[j].empty()) {
        // StencilLayout::kShared: the same sums in the same order as the rows below.
        for (size_t i = 0; i < n; ++i) {
          out[i] += sign * butterfly_prediction(lambda[s[0][i]], lambda[s[1][i]], lambda[s[2][i]],
                                                lambda[s[3][i]], lambda[s[4][i]], lambda[s[5][i]],
                                                lambda[s[6][i]], lambda[s[7][i]]);
        }
        return;
      }
      const std::array<uint32_t, 8>* row = butterfly_rows_[j].data();
      for (size_t i = 0; i < n; ++i) {
        const auto& q = row[i];
        out[i] +=
            sign * butterfly_prediction(lambda[q[0]], lambda[q[1]], lambda[q[2]], lambda[q[3]],
                                        lambda[q[4]], lambda[q[5]], lambda[q[6]], lambda[q[7]]);
      }
      return;
    }
  }
}

// lambda_{v1} += s_{v1} gamma_m (sign +1, AnalysisII) or -= (sign -1, SynthesisI). Both terms
// are formed before either store: the stores into lambda may alias gamma and the weights as far
// as the compiler knows, and would force them to be loaded again. (A gather per coarse vertex,
// one row of its six m and weights each, was tried and ran slower here at tetrahedron level 9:
// its reads of gamma miss the cache where the scatter's read-modify-writes of the coarse
// lambdas hit it; docs/benchmarks.md.)
void VertexTransform::update(std::span<double> c, int j, double sign) const {
  if (lift_v1_.empty()) return;
  const PredictionStencil& p = prediction_[j];
  const double* gamma = c.data() + p.first_vertex;
  double* lambda = c.data();
  const double *s1 = lift_v1_[j].data(), *s2 = lift_v2_[j].data();
  const uint32_t *v1 = p.site[0], *v2 = p.site[1];
  for (size_t i = 0; i < p.count; ++i) {
    const double g = gamma[i];
    const double t1 = sign * s1[i] * g, t2 = sign * s2[i] * g;
    const uint32_t a = v1[i], b = v2[i];
    lambda[a] += t1;
    lambda[b] += t2;
  }
}

void VertexTransform::analyse_level(std::span<double> c, int j, std::span<double>) const {
  predict(c, j, -1);
  update(c, j, +1);
}

void VertexTransform::synthesise_level(std::span<double> c, int j, std::span<double>) const {
  update(c, j, -1);
  predict(c, j, +1);
}

}  // namespace spherelet
