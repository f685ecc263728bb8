#include "spherelet/core/patch_layout.h"

#include <cassert>
#include <stdexcept>

#include "spherelet/core/coefficient_codec.h"

namespace spherelet {

PatchLayout::PatchLayout(const GeodesicForest& forest, int band) : forest_(&forest), band_(band) {
  const int L = forest.level();
  if (band < 1 || L < 1)
    throw std::invalid_argument("a patch layout needs band >= 1 and level >= 1");
  // Bands aligned on the finest level, so that the finest patches, which are most of them, carry
  // whole bands; the coarsest band is the short one.
  band_end_.assign(L + 1, -1);
  for (int end = L; end > 0; end -= band) {
    const int start = std::max(0, end - band);
    patch_levels_.insert(patch_levels_.begin(), start);
    band_end_[start] = end;
  }
  owned_mid_.resize(L);
  for (int j = 0; j < L; ++j) {
    const VertexStencils& s = forest.stencils(j);
    FlatVector<uint32_t>& mid = owned_mid_[j];
    mid.assign(size_t{3} * forest.face_count(j), VertexStencils::kNone);
    for (size_t i = 0; i < s.size(); ++i) {
      const uint32_t m = s.first_vertex + static_cast<uint32_t>(i);
      const uint32_t a = s.origin[i] >> 2;
      const int ea = static_cast<int>(s.origin[i] & 3);
      const FaceEdge b = forest.across(j, a, ea);
      // The face with the smaller quadtree index owns the midpoint (the rim's faces own theirs).
      const bool a_owns = !b.valid() || a < b.face;
      mid[size_t{3} * a + ea] = m | (a_owns ? kOwned : 0);
      if (b.valid()) mid[3 * b.face + b.edge] = m | (a_owns ? 0 : kOwned);
    }
  }
}

bool PatchLayout::is_patch_level(int level) const {
  return level >= 0 && level <= finest_level() && band_end_[level] >= 0;
}

int PatchLayout::band_end(int level) const {
  assert(is_patch_level(level));
  return band_end_[level];
}

int PatchLayout::patch_level_of(int l) const {
  assert(l >= 1 && l <= finest_level());
  int a = 0;
  for (int p : patch_levels_) {
    if (p < l) a = p;
  }
  return a;
}

std::vector<uint32_t> PatchLayout::patch_vertices(TriangleId t) const {
  const int a = t.level();
  assert(is_patch_level(a) && a < finest_level());
  std::vector<uint32_t> out;
  for (int l = a + 1; l <= band_end(a); ++l) {
    // The faces of level l-1 inside t are one contiguous range in quadtree order.
    const uint64_t per = faces_per_root(l - 1 - a);
    const uint64_t first = t.index() * per;
    const FlatVector<uint32_t>& mid = owned_mid_[l - 1];
    for (uint64_t f = first; f < first + per; ++f) {
      for (int e = 0; e < 3; ++e) {
        const uint32_t m = mid[3 * f + e];
        if (m != VertexStencils::kNone && (m & kOwned)) out.push_back(m & ~kOwned);
      }
    }
  }
  return out;
}

bool apply_patch(const PatchLayout& layout, TriangleId t, std::span<const uint8_t> bytes, size_t n,
                 double quantum, std::span<double> c, std::string* error) {
  const std::vector<uint32_t> vertices = layout.patch_vertices(t);
  if (vertices.size() != n) {
    if (error) *error = "the patch's coefficient count does not match its triangle";
    return false;
  }
  std::vector<int64_t> q;
  if (!decode_coefficients(bytes, n, q, error)) return false;
  for (size_t i = 0; i < n; ++i) c[vertices[i]] = static_cast<double>(q[i]) * quantum;
  return true;
}

// The reach of a patch's wavelets in triangles of its own level a, counted across edges. A vertex
// m new at a+1 sits on an edge (v1, v2) of its owner T (patch_layout.h), and the wavelets new
// deeper in the band lie inside T's reach. Unlifted, psi_m is phi_{a+1,m}: the hat on T and the
// face across m's edge (Linear: 1 step), or a prediction stencil's span (Quadratic 3, Butterfly
// 4). Lifting (section 3.5) makes psi_m = phi_{a+1,m} - s_{v1} phi_{a,v1} - s_{v2} phi_{a,v2},
// and phi_{a,v} reaches a whole level-a neighbourhood around v, so the walk must go round v1 and
// v2: 3 steps for the hat of lifted Linear, 5 for lifted Quadratic (6 on the hemisphere, whose
// walk cannot cross the missing faces and whose boundary rule reads the far corner e1), 7 for
// lifted Butterfly, whose phi_{a,v} spans three rings round v. The counts are measured on every
// shape (patch_layout_test, ClosureReach), not estimated: with 5 rings for lifted Butterfly the
// promise failed by 2-8 cm at max_error = 0.
int closure_rings(Basis b, ShapeKind shape) {
  switch (b) {
    case Basis::kLazy:
    case Basis::kLinear:
      return 1;
    case Basis::kLiftedLinear:
    case Basis::kQuadratic:
      return 3;
    case Basis::kButterfly:
      return 4;
    case Basis::kLiftedQuadratic:
      return shape == ShapeKind::kHemisphere ? 6 : 5;
    case Basis::kLiftedButterfly:
      return 7;
    case Basis::kBioHaar:
    case Basis::kLiftedBioHaar:
      break;
  }
  return 7;  // the face bases are not served: their stop bounds are not implemented
}

}  // namespace spherelet
