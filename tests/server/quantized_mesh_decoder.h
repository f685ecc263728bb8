#pragma once

// A quantized-mesh-1.0 decoder written from Cesium's specification for the tests (nothing of the
// server's encoder): little-endian fields, zigzag deltas, high-water-mark indices, the edge lists
// and the oct-encoded normals extension.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace spherelet::server::testing {

struct Mesh {
  std::array<double, 3> centre{}, sphere_centre{}, horizon{};  // body-fixed metres
  double sphere_radius = 0;
  double min_height = 0, max_height = 0, bound = 0;
  std::vector<int> u, v;
  std::vector<double> height;
  std::vector<uint32_t> triangles;
  std::vector<uint32_t> edges[4];  // west, south, east, north
  std::vector<std::array<double, 3>> normals;
};

inline Mesh parse_quantized_mesh(const std::string& b) {
  size_t at = 0;
  auto get = [&]<typename T>(T) {
    T v;
    EXPECT_LE(at + sizeof(T), b.size());
    std::memcpy(&v, b.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
  };
  Mesh m;
  for (double& x : m.centre) x = get(double{});
  m.min_height = get(float{});
  m.max_height = get(float{});
  for (double& x : m.sphere_centre) x = get(double{});
  m.sphere_radius = get(double{});
  for (double& x : m.horizon) x = get(double{});
  const uint32_t n = get(uint32_t{});
  auto decode = [&](std::vector<int>& out) {
    int value = 0;
    for (uint32_t k = 0; k < n; ++k) {
      const uint16_t z = get(uint16_t{});
      value += (z >> 1) ^ -(z & 1);
      out.push_back(value);
    }
  };
  std::vector<int> h;
  decode(m.u);
  decode(m.v);
  decode(h);
  for (int q : h) m.height.push_back(m.min_height + q / 32767.0 * (m.max_height - m.min_height));
  const bool wide = n > 65536;
  while (at % (wide ? 4 : 2) != 0) ++at;
  auto index = [&]() -> uint32_t { return wide ? get(uint32_t{}) : get(uint16_t{}); };
  const uint32_t triangles = get(uint32_t{});
  uint32_t highest = 0;
  for (uint32_t k = 0; k < 3 * triangles; ++k) {
    const uint32_t code = index();
    m.triangles.push_back(highest - code);
    if (code == 0) ++highest;
  }
  for (auto& e : m.edges) {
    const uint32_t count = get(uint32_t{});
    for (uint32_t k = 0; k < count; ++k) e.push_back(index());
  }
  while (at < b.size()) {
    const uint8_t id = get(uint8_t{});
    const uint32_t length = get(uint32_t{});
    if (id == 1) {
      for (uint32_t k = 0; k < n; ++k) {
        double x = get(uint8_t{}) / 255.0 * 2 - 1, y = get(uint8_t{}) / 255.0 * 2 - 1;
        const double z = 1 - std::abs(x) - std::abs(y);
        if (z < 0) {
          const double ox = x;
          x = (1 - std::abs(y)) * (ox >= 0 ? 1 : -1);
          y = (1 - std::abs(ox)) * (y >= 0 ? 1 : -1);
        }
        const double l = std::sqrt(x * x + y * y + z * z);
        m.normals.push_back({x / l, y / l, z / l});
      }
    } else {
      at += length;
    }
  }
  EXPECT_EQ(at, b.size());
  return m;
}

}  // namespace spherelet::server::testing
