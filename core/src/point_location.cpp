#include "spherelet/core/point_location.h"

#include <cassert>
#include <cmath>

#include "spherelet/core/subdivision.h"

namespace spherelet {
namespace {

// Tolerance of the root test, in units of the triple product (about radians at root size): a
// point on a root edge, or the hemisphere's equator, must not fall between two roots.
constexpr double kRootSlack = 1e-12;

// a . (b x p), which is > 0 when p is left of the great circle a -> b, evaluated as
// (a x (b - a)) . (p - a): the same value, but the plain triple product loses everything to
// cancellation once a and b are a few nanoradians apart (level 29), while differences of nearby
// unit vectors are exact.
double side(const Vec3& a, const Vec3& b, const Vec3& p) {
  return dot(cross(a, b - a), p - a);
}

// The child of the triangle with midpoints m that holds p. Beyond the central child's edge e lies
// child e + 1; when round-off puts p beyond two of them (near a midpoint), the farther one wins.
int child_holding(const Corners& m, const Vec3& p) {
  int best = 0;
  double lowest = 0;
  for (int e = 0; e < 3; ++e) {
    const double s = side(m[(e + 1) % 3], m[(e + 2) % 3], p);
    if (s < lowest) {
      lowest = s;
      best = e + 1;
    }
  }
  return best;
}

// The first root that holds p; several may when p is on a root edge or corner.
std::optional<uint32_t> root_holding(const BaseShape& shape, const Vec3& p) {
  for (uint32_t r = 0; r < shape.root_count(); ++r) {
    const Corners t = root_corners(shape, r);
    if (in_spherical_triangle(p, t[0], t[1], t[2], kRootSlack)) return r;
  }
  return std::nullopt;  // only the hemisphere has uncovered points
}

}  // namespace

bool belongs_to(const BaseShape& shape, TriangleId id) {
  return id.valid() && id.root_index() < shape.root_count();
}

std::optional<std::array<Vec3, 3>> triangle_vertices(const BaseShape& shape, TriangleId id) {
  if (!belongs_to(shape, id)) return std::nullopt;
  Corners t = root_corners(shape, id.root_index());
  for (int k = 1; k <= id.level(); ++k) t = child_of(t, midpoints(t), id.child_position(k));
  return t;
}

std::optional<IdEdge> edge_neighbour(const BaseShape& shape, TriangleId id, int edge) {
  if (!belongs_to(shape, id) || edge < 0 || edge > 2) return std::nullopt;
  // Walk down from the root, carrying the neighbour across `edge` of the ancestor at each level:
  // child_across needs the parent's neighbour only when the child's edge lies on the parent's
  // edge of the same number, so one FaceEdge of state is enough. Face numbers are index().
  FaceEdge g = shape.across[id.root_index()][edge];
  uint64_t parent = id.root_index();
  for (int k = 1; k <= id.level(); ++k) {
    const int c = id.child_position(k);
    g = child_across(parent, c, edge, [g](int) { return g; });
    parent = 4 * parent + static_cast<uint64_t>(c);
  }
  if (!g.valid()) return std::nullopt;  // across the hemisphere's boundary
  return IdEdge{TriangleId::from_index(id.level(), g.face), g.edge};
}

std::optional<TriangleId> locate(const BaseShape& shape, const Vec3& p, int level) {
  return locate_until(shape, p, level, [](TriangleId) { return false; });
}

std::optional<TriangleId> locate_until(const BaseShape& shape, const Vec3& p, int level,
                                       const std::function<bool(TriangleId)>& stop,
                                       std::array<Vec3, 3>* corners) {
  assert(level >= 0 && level <= TriangleId::kMaxLevel);
  const std::optional<Vec3> u = unit_direction(p);
  if (!u) return std::nullopt;
  const std::optional<uint32_t> root = root_holding(shape, *u);
  if (!root) return std::nullopt;
  TriangleId id = TriangleId::root(*root);
  Corners t = root_corners(shape, *root);
  for (int k = 0; k < level && !stop(id); ++k) {
    const Corners m = midpoints(t);
    const int c = child_holding(m, *u);
    t = child_of(t, m, c);
    id = id.child(c);
  }
  if (corners != nullptr) *corners = t;
  return id;
}

std::optional<TriangleId> locate(const BaseShape& shape, LatLon p, int level) {
  return locate(shape, to_unit_vector(p), level);
}

std::optional<Vec3> unit_direction(const Vec3& p) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return std::nullopt;
  // Dividing by the largest component first keeps tiny and huge inputs from under- or
  // overflowing in the norm.
  const double m = std::fmax(std::fabs(p.x), std::fmax(std::fabs(p.y), std::fabs(p.z)));
  if (m == 0) return std::nullopt;
  return normalized({p.x / m, p.y / m, p.z / m});
}

}  // namespace spherelet
