#include "spherelet/core/basis.h"

#include <array>
#include <cassert>

namespace spherelet {
namespace {

constexpr std::array kBases = {Basis::kLazy,
                               Basis::kLinear,
                               Basis::kLiftedLinear,
                               Basis::kQuadratic,
                               Basis::kLiftedQuadratic,
                               Basis::kButterfly,
                               Basis::kLiftedButterfly,
                               Basis::kBioHaar,
                               Basis::kLiftedBioHaar};
constexpr std::array<std::string_view, 9> kNames = {
    "lazy",      "linear",           "lifted-linear", "quadratic",      "lifted-quadratic",
    "butterfly", "lifted-butterfly", "bio-haar",      "lifted-bio-haar"};
constexpr std::array kLiftingIntegrals = {LiftingIntegrals::kFinest, LiftingIntegrals::kLocal,
                                          LiftingIntegrals::kLocalRefined};
constexpr std::array<std::string_view, 3> kLiftingNames = {"finest", "local", "local-refined"};
// The rules a forest file records (basis.h): all three since format version 3 records
// kLocalRefined (docs/format.md).
constexpr size_t kRecordedLiftingIntegrals = 3;

}  // namespace

Predictor predictor(Basis b) {
  assert(is_vertex_basis(b));
  switch (b) {
    case Basis::kLinear:
    case Basis::kLiftedLinear:
      return Predictor::kLinear;
    case Basis::kQuadratic:
    case Basis::kLiftedQuadratic:
      return Predictor::kQuadratic;
    case Basis::kButterfly:
    case Basis::kLiftedButterfly:
      return Predictor::kButterfly;
    default:
      return Predictor::kLazy;
  }
}

std::string_view basis_name(Basis b) {
  return kNames[static_cast<size_t>(b)];
}

std::optional<Basis> parse_basis(std::string_view name) {
  for (size_t i = 0; i < kBases.size(); ++i) {
    if (kNames[i] == name) return kBases[i];
  }
  return std::nullopt;
}

std::span<const Basis> all_bases() {
  return kBases;
}

std::string_view lifting_integrals_name(LiftingIntegrals r) {
  return kLiftingNames[static_cast<size_t>(r)];
}

std::optional<LiftingIntegrals> parse_lifting_integrals(std::string_view name) {
  for (size_t i = 0; i < kLiftingIntegrals.size(); ++i) {
    if (kLiftingNames[i] == name) return kLiftingIntegrals[i];
  }
  return std::nullopt;
}

std::span<const LiftingIntegrals> all_lifting_integrals() {
  return std::span<const LiftingIntegrals>(kLiftingIntegrals).first(kRecordedLiftingIntegrals);
}

}  // namespace spherelet
