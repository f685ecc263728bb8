#include "spherelet/core/base_shape.h"

#include <array>
#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace spherelet {
namespace {

Vec3 from_lat_lon_degrees(double lat, double lon) {
  const double la = lat * std::numbers::pi / 180, lo = lon * std::numbers::pi / 180;
  return {std::cos(la) * std::cos(lo), std::cos(la) * std::sin(lo), std::sin(la)};
}

// Rodrigues' rotation of v about the unit axis k by angle a.
Vec3 rotate(const Vec3& v, const Vec3& k, double a) {
  return v * std::cos(a) + cross(k, v) * std::sin(a) + k * (dot(k, v) * (1 - std::cos(a)));
}

// Finds, for each face edge, the face on the other side by matching vertex pairs. Only runs on
// the few root faces, so a quadratic search is fine.
void link_neighbours(BaseShape& shape) {
  const auto n = shape.faces.size();
  shape.across.assign(n, {});
  for (size_t f = 0; f < n; ++f) {
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = shape.faces[f][(e + 1) % 3], b = shape.faces[f][(e + 2) % 3];
      for (size_t g = 0; g < n; ++g) {
        for (int k = 0; k < 3 && g != f; ++k) {
          // The neighbour runs the shared edge the other way round.
          if (shape.faces[g][(k + 1) % 3] == b && shape.faces[g][(k + 2) % 3] == a) {
            shape.across[f][e] = {g, static_cast<uint8_t>(k)};
          }
        }
      }
    }
  }
}

void orient_outward(BaseShape& shape) {
  for (auto& t : shape.faces) {
    const Vec3 &a = shape.vertices[t[0]], &b = shape.vertices[t[1]], &c = shape.vertices[t[2]];
    if (triple(a, b, c) < 0) std::swap(t[1], t[2]);
  }
}

BaseShape make_tetrahedron() {
  BaseShape s{ShapeKind::kTetrahedron, {}, {}, {}};
  // The alternate corners of a cube, turned by 0.5 rad about (1, 2, 3): no vertex on a
  // coordinate axis and no mirror plane of the shape on a coordinate plane. Either symmetry makes
  // the x^2, y^2, z^2 moments of neighbouring sites coincide, and the Quadratic and lifted
  // Bio-Haar systems (sections 3.4, 3.6) lose rank there.
  const double c = 1 / std::sqrt(3.0);
  for (const Vec3& v : {Vec3{c, c, c}, Vec3{c, -c, -c}, Vec3{-c, c, -c}, Vec3{-c, -c, c}}) {
    s.vertices.push_back(rotate(v, normalized({1, 2, 3}), 0.5));
  }
  s.faces = {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {1, 3, 2}};
  return s;
}

BaseShape make_octahedron() {
  BaseShape s{ShapeKind::kOctahedron, {}, {}, {}};
  // The equatorial vertices sit at longitudes 30 + 90k rather than on the axes: with edges on
  // the coordinate planes, faces mirrored across them would share their x^2, y^2, z^2 moments,
  // and the lifted Bio-Haar systems of the faces at the poles would lose rank (section 3.6).
  s.vertices = {{0, 0, 1}};
  for (int k = 0; k < 4; ++k) s.vertices.push_back(from_lat_lon_degrees(0, 30 + 90.0 * k));
  s.vertices.push_back({0, 0, -1});
  // The four northern faces first: they are the hemisphere's roots.
  for (uint32_t k = 0; k < 4; ++k) s.faces.push_back({0, 1 + k, 1 + (k + 1) % 4});
  for (uint32_t k = 0; k < 4; ++k) s.faces.push_back({5, 1 + (k + 1) % 4, 1 + k});
  return s;
}

BaseShape make_icosahedron() {
  // Poles on vertices, two rings of five at latitude +-atan(1/2) offset by 36 degrees.
  BaseShape s{ShapeKind::kIcosahedron, {}, {}, {}};
  const double lat = std::atan(0.5) * 180 / std::numbers::pi;
  s.vertices.push_back({0, 0, 1});
  for (int k = 0; k < 5; ++k) s.vertices.push_back(from_lat_lon_degrees(lat, 72.0 * k));
  for (int k = 0; k < 5; ++k) s.vertices.push_back(from_lat_lon_degrees(-lat, 36 + 72.0 * k));
  s.vertices.push_back({0, 0, -1});
  for (uint32_t k = 0; k < 5; ++k) s.faces.push_back({0, 1 + k, 1 + (k + 1) % 5});
  for (uint32_t k = 0; k < 5; ++k) s.faces.push_back({1 + k, 6 + k, 1 + (k + 1) % 5});
  for (uint32_t k = 0; k < 5; ++k) s.faces.push_back({6 + k, 6 + (k + 1) % 5, 1 + (k + 1) % 5});
  for (uint32_t k = 0; k < 5; ++k) s.faces.push_back({11, 6 + (k + 1) % 5, 6 + k});
  return s;
}

BaseShape make_hemisphere() {
  BaseShape s = make_octahedron();
  s.kind = ShapeKind::kHemisphere;
  s.vertices.pop_back();  // the south pole
  s.faces.resize(4);
  return s;
}

BaseShape build(ShapeKind kind) {
  BaseShape s;
  switch (kind) {
    case ShapeKind::kTetrahedron:
      s = make_tetrahedron();
      break;
    case ShapeKind::kOctahedron:
      s = make_octahedron();
      break;
    case ShapeKind::kIcosahedron:
      s = make_icosahedron();
      break;
    case ShapeKind::kHemisphere:
      s = make_hemisphere();
      break;
  }
  orient_outward(s);
  link_neighbours(s);
  return s;
}

constexpr std::array kShapes = {ShapeKind::kTetrahedron, ShapeKind::kOctahedron,
                                ShapeKind::kIcosahedron, ShapeKind::kHemisphere};
constexpr std::array<std::string_view, 4> kShapeNames = {"tetrahedron", "octahedron", "icosahedron",
                                                         "hemisphere"};

}  // namespace

double BaseShape::total_area() const {
  return closed() ? 4 * std::numbers::pi : 2 * std::numbers::pi;
}

const BaseShape& base_shape(ShapeKind kind) {
  static const std::array<BaseShape, 4> shapes = {build(kShapes[0]), build(kShapes[1]),
                                                  build(kShapes[2]), build(kShapes[3])};
  return shapes[static_cast<size_t>(kind)];
}

std::string_view shape_name(ShapeKind kind) {
  return kShapeNames[static_cast<size_t>(kind)];
}

std::optional<ShapeKind> parse_shape(std::string_view name) {
  for (size_t i = 0; i < kShapes.size(); ++i) {
    if (kShapeNames[i] == name) return kShapes[i];
  }
  return std::nullopt;
}

std::span<const ShapeKind> all_shapes() {
  return kShapes;
}

}  // namespace spherelet
