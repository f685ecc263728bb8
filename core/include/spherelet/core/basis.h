#pragma once

// The nine bases of the paper (section 3): the Lazy wavelet, the three interpolating vertex bases
// (Linear, Quadratic, Butterfly; section 3.4), each also primal-lifted to one vanishing moment
// (section 3.5), and the two face bases (Bio-Haar and its dual lifting; section 3.6).

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace spherelet {

enum class Basis : uint8_t {
  kLazy,
  kLinear,
  kLiftedLinear,
  kQuadratic,
  kLiftedQuadratic,
  kButterfly,
  kLiftedButterfly,
  kBioHaar,
  kLiftedBioHaar,
};

// How a vertex basis predicts a new vertex from its coarse neighbours (the dual lifting s~ of
// section 3.4): which sites of Figure 5 it reads.
enum class Predictor : uint8_t { kLazy, kLinear, kQuadratic, kButterfly };

constexpr bool is_face_basis(Basis b) {
  return b == Basis::kBioHaar || b == Basis::kLiftedBioHaar;
}
constexpr bool is_vertex_basis(Basis b) {
  return !is_face_basis(b);
}
constexpr bool is_lifted(Basis b) {
  return b == Basis::kLiftedLinear || b == Basis::kLiftedQuadratic ||
         b == Basis::kLiftedButterfly || b == Basis::kLiftedBioHaar;
}
// REQUIRES: is_vertex_basis(b).
Predictor predictor(Basis b);

// Command-line names (docs/design.md, "Bases"): lazy, linear, lifted-linear, ..., lifted-bio-haar.
std::string_view basis_name(Basis b);
std::optional<Basis> parse_basis(std::string_view name);
std::span<const Basis> all_bases();

// Where the lifted vertex bases take the integrals I_{j,k} of their scaling functions, from which
// the primal lifting weights s_{j,k,m} = I_{j+1,m} / (2 I_{j,k}) follow (section 3.5). Any rule
// gives perfect reconstruction; a rule only changes how nearly the wavelets' integrals vanish.
enum class LiftingIntegrals : uint8_t {
  // The paper's: the one-point rule at the finest level L, coarsened to level j with the
  // refinement relation phi_{j,k} = phi_{j+1,k} + sum_m s~_{j,k,m} phi_{j+1,m}. Every weight
  // depends on the whole forest down to level L.
  kFinest,
  // The one-point rule at level j itself for I_{j,k} (and at level j+1 for I_{j+1,m}): a third of
  // the areas of the level's faces around the vertex. Local: any client computes it from the
  // triangle ids around a vertex, whatever else it holds.
  kLocal,
  // The local rule refined (lifting_integrals.h): I_{j,k} by the refinement relation over the
  // virtual vertices of a few levels below j (Linear 0, Butterfly 1, Quadratic 3; the coarse
  // levels down to level 6), from the one-point rule there, extrapolated (Richardson) in that
  // depth. Local as kLocal is, and its wavelets' integrals vanish to 1 % or better (docs/core.md).
  kLocalRefined,
};
// "finest", "local", "local-refined".
std::string_view lifting_integrals_name(LiftingIntegrals r);
std::optional<LiftingIntegrals> parse_lifting_integrals(std::string_view name);
// The rules a forest file records (docs/format.md): kFinest and kLocal from version 2,
// kLocalRefined from version 3.
std::span<const LiftingIntegrals> all_lifting_integrals();

}  // namespace spherelet
