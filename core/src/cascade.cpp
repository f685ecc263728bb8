#include "spherelet/core/cascade.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "spherelet/core/quadrature.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {

FlatVector<double> cascade_scaling_function(const WaveletTransform& t, int j, size_t k, int level) {
  assert(j <= level && level <= t.forest().level() && k < t.coefficient_count(j));
  FlatVector<double> c(t.coefficient_count(level), 0.0);
  c[k] = 1;
  t.synthesise(c, j, level);
  return c;
}

FlatVector<double> cascade_wavelet(const WaveletTransform& t, int j, size_t m, int level) {
  assert(j < level && level <= t.forest().level());
  FlatVector<double> c(t.coefficient_count(level), 0.0);
  // Vertex gammas are stored at their vertex; face gammas after the level's lambdas.
  const size_t index = is_face_basis(t.basis()) ? t.coefficient_count(j) + m : m;
  assert(index < t.coefficient_count(j + 1));
  c[index] = 1;
  t.synthesise(c, j, level);
  return c;
}

std::vector<FlatVector<double>> scaling_integrals(const VertexTransform& t, int level) {
  const GeodesicForest& f = t.forest();
  assert(level <= f.level());
  std::vector<FlatVector<double>> out(static_cast<size_t>(level) + 1);
  FlatVector<double> integral = vertex_areas(f, level);
  for (int j = level; j >= 0; --j) {
    out[static_cast<size_t>(j)].assign(integral.begin(), integral.begin() + f.vertex_count(j));
    if (j == 0) break;
    const PredictionStencil& p = t.prediction(j - 1);
    for (size_t i = 0; i < p.count; ++i) {
      const double im = integral[p.first_vertex + i];
      for (int k = 0; k < p.sites; ++k) integral[p.site[k][i]] += p.weight_of(k, i) * im;
    }
  }
  return out;
}

WaveletIntegrals::WaveletIntegrals(const VertexTransform& t, const VertexTransform* weights)
    : t_(t), weights_(weights != nullptr ? *weights : t) {
  const GeodesicForest& f = t.forest();
  start_.resize(f.level());
  entry_.resize(f.level());
  value_.assign(f.vertex_count(f.level()), 0.0);
  on_.assign(value_.size(), 0);
}

void WaveletIntegrals::stencils_at(int j) {
  auto& start = start_[j];
  if (!start.empty()) return;
  const GeodesicForest& f = t_.forest();
  const PredictionStencil& p = t_.prediction(j);
  start.assign(f.vertex_count(j) + 1, 0);
  for (size_t i = 0; i < p.count; ++i) {
    for (int k = 0; k < p.sites; ++k) ++start[p.site[k][i] + 1];
  }
  for (size_t v = 1; v < start.size(); ++v) start[v] += start[v - 1];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  entry_[j].resize(start.back());
  for (size_t i = 0; i < p.count; ++i) {
    for (int k = 0; k < p.sites; ++k) {
      entry_[j][fill[p.site[k][i]]++] = static_cast<uint32_t>(i << 3 | static_cast<size_t>(k));
    }
  }
}

void WaveletIntegrals::set(uint32_t v, double x) {
  if (!on_[v]) {
    on_[v] = 1;
    touched_.push_back(v);
  }
  value_[v] += x;
}

void WaveletIntegrals::faces_at(int level) {
  if (face_level_ == level) return;
  const GeodesicForest& f = t_.forest();
  const auto faces = f.faces(level);
  face_start_.assign(f.vertex_count(level) + 1, 0);
  for (const Triangle& t : faces) {
    for (uint32_t v : t) ++face_start_[v + 1];
  }
  for (size_t v = 1; v < face_start_.size(); ++v) face_start_[v] += face_start_[v - 1];
  std::vector<uint32_t> fill(face_start_.begin(), face_start_.end() - 1);
  face_.resize(face_start_.back());
  for (uint32_t k = 0; k < faces.size(); ++k) {
    for (uint32_t v : faces[k]) face_[fill[v]++] = k;
  }
  area_ = face_areas(f, level);
  face_level_ = level;
}

namespace {

// The integral of |g| over a flat triangle of area a where g is linear with corner values x.
double abs_integral(double a, std::array<double, 3> x) {
  const double sum = x[0] + x[1] + x[2];
  int negative = 0;
  for (double v : x) negative += v < 0;
  if (negative == 0 || negative == 3) return a * std::abs(sum) / 3;
  // The corner alone on its side of zero, c, cuts off the triangle (c, its edges' zeros) of area
  // a t1 t2 over which g runs from c to 0: its integral is that area times c / 3.
  const bool alone_negative = negative == 1;
  int c = 0;
  for (int k = 0; k < 3; ++k) {
    if ((x[k] < 0) == alone_negative) c = k;
  }
  const double xc = x[c], x1 = x[(c + 1) % 3], x2 = x[(c + 2) % 3];
  const double corner = a * (xc / (xc - x1)) * (xc / (xc - x2)) * xc / 3;
  return std::abs(a * sum / 3 - 2 * corner);
}

}  // namespace

WaveletIntegrals::Integrals WaveletIntegrals::of(int j, size_t m, int level) {
  const GeodesicForest& f = t_.forest();
  assert(j < level && level <= f.level() && m >= f.vertex_count(j) && m < f.vertex_count(j + 1));
  for (uint32_t v : touched_) {
    value_[v] = 0;
    on_[v] = 0;
  }
  touched_.clear();
  // SynthesisI at level j: lambda_{j,v1} = -s_{v1}, lambda_{j,v2} = -s_{v2} (section 3.5).
  const PredictionStencil& p = t_.prediction(j);
  const size_t i = m - p.first_vertex;
  if (!weights_.lift_v1(j).empty()) {
    set(p.site[0][i], -weights_.lift_v1(j)[i]);
    set(p.site[1][i], -weights_.lift_v2(j)[i]);
  }
  set(static_cast<uint32_t>(m), 1.0);  // gamma_{j,m}, added to m's prediction below
  for (int l = j; l < level; ++l) {
    stencils_at(l);
    const PredictionStencil& q = t_.prediction(l);
    const auto& start = start_[l];
    const auto& entry = entry_[l];
    const size_t n = touched_.size();
    for (size_t a = 0; a < n; ++a) {
      const uint32_t k = touched_[a];
      if (k >= q.first_vertex) continue;  // not a vertex of level l
      const double x = value_[k];
      if (x == 0) continue;
      for (uint32_t e = start[k]; e < start[k + 1]; ++e) {
        const size_t n_i = entry[e] >> 3;
        const int slot = static_cast<int>(entry[e] & 7);
        set(static_cast<uint32_t>(q.first_vertex + n_i), q.weight_of(slot, n_i) * x);
      }
    }
  }
  faces_at(level);
  const auto faces = f.faces(level);
  Integrals out;
  for (uint32_t v : touched_) {
    if (v >= f.vertex_count(level)) continue;
    for (uint32_t e = face_start_[v]; e < face_start_[v + 1]; ++e) {
      const Triangle& t = faces[face_[e]];
      // Each face once: at its lowest-numbered corner on the support.
      uint32_t first = UINT32_MAX;
      for (uint32_t c : t) {
        if (on_[c]) first = std::min(first, c);
      }
      if (first != v) continue;
      const std::array<double, 3> x = {value_[t[0]], value_[t[1]], value_[t[2]]};
      const double a = area_[face_[e]];
      out.integral += a * (x[0] + x[1] + x[2]) / 3;
      out.mass += abs_integral(a, x);
    }
  }
  return out;
}

}  // namespace spherelet
