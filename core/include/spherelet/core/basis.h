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

// Command-line names of ../shared/DESIGN.md: lazy, linear, lifted-linear, ..., lifted-bio-haar.
std::string_view basis_name(Basis b);
std::optional<Basis> parse_basis(std::string_view name);
std::span<const Basis> all_bases();

}  // namespace spherelet
