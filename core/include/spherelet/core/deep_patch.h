#pragma once

// Deep patches: the refinement below a forest's base level L (source_refinement.h) cut into
// patches, as the levels above L are (patch_layout.h). A deep patch belongs to a subdivided face P
// of a deep patch level a = L + k * band (k >= 0) and carries what refines P by `band` levels:
// which of P's descendants of levels a + 1 .. a + band - 1 are subdivided, and the gammas of the
// midpoints of every face of levels a .. a + band - 1 inside P that is subdivided. A subdivided
// face of level a + band starts a patch of its own.
//
// Below L the Linear prediction refines (source_refinement.h): the midpoint m of edge (v1, v2) has
// the value (v1 + v2) / 2 + gamma_m quantum. So a patch is self-contained given the values at P's
// corners: a client holding P and the base above it knows every vertex P makes, with no stencil
// reaching into a neighbour's patch. A midpoint on P's boundary is also carried by the neighbour's
// patch when the neighbour is subdivided there (the same gamma): duplicated so that no patch needs
// another.
//
// Bytes (docs/format.md, "Deep patches"): the subdivision mask, then the gammas.
// - The mask: P's subdivided descendants in preorder from P (a face, then its children 0..3 in
//   turn): for each subdivided face of level < min(a + band - 1, 28), one bit per child (bit c of
//   a nibble, low nibble first in each byte), 1 when the child is subdivided (no face of level 29
//   has children, so none below it has bits).
// - The gammas: for each subdivided face in that preorder, its edges 0, 1, 2, each midpoint once
//   per patch (the first face that has it), named by edge_owner (id_stencil.h): the gamma integers
//   (coefficient_codec.h).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/triangle_id.h"

namespace spherelet {

struct DeepPatch {
  TriangleId id;  // P, subdivided
  int band = 3;
  // P and its subdivided descendants of levels a .. a + band - 1, in preorder.
  std::vector<TriangleId> subdivided;
  // The midpoints in the order above (edge_owner's names) and their gamma integers.
  std::vector<IdEdge> midpoint;
  std::vector<int64_t> gamma;

  // The gamma of the midpoint named `owner` (edge_owner's name), if this patch carries it.
  std::optional<int64_t> gamma_of(IdEdge owner) const;
  // Whether face f (of levels a .. a + band - 1, inside P) is subdivided here.
  bool is_subdivided(TriangleId f) const;
};

// Packs a patch of face `id`: `subdivided(f)` says whether a face is subdivided, `gamma(owner)`
// is the gamma integer of a midpoint. REQUIRES: belongs_to(shape, id), subdivided(id), band >= 1.
void encode_deep_patch(const BaseShape& shape, TriangleId id, int band,
                       const std::function<bool(TriangleId)>& subdivided,
                       const std::function<int64_t(IdEdge)>& gamma, std::vector<uint8_t>& mask,
                       std::vector<int64_t>& gammas);

// The number of mask bytes of a patch whose preorder has `faces_with_bits` subdivided faces of
// level < a + band - 1.
size_t deep_mask_bytes(size_t faces_with_bits);

// Unpacks untrusted bytes: nullopt with the reason in *error if the mask does not describe a tree
// of P's descendants (bits beyond it set, too short), or `gammas` does not hold one per midpoint.
// REQUIRES: belongs_to(shape, id), band >= 1.
std::optional<DeepPatch> decode_deep_patch(const BaseShape& shape, TriangleId id, int band,
                                           std::span<const uint8_t> mask,
                                           std::span<const int64_t> gammas, std::string* error);

}  // namespace spherelet
