#include "spherelet/core/quadrature.h"

#include <algorithm>
#include <span>
#include <stdexcept>
#include <vector>

#include "spherelet/core/parallel.h"
#include "spherelet/core/sphere.h"

namespace spherelet {

namespace {

// The areas of faces [first, first + out.size()) of level j, split over the cores.
void areas_of(const GeodesicForest& forest, int j, size_t first, std::span<double> out) {
  const auto faces = forest.faces(j);
  const auto p = forest.positions();
  parallel_for(out.size(), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const Triangle& t = faces[first + i];
      out[i] = spherical_triangle_area(p[t[0]], p[t[1]], p[t[2]]);
    }
  });
}

}  // namespace

FlatVector<double> face_areas(const GeodesicForest& forest, int j) {
  FlatVector<double> area(forest.face_count(j));
  areas_of(forest, j, 0, area);
  return area;
}

FlatVector<double> vertex_areas(const GeodesicForest& forest, int j) {
  const auto faces = forest.faces(j);
  FlatVector<double> w(forest.vertex_count(j), 0.0);
  // The areas (the costly part) a block at a time over the cores; the thirds are then added in
  // face order on one thread, so every vertex's sum is rounded as a sequential loop rounds it.
  constexpr size_t kBlock = size_t{1} << 17;
  std::vector<double> area(std::min(kBlock, faces.size()));
  for (size_t first = 0; first < faces.size(); first += kBlock) {
    const size_t n = std::min(kBlock, faces.size() - first);
    areas_of(forest, j, first, std::span<double>(area).first(n));
    for (size_t i = 0; i < n; ++i) {
      const double third = area[i] / 3;
      for (uint32_t v : faces[first + i]) w[v] += third;
    }
  }
  return w;
}

double ring_weight(std::span<const double> areas) {
  if (areas.size() > kMaxRing)
    throw std::invalid_argument("more faces around a vertex than a ring holds");
  std::array<double, kMaxRing> sorted;
  std::copy(areas.begin(), areas.end(), sorted.begin());
  std::sort(sorted.begin(), sorted.begin() + static_cast<ptrdiff_t>(areas.size()));
  double sum = 0;
  for (size_t k = 0; k < areas.size(); ++k) sum += sorted[k] / 3;
  return sum;
}

namespace {

// The areas of the level-j faces around corner `slot` of `face`, walking across the edges at the
// corner one way round and, if a boundary stops the walk, the other way from the start (as
// id_geometry.cpp walks a ring of ids).
size_t ring_areas(const GeodesicForest& forest, int j, uint32_t face, int slot,
                  std::span<const double> area, std::array<double, kMaxRing>& out) {
  size_t n = 0;
  out[n++] = area[face];
  uint32_t f = face;
  int s = slot;
  for (;;) {
    const FaceEdge e = forest.across(j, f, (s + 1) % 3);
    if (!e.valid()) break;
    if (e.face == face) return n;
    f = static_cast<uint32_t>(e.face);
    s = (e.edge + 1) % 3;  // shared edges run opposite ways
    if (n == kMaxRing) throw std::logic_error("a vertex with more faces than a ring holds");
    out[n++] = area[f];
  }
  f = face;
  s = slot;
  for (;;) {
    const FaceEdge e = forest.across(j, f, (s + 2) % 3);
    if (!e.valid()) break;
    f = static_cast<uint32_t>(e.face);
    s = (e.edge + 2) % 3;
    if (n == kMaxRing) throw std::logic_error("a vertex with more faces than a ring holds");
    out[n++] = area[f];
  }
  return n;
}

}  // namespace

FlatVector<double> ring_vertex_areas(const GeodesicForest& forest, int j) {
  const FlatVector<double> area = face_areas(forest, j);
  const auto faces = forest.faces(j);
  // One corner (face << 2 | slot) per vertex: any face around it starts its walk.
  FlatVector<uint32_t> corner(forest.vertex_count(j));
  for (size_t f = 0; f < faces.size(); ++f) {
    for (uint32_t s = 0; s < 3; ++s) corner[faces[f][s]] = static_cast<uint32_t>(f << 2) | s;
  }
  FlatVector<double> w(corner.size());
  std::array<double, kMaxRing> ring;
  for (size_t v = 0; v < w.size(); ++v) {
    const size_t n =
        ring_areas(forest, j, corner[v] >> 2, static_cast<int>(corner[v] & 3), area, ring);
    w[v] = ring_weight(std::span<const double>(ring.data(), n));
  }
  return w;
}

std::array<Vec3, 3> face_rule_points(const Vec3& a, const Vec3& b, const Vec3& c) {
  return {normalized(b + c), normalized(c + a), normalized(a + b)};
}

FlatVector<std::array<double, 3>> face_square_moments(const GeodesicForest& forest, int j) {
  const auto faces = forest.faces(j);
  const auto p = forest.positions();
  FlatVector<std::array<double, 3>> m(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    std::array<double, 3> sum{0, 0, 0};
    for (const Vec3& q : face_rule_points(p[faces[f][0]], p[faces[f][1]], p[faces[f][2]])) {
      sum[0] += q.x * q.x;
      sum[1] += q.y * q.y;
      sum[2] += q.z * q.z;
    }
    m[f] = {sum[0] / 3, sum[1] / 3, sum[2] / 3};
  }
  return m;
}

FlatVector<double> sample_vertices(const GeodesicForest& forest, int j, const SphereFunction& f) {
  const auto p = forest.positions();
  FlatVector<double> out(forest.vertex_count(j));
  for (size_t k = 0; k < out.size(); ++k) out[k] = f(p[k]);
  return out;
}

FlatVector<double> sample_faces(const GeodesicForest& forest, int j, const SphereFunction& f) {
  const auto faces = forest.faces(j);
  const auto p = forest.positions();
  FlatVector<double> out(faces.size());
  for (size_t k = 0; k < faces.size(); ++k) {
    double sum = 0;
    for (const Vec3& q : face_rule_points(p[faces[k][0]], p[faces[k][1]], p[faces[k][2]])) {
      sum += f(q);
    }
    out[k] = sum / 3;
  }
  return out;
}

}  // namespace spherelet
