#include "spherelet/core/deep_refinement.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "spherelet/core/id_geometry.h"
#include "spherelet/core/id_stencil.h"
#include "spherelet/core/parallel.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/sparse_on_dense.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/subdivision.h"

namespace spherelet {
namespace {

using Values = std::array<double, 3>;

double area(const Corners& c) {
  return spherical_triangle_area(c[0], c[1], c[2]);
}

// lambda of a face basis at the finest level: the face rule of quadrature.h's sample_faces.
double face_rule_average(const Corners& c, const SphereFunction& f) {
  double sum = 0;
  for (const Vec3& q : face_rule_points(c[0], c[1], c[2])) sum += f(q);
  return sum / 3;
}

struct Average {
  double lambda = 0;
  double area = 0;  // summed over the finest level, as FaceTransform's areas
};

// Bio-Haar's lambda_* = sum_i a_i lambda_i / a, in face_transform.cpp's order of operations.
Average parent_average(const std::array<Average, 4>& child) {
  const double a = child[0].area + child[1].area + child[2].area + child[3].area;
  const double l = (child[0].area * child[0].lambda + child[1].area * child[1].lambda +
                    child[2].area * child[2].lambda + child[3].area * child[3].lambda) /
                   (child[0].area + child[1].area + child[2].area + child[3].area);
  return {l, a};
}

// The average of the finest level's samples over a face, depth first.
Average face_average(const Corners& c, int level, int finest, const SphereFunction& f) {
  if (level == finest) return {face_rule_average(c, f), area(c)};
  const Corners m = midpoints(c);
  std::array<Average, 4> child;
  for (int k = 0; k < 4; ++k) child[k] = face_average(child_of(c, m, k), level + 1, finest, f);
  return parent_average(child);
}

void check(const DeepRefinementOptions& o) {
  if (o.level < 0 || o.level > TriangleId::kMaxLevel) {
    throw std::invalid_argument("deep refinement level must be in 0..29, got " +
                                std::to_string(o.level));
  }
  if (!(o.threshold >= 0) || !std::isfinite(o.threshold)) {
    throw std::invalid_argument("the threshold must be finite and >= 0");
  }
  if (!(o.range > 0) || !std::isfinite(o.range)) {
    throw std::invalid_argument("the range max f - min f must be finite and > 0");
  }
  if (o.lifting_depth < 0 || o.lifting_depth > TriangleId::kMaxLevel) {
    throw std::invalid_argument("the lifting depth must be in 0..29");
  }
}

// The depth-first search of section 4.3. Only the triangles kept subdivided are recorded, in
// preorder (parents first), so pruning a subtree is truncating the list back to where it began.
class Search {
 public:
  Search(const DeepRefinementOptions& o, const SphereFunction& f)
      : shape_(base_shape(o.shape)),
        f_(f),
        faces_(is_face_basis(o.basis)),
        kind_(faces_ ? Predictor::kLazy : predictor(o.basis)),
        finest_(o.level),
        bound_(o.threshold * o.range),
        geometry_(shape_) {
    // The sites whose positions the prediction reads: Quadratic solves its weights from them
    // (with e1 for a missing f2), Butterfly evaluates f at all eight.
    for (int k = 0; k < 8; ++k) {
      needs_[k] = kind_ == Predictor::kButterfly || (kind_ == Predictor::kQuadratic && k < 5);
    }
  }

  void run() {
    for (uint32_t r = 0; r < shape_.root_count(); ++r) {
      const TriangleId id = TriangleId::root(r);
      const Corners c = root_corners(shape_, r);
      if (faces_) {
        explore_faces(id, c);
      } else {
        explore_vertices(id, c, {f_(c[0]), f_(c[1]), f_(c[2])});
      }
    }
  }

  const std::vector<TriangleId>& kept() const { return kept_; }
  uint64_t visited() const { return visited_; }
  size_t peak() const { return peak_; }
  size_t bytes() const { return kept_.capacity() * sizeof(TriangleId) + geometry_.memory_bytes(); }

 private:
  size_t open(TriangleId id) {
    const size_t mark = kept_.size();
    kept_.push_back(id);
    peak_ = std::max(peak_, kept_.size());
    return mark;
  }

  // AnalysisI of the vertex on edge e of `id` against section 5's threshold. `id` owns the edge.
  bool large_gamma(TriangleId id, int e, const Corners& c, const Values& fc, double fm) {
    const EdgeStencil s =
        edge_stencil_with(id, e, [this](TriangleId f, int k) { return geometry_.across(f, k); });
    std::array<Vec3, 8> pos{};
    pos[0] = c[(e + 1) % 3];
    pos[1] = c[(e + 2) % 3];
    pos[2] = c[e];
    for (int k = 3; k < 8; ++k) {
      if (needs_[k] && s.site[k].valid())
        pos[k] = geometry_.corners(s.site[k].face)[s.site[k].slot];
    }
    const SitePrediction p = site_prediction(kind_, s, pos);
    std::array<double, 8> value{};
    for (int k = 0; k < p.count; ++k) {
      const int r = p.raw[k];
      value[k] = r == 0 ? fc[(e + 1) % 3] : r == 1 ? fc[(e + 2) % 3] : r == 2 ? fc[e] : f_(pos[r]);
    }
    const double gamma = fm - predicted_value(p, value);
    const double supp = area(c) + (s.site[3].valid() ? area(geometry_.corners(s.site[3].face))
                                                     : 0.0);  // faces A, B
    return std::abs(gamma) * std::sqrt(supp) >= bound_;
  }

  bool owns(TriangleId id, int e) {
    const auto b = geometry_.across(id, e);
    return !b || b->id.index() > id.index();
  }

  // True when the subtree of id holds a gamma above the threshold (and so stays subdivided).
  bool explore_vertices(TriangleId id, const Corners& c, const Values& fc) {
    ++visited_;
    if (id.level() == finest_) return false;
    const size_t mark = open(id);
    const Corners m = midpoints(c);
    const Values fm = {f_(m[0]), f_(m[1]), f_(m[2])};
    bool large = false;
    for (int e = 0; e < 3; ++e) {
      if (!large && owns(id, e)) large = large_gamma(id, e, c, fc, fm[e]);
    }
    for (int k = 0; k < 4; ++k) {
      large |= explore_vertices(id.child(k), child_of(c, m, k), child_of(fc, fm, k));
    }
    if (!large) kept_.resize(mark);  // on the way out: deallocate the quiet subtree
    return large;
  }

  // The face bases' search returns the face's average; `large` as above.
  Average explore_faces(TriangleId id, const Corners& c, bool* large_out = nullptr) {
    ++visited_;
    const int j = id.level();
    if (j == finest_) return {face_rule_average(c, f_), area(c)};
    const size_t mark = open(id);
    const Corners m = midpoints(c);
    std::array<Average, 4> child;
    bool large = false;
    for (int k = 0; k < 4; ++k) {
      bool below = false;
      child[k] = explore_faces(id.child(k), child_of(c, m, k), &below);
      large |= below;
    }
    const Average a = parent_average(child);
    const double supp = std::sqrt(area(c));  // the parent face, as threshold.h
    for (int k = 1; k <= 3; ++k)
      large |= std::abs(0.5 * (child[k].lambda - a.lambda)) * supp >= bound_;
    if (!large) kept_.resize(mark);
    if (large_out != nullptr) *large_out = large;
    return a;
  }

  const BaseShape& shape_;
  const SphereFunction& f_;
  bool faces_;
  Predictor kind_;
  int finest_;
  double bound_;
  IdGeometryCache geometry_;  // corners and neighbours near the path, O(1) each
  std::array<bool, 8> needs_{};
  std::vector<TriangleId> kept_;
  uint64_t visited_ = 0;
  size_t peak_ = 0;
};

// lambda at the forest's finest present level: f at the vertices, or the face averages of the
// finest explored level over the leaves.
FlatVector<double> sample(const SparseForest& forest, Basis basis, int finest,
                          const SphereFunction& f) {
  if (!is_face_basis(basis)) {
    FlatVector<double> c(forest.vertex_count());
    for (uint32_t v = 0; v < c.size(); ++v) c[v] = f(forest.position(v));
    return c;
  }
  FlatVector<double> c(forest.triangle_count(), 0.0);
  for (uint32_t t = 0; t < forest.triangle_count(); ++t) {
    if (forest.subdivided(t)) continue;
    const TriangleId id = forest.id(t);
    c[t] = face_average(forest.corner_positions(id), id.level(), finest, f).lambda;
  }
  return c;
}

// Every leaf `depth` levels further, but not below `finest`, where the search has no data.
void refine_leaves(SparseForest& forest, int depth, int finest) {
  for (int pass = 0; pass < depth; ++pass) {
    std::vector<TriangleId> leaves;
    for (uint32_t t = 0; t < forest.triangle_count(); ++t) {
      if (!forest.subdivided(t) && forest.id(t).level() < finest) leaves.push_back(forest.id(t));
    }
    if (leaves.empty()) return;
    for (TriangleId id : leaves) forest.refine(id);
  }
}

void range_below(const Corners& c, int level, int finest, const SphereFunction& f, double* lo,
                 double* hi) {
  if (level == finest) return;
  const Corners m = midpoints(c);
  for (const Vec3& p : m) {
    const double v = f(p);
    *lo = std::min(*lo, v);
    *hi = std::max(*hi, v);
  }
  for (int k = 0; k < 4; ++k) range_below(child_of(c, m, k), level + 1, finest, f, lo, hi);
}

}  // namespace

DeepRefinement deep_refinement(const DeepRefinementOptions& options, const SphereFunction& f) {
  check(options);
  Search search(options, f);
  search.run();
  DeepRefinement out;
  out.forest = std::make_unique<SparseForest>(options.shape, restriction_for(options.basis));
  for (TriangleId id : search.kept()) out.forest->refine(id);  // parents come first
  out.stats.visited = search.visited();
  out.stats.peak_held = search.peak();
  out.stats.kept = search.kept().size();
  out.stats.restriction_added = out.forest->subdivided_count() - search.kept().size();
  if (is_lifted(options.basis)) refine_leaves(*out.forest, options.lifting_depth, options.level);
  out.stats.lifting_added =
      out.forest->subdivided_count() - search.kept().size() - out.stats.restriction_added;
  const SparseQuadrature quadrature{is_face_basis(options.basis) ? options.level : -1};
  out.transform = std::make_unique<SparseTransform>(*out.forest, options.basis, quadrature);
  out.coefficients = sample(*out.forest, options.basis, options.level, f);
  out.transform->analyse(out.coefficients);
  out.count = apply_threshold(*out.transform, out.coefficients, options.threshold, options.range);
  out.stats.peak_bytes = search.bytes() + out.forest->memory_bytes() +
                         out.transform->memory_bytes() +
                         out.coefficients.capacity() * sizeof(double);
  return out;
}

double sampled_range(ShapeKind shape, int level, const SphereFunction& f) {
  if (level < 0 || level > TriangleId::kMaxLevel) {
    throw std::invalid_argument("level must be in 0..29");
  }
  const BaseShape& s = base_shape(shape);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& p : s.vertices) {
    lo = std::min(lo, f(p));
    hi = std::max(hi, f(p));
  }
  for (uint32_t r = 0; r < s.root_count(); ++r)
    range_below(root_corners(s, r), 0, level, f, &lo, &hi);
  return hi - lo;
}

std::vector<DeepRefinementPoint> deep_refinement_curve(const DeepRefinementOptions& options,
                                                       const SphereFunction& f,
                                                       std::span<const double> thresholds,
                                                       int error_level) {
  check(options);
  if (error_level >= 0 &&
      (error_level < options.level || error_level > GeodesicForest::kMaxLevel)) {
    throw std::invalid_argument("the error level must be in " + std::to_string(options.level) +
                                ".." + std::to_string(GeodesicForest::kMaxLevel));
  }
  // The oracles run side by side, one per core (each holds only its output, section 4.3).
  std::vector<DeepRefinementPoint> points(thresholds.size());
  std::vector<DeepRefinement> runs(thresholds.size());
  std::vector<std::function<void()>> tasks;
  for (size_t i = 0; i < thresholds.size(); ++i) {
    tasks.emplace_back([&, i] {
      DeepRefinementOptions o = options;
      o.threshold = thresholds[i];
      const auto start = std::chrono::steady_clock::now();
      DeepRefinement run = deep_refinement(o, f);
      DeepRefinementPoint& p = points[i];
      p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      p.threshold = thresholds[i];
      p.coefficients = run.count.kept;
      p.stats = run.stats;
      if (error_level >= 0) runs[i] = std::move(run);
    });
  }
  run_concurrently(tasks);
  if (error_level < 0) return points;
  const GeodesicForest dense(options.shape, error_level);
  const bool faces = is_face_basis(options.basis);
  const FlatVector<double> samples =
      faces ? sample_faces(dense, error_level, f) : sample_vertices(dense, error_level, f);
  const FlatVector<double> weights =
      faces ? face_areas(dense, error_level) : vertex_areas(dense, error_level);
  tasks.clear();
  for (size_t i = 0; i < runs.size(); ++i) {
    tasks.emplace_back([&, i] {
      const FlatVector<double> g =
          synthesise_on_dense(*runs[i].transform, runs[i].coefficients, dense);
      points[i].error = error_norms(samples, g, weights);
      runs[i] = DeepRefinement{};  // its memory back as soon as it is measured
    });
  }
  run_concurrently(tasks);
  return points;
}

}  // namespace spherelet
