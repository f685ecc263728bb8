#include "spherelet/core/source_refinement.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "spherelet/core/error_bound.h"
#include "spherelet/core/id_stencil.h"
#include "spherelet/core/leaf_fan.h"
#include "spherelet/core/parallel.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/prediction.h"
#include "spherelet/core/subdivision.h"

namespace spherelet {
namespace {

constexpr uint32_t kOutside = UINT32_MAX;

double seconds_since(std::chrono::steady_clock::time_point& t) {
  const auto now = std::chrono::steady_clock::now();
  const double s = std::chrono::duration<double>(now - t).count();
  t = now;
  return s;
}

void check(const GeodesicForest& base, std::span<const double> base_values,
           const SourceRefinementOptions& o) {
  if (!is_vertex_basis(o.basis) || o.basis == Basis::kLazy)
    throw std::invalid_argument("refinement below the base level needs a vertex basis but lazy");
  if (!(o.quantum > 0) || !std::isfinite(o.quantum))
    throw std::invalid_argument("quantum must be a positive number");
  // Deep values are the source within half a quantum and the base's vertices within a few
  // quanta: a tolerance below one quantum is not one the forest can keep.
  if (!std::isfinite(o.tolerance) || !(o.tolerance >= o.quantum))
    throw std::invalid_argument("tolerance must be a number of at least the quantum");
  if (o.max_level <= base.level() || o.max_level > TriangleId::kMaxLevel)
    throw std::invalid_argument("max level must lie in " + std::to_string(base.level() + 1) + ".." +
                                std::to_string(TriangleId::kMaxLevel));
  if (base_values.size() < base.vertex_count(base.level()))
    throw std::invalid_argument("base values shorter than the base forest's vertices");
}

// The deep levels need their neighbours present (fans of one vertex an edge) even where the
// basis' own restriction does not (Linear).
Restriction deep_restriction(Basis b) {
  const Restriction r = restriction_for(b);
  return satisfies(r, Restriction::kNeighbours) ? r : Restriction::kNeighbours;
}

// An estimate of the share of the refinement done, from the samples measured: `done` so far
// (locating them counted as one measure of all n). Unless `final` (the closing pass over every
// sample has run), about `levels_left` passes come, each taken to measure as many as the last
// pass (`last`): the oracle's leaves deepen by a level a pass (the closing pass can still ask for
// more, and the restriction refines shallower faces too, so this is a guess, not a bound); then
// the closing pass over all n; and last the flat bounds' measure of all n. 1 when there is
// nothing to measure.
double share_done(size_t done, size_t n, size_t last, int levels_left, bool final) {
  const double passes =
      final ? 0.0 : static_cast<double>(last) * std::max(levels_left, 0) + static_cast<double>(n);
  const double all = static_cast<double>(done) + passes + static_cast<double>(n);
  return all > 0 ? static_cast<double>(done) / all : 1.0;
}

// The smallest gnomonic barycentric weight of q in (a, b, c): positive inside.
double inside_weight(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::min({triple(q, b, c), triple(q, c, a), triple(q, a, b)}) / triple(a, b, c);
}

}  // namespace

// What one pass over the samples found.
struct SourceRefinement::Pass {
  std::vector<TriangleId> ask;  // leaves to subdivide, sorted, unique
  size_t samples = 0, over = 0;
  double max = 0, sq = 0, abs = 0, ref = 0, weight = 0;
};

// The samples located once: per row, each sample's base face (kOutside outside the shape); per
// piece, the rows holding any of its samples.
struct SourceRefinement::Located {
  int piece_level = 0;
  int shift = 0;  // a base face's piece is its index >> shift (quadtree order: root * 4^L + path)
  std::vector<std::vector<uint32_t>> faces;
  std::vector<std::vector<uint32_t>> rows;  // per piece
  std::vector<uint64_t> weight;             // per piece: its samples, plus one
  size_t count = 0;                         // samples inside the shape

  Located(const GeodesicForest& base, const SourceSamples& samples,
          const SourceRefinementOptions& o)
      : piece_level(std::min(o.piece_level, base.level())),
        shift(2 * (base.level() - piece_level)),
        faces(samples.row_count()),
        rows(base.face_count(piece_level)),
        weight(rows.size(), 1) {
    const int L = base.level();
    std::vector<std::vector<uint32_t>> pieces(faces.size());
    for_each_row(samples, [&](size_t r, std::span<const SourceSample> row, double) {
      faces[r].resize(row.size());
      for (size_t k = 0; k < row.size(); ++k) {
        const auto id = locate(base.shape(), to_unit_vector(row[k].at), L);
        faces[r][k] = id ? static_cast<uint32_t>(id->index()) : kOutside;
        if (id) pieces[r].push_back(faces[r][k] >> shift);
      }
      std::sort(pieces[r].begin(), pieces[r].end());
      pieces[r].erase(std::unique(pieces[r].begin(), pieces[r].end()), pieces[r].end());
    });
    for (size_t r = 0; r < faces.size(); ++r) {
      for (uint32_t p : pieces[r]) rows[p].push_back(static_cast<uint32_t>(r));
      for (uint32_t f : faces[r]) {
        if (f == kOutside) continue;
        ++count;
        ++weight[f >> shift];
      }
    }
  }
  uint32_t piece_of(uint32_t face) const { return face >> shift; }
};

namespace {

void check_pieces(const SourceRefinementOptions& o) {
  if (o.piece_level < 0 || o.piece_level > TriangleId::kMaxLevel)
    throw std::invalid_argument("piece level must lie in 0.." +
                                std::to_string(TriangleId::kMaxLevel));
}

// progress told [lo, hi] of the share as `share` runs over [0, 1].
std::function<void(double)> scaled(const std::function<void(double)>& progress, double lo,
                                   double hi) {
  if (!progress) return {};
  return [progress, lo, hi](double share) { progress(lo + (hi - lo) * share); };
}

// Each of `pieces` below n and given once, else the message naming the first that is not.
void check_piece_set(std::span<const uint32_t> pieces, uint32_t n) {
  std::vector<uint8_t> seen(n, 0);
  for (uint32_t p : pieces) {
    if (p >= n)
      throw std::invalid_argument("piece " + std::to_string(p) + " is out of range (there are " +
                                  std::to_string(n) + ")");
    if (seen[p]++) throw std::invalid_argument("piece " + std::to_string(p) + " is given twice");
  }
}

}  // namespace

SourceRefinement::SourceRefinement(const GeodesicForest& base, std::span<const double> base_values,
                                   const SourceRefinementOptions& options)
    : base_(&base), base_values_(base_values), options_(options) {
  check(base, base_values, options);
  check_pieces(options);
  forest_ = std::make_unique<SparseForest>(base.shape_kind(), deep_restriction(options.basis));
  const size_t levels = static_cast<size_t>(options.max_level - base.level()) + 1;
  stats_.asked.assign(levels, 0);
  stats_.subdivided.assign(levels, 0);
  assign_values({});  // the roots' corners, from the base
}

SourceRefinement::SourceRefinement(const GeodesicForest& base, std::span<const double> base_values,
                                   const SphereFunction& source, const SourceSamples& samples,
                                   const SourceRefinementOptions& options,
                                   const std::function<void(double)>& progress)
    : SourceRefinement(base, base_values, options) {
  auto clock = std::chrono::steady_clock::now();
  const Located located(base, samples, options);
  stats_.seconds_locate = seconds_since(clock);
  std::vector<uint32_t> all(located.rows.size());
  for (uint32_t p = 0; p < all.size(); ++p) all[p] = p;
  // The pieces measure every sample about once a level; the join, the seams and then every
  // sample twice (its closing pass, the flat bounds).
  const double split = 0.7;
  const auto pieces = refine_located(base, base_values, source, samples, options, located, all,
                                     scaled(progress, 0, split));
  stats_.seconds_measure = seconds_since(clock);
  join(source, samples, located, pieces, scaled(progress, split, 1));
}

SourceRefinement::SourceRefinement(const GeodesicForest& base, std::span<const double> base_values,
                                   const SphereFunction& source, const SourceSamples& samples,
                                   const SourceRefinementOptions& options,
                                   std::span<const RefinedPiece> pieces,
                                   const std::function<void(double)>& progress)
    : SourceRefinement(base, base_values, options) {
  auto clock = std::chrono::steady_clock::now();
  const Located located(base, samples, options);
  stats_.seconds_locate = seconds_since(clock);
  join(source, samples, located, pieces, progress);
}

uint32_t SourceRefinement::piece_count(const BaseShape& shape, int base_level,
                                       const SourceRefinementOptions& options) {
  check_pieces(options);
  return shape.root_count() << (2 * std::min(options.piece_level, base_level));
}

std::vector<uint32_t> share_by_weight(std::span<const uint64_t> weights, uint32_t part,
                                      uint32_t parts) {
  std::vector<uint32_t> out;
  if (part < 1 || part > parts) return out;
  long double total = 0;
  for (uint64_t w : weights) total += static_cast<long double>(w);
  long double before = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    const long double middle = before + static_cast<long double>(weights[i]) / 2;
    before += static_cast<long double>(weights[i]);
    const auto k = total > 0 ? static_cast<uint32_t>(middle * parts / total) : 0;
    if (std::min(k, parts - 1) + 1 == part) out.push_back(static_cast<uint32_t>(i));
  }
  return out;
}

std::vector<RefinedPiece> SourceRefinement::refine_part(
    const GeodesicForest& base, std::span<const double> base_values, const SphereFunction& source,
    const SourceSamples& samples, const SourceRefinementOptions& options, uint32_t part,
    uint32_t parts, const std::function<void(double)>& progress) {
  check(base, base_values, options);
  check_pieces(options);
  const uint32_t n = piece_count(base.shape(), base.level(), options);
  if (part < 1 || part > parts || parts > n)
    throw std::invalid_argument("a part must be K/N with 1 <= K <= N <= " + std::to_string(n) +
                                " (the pieces), not " + std::to_string(part) + "/" +
                                std::to_string(parts));
  const Located located(base, samples, options);
  const std::vector<uint32_t> share = share_by_weight(located.weight, part, parts);
  return refine_located(base, base_values, source, samples, options, located, share, progress);
}

std::vector<RefinedPiece> SourceRefinement::refine_pieces(
    const GeodesicForest& base, std::span<const double> base_values, const SphereFunction& source,
    const SourceSamples& samples, const SourceRefinementOptions& options,
    std::span<const uint32_t> pieces, const std::function<void(double)>& progress) {
  check(base, base_values, options);
  check_pieces(options);
  check_piece_set(pieces, piece_count(base.shape(), base.level(), options));
  const Located located(base, samples, options);
  return refine_located(base, base_values, source, samples, options, located, pieces, progress);
}

// The pieces in batches of a few per core, the heaviest (most samples) first so that a batch's
// pieces end at about the same time, each alone on one core (its passes do not split); progress
// told after each batch, as the share of the pieces' weight refined. The result is in `pieces`'
// order, whatever the batches.
std::vector<RefinedPiece> SourceRefinement::refine_located(
    const GeodesicForest& base, std::span<const double> base_values, const SphereFunction& source,
    const SourceSamples& samples, const SourceRefinementOptions& options, const Located& located,
    std::span<const uint32_t> pieces, const std::function<void(double)>& progress) {
  std::vector<RefinedPiece> out(pieces.size());
  std::vector<size_t> order(pieces.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto weight = [&](size_t i) { return located.weight[pieces[i]]; };
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t x, size_t y) { return weight(x) > weight(y); });
  double total = 0, done = 0;
  for (size_t i = 0; i < pieces.size(); ++i) total += static_cast<double>(weight(i));
  const size_t batch = 4 * static_cast<size_t>(worker_count());
  for (size_t first = 0; first < order.size(); first += batch) {
    const size_t last = std::min(order.size(), first + batch);
    std::vector<std::function<void()>> tasks;
    for (size_t k = first; k < last; ++k) {
      const size_t i = order[k];
      tasks.emplace_back([&, i] {
        SourceRefinement piece(base, base_values, options);
        out[i] = piece.refine_piece(source, samples, located, pieces[i]);
      });
      done += static_cast<double>(weight(i));
    }
    run_concurrently(tasks);
    if (progress) progress(done / total);
  }
  return out;
}

// Subdivides the leaves asked for (and what the restriction needs), then tells `mark` the faces
// whose drawing changed: each leaf asked for (one whose three midpoints its neighbours had made
// draws the same once subdivided, but its samples now lie in deeper leaves, which the next pass
// may subdivide), and for each new vertex below L the faces on both sides of the edge it halves.
void SourceRefinement::subdivide(std::span<const TriangleId> ask,
                                 const std::function<void(TriangleId)>& mark) {
  const int L = base_->level();
  const uint32_t first = forest_->vertex_count();
  for (const TriangleId id : ask) {
    ++stats_.asked[static_cast<size_t>(id.level() - L)];
    forest_->insert(id);
    forest_->refine(id);
  }
  for (const TriangleId id : ask) mark(id);
  for (uint32_t v = first; v < forest_->vertex_count(); ++v) {
    if (forest_->vertex_level(v) <= L) continue;
    const IdEdge o = forest_->origin(v);
    mark(o.id);
    if (const auto n = edge_neighbour(forest_->shape(), o.id, o.edge)) mark(n->id);
  }
}

// One piece alone: its samples gathered once, then passes over them, the first over all, the next
// over the base faces whose drawing changed (the constructor's rule), until one asks for nothing.
RefinedPiece SourceRefinement::refine_piece(const SphereFunction& source,
                                            const SourceSamples& samples, const Located& located,
                                            uint32_t piece) {
  const int L = base_->level();
  const uint32_t first = piece << located.shift;
  std::vector<SourceSample> at;
  std::vector<double> weight;
  std::vector<uint32_t> face;
  std::vector<SourceSample> row;
  for (uint32_t r : located.rows[piece]) {
    double w = 0;
    samples.row(r, row, w);
    for (size_t k = 0; k < row.size(); ++k) {
      const uint32_t f = located.faces[r][k];
      if (f == kOutside || located.piece_of(f) != piece) continue;
      at.push_back(row[k]);
      weight.push_back(w);
      face.push_back(f);
    }
  }
  RefinedPiece out;
  out.piece = piece;
  std::vector<uint8_t> dirty(size_t{1} << located.shift, 1);
  auto mark = [&](TriangleId id) {
    const uint64_t f = id.parent(L).index();
    if ((f >> located.shift) == piece) dirty[f - first] = 1;
  };
  for (;;) {
    Pass p;
    for (size_t i = 0; i < at.size(); ++i) {
      if (dirty[face[i] - first]) measure_sample(at[i], weight[i], face[i], p);
    }
    std::sort(p.ask.begin(), p.ask.end());
    p.ask.erase(std::unique(p.ask.begin(), p.ask.end()), p.ask.end());
    if (p.ask.empty()) break;
    ++out.passes;
    std::fill(dirty.begin(), dirty.end(), 0);
    subdivide(p.ask, mark);
    assign_values(source);
  }
  for (uint32_t t = 0; t < forest_->triangle_count(); ++t) {
    if (forest_->id(t).level() >= L && forest_->subdivided(t))
      out.subdivided.push_back(forest_->id(t));
  }
  std::sort(out.subdivided.begin(), out.subdivided.end());
  out.asked.assign(stats_.asked.begin(), stats_.asked.end());
  return out;
}

// The union of the pieces' subdivided faces, made in sorted order (so numbered the same whatever
// the parts), then the passes from the seams: a base face whose drawing the union changed, since
// a face inside it or inside a base face across its edges is subdivided in the union but not in
// its own piece's forest; then the constructor's passes, closing with one over every sample.
void SourceRefinement::join(const SphereFunction& source, const SourceSamples& samples,
                            const Located& located, std::span<const RefinedPiece> pieces,
                            const std::function<void(double)>& progress) {
  const int L = base_->level();
  const uint32_t n = static_cast<uint32_t>(located.rows.size());
  std::vector<uint32_t> given;
  for (const RefinedPiece& p : pieces) given.push_back(p.piece);
  check_piece_set(given, n);
  if (given.size() != n) {
    std::vector<uint8_t> seen(n, 0);
    for (uint32_t p : given) seen[p] = 1;
    const auto missing = std::find(seen.begin(), seen.end(), 0) - seen.begin();
    throw std::invalid_argument("piece " + std::to_string(missing) + " is missing (" +
                                std::to_string(given.size()) + " of " + std::to_string(n) +
                                " given)");
  }
  std::vector<const RefinedPiece*> by_index(n);
  std::vector<TriangleId> all;
  for (const RefinedPiece& p : pieces) {
    by_index[p.piece] = &p;
    for (const TriangleId id : p.subdivided) {
      if (!belongs_to(forest_->shape(), id) || id.level() < L || id.level() >= options_.max_level)
        throw std::invalid_argument("piece " + std::to_string(p.piece) +
                                    " holds a face not of a level in " + std::to_string(L) + ".." +
                                    std::to_string(options_.max_level - 1));
      all.push_back(id);
    }
    if (p.asked.size() > stats_.asked.size())
      throw std::invalid_argument("piece " + std::to_string(p.piece) +
                                  " counts more levels than refined");
    for (size_t j = 0; j < p.asked.size(); ++j) stats_.asked[j] += p.asked[j];
    stats_.passes = std::max(stats_.passes, p.passes);
  }
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  auto clock = std::chrono::steady_clock::now();
  for (const TriangleId id : all) {
    forest_->insert(id);
    forest_->refine(id);
  }
  stats_.seconds_refine += seconds_since(clock);
  assign_values(source);
  stats_.seconds_values += seconds_since(clock);
  std::vector<uint8_t> dirty(base_->face_count(L), 0);
  auto seen_by = [&](uint64_t f, TriangleId id) {
    const auto& own = by_index[located.piece_of(static_cast<uint32_t>(f))]->subdivided;
    if (!std::binary_search(own.begin(), own.end(), id)) dirty[f] = 1;
  };
  for (const TriangleId id : all) {
    const TriangleId f = id.parent(L);
    seen_by(f.index(), id);
    for (int e = 0; e < 3; ++e) {
      if (const auto across = edge_neighbour(forest_->shape(), f, e))
        seen_by(across->id.index(), id);
    }
  }
  size_t done = 0;
  double told = 0;
  auto tell = [&](size_t last, bool final) {
    if (!progress) return;
    told =
        std::max(told, share_done(done, located.count, last, options_.max_level - level(), final));
    progress(told);
  };
  Pass last;
  for (bool every = false;;) {
    Pass p = measure(samples, located.faces, every ? nullptr : &dirty);
    stats_.seconds_measure += seconds_since(clock);
    done += p.samples;
    tell(p.samples, every && p.ask.empty());
    if (p.ask.empty()) {
      if (every) {
        last = std::move(p);
        break;
      }
      every = true;
      continue;
    }
    every = false;
    ++stats_.passes;
    std::fill(dirty.begin(), dirty.end(), 0);
    subdivide(p.ask, [&](TriangleId id) { dirty[id.parent(L).index()] = 1; });
    stats_.seconds_refine += seconds_since(clock);
    assign_values(source);
    stats_.seconds_values += seconds_since(clock);
  }
  finish(samples, located, last);
  stats_.seconds_flat = seconds_since(clock);
  if (progress) progress(1);
}

// The last pass's figures, the flat bounds, the forest's counts and memory.
void SourceRefinement::finish(const SourceSamples& samples, const Located& located,
                              const Pass& last) {
  const int L = base_->level();
  stats_.samples = last.samples;
  stats_.over_tolerance = last.over;
  stats_.max_error = last.max;
  stats_.rms = last.weight > 0 ? std::sqrt(last.sq / last.weight) : 0;
  stats_.relative_l1 = last.ref > 0 ? last.abs / last.ref : 0;
  measure_flat(samples, located.faces);
  for (uint32_t t = 0; t < forest_->triangle_count(); ++t) {
    const int j = forest_->id(t).level();
    if (j >= L && forest_->subdivided(t)) ++stats_.subdivided[static_cast<size_t>(j - L)];
  }
  size_t faces_bytes = 0;
  for (const auto& r : located.faces) faces_bytes += r.capacity() * sizeof(uint32_t);
  stats_.memory_bytes = forest_->memory_bytes() + value_.capacity() * sizeof(double) +
                        gamma_.capacity() * sizeof(int64_t) +
                        (flat_.capacity() + leaf_.capacity()) * sizeof(float) +
                        hanging_.capacity() + faces_bytes;
}

SourceRefinement::~SourceRefinement() = default;

int SourceRefinement::level() const {
  return std::max(base_->level(), forest_->level());
}

bool SourceRefinement::subdivided(TriangleId id) const {
  if (id.level() < base_->level()) return true;
  const auto t = forest_->find(id);
  return t && forest_->subdivided(*t);
}

// The values of the vertices made since the last call, in the order they were made: a vertex's
// prediction sites were present when it was made (section 4.1), so theirs are known.
void SourceRefinement::assign_values(const SphereFunction& source) {
  const SparseForest& f = *forest_;
  const int L = base_->level();
  const Predictor kind = predictor(options_.basis);
  const double q = options_.quantum;
  for (uint32_t v = static_cast<uint32_t>(value_.size()); v < f.vertex_count(); ++v) {
    const int level = f.vertex_level(v);
    if (level <= L) {
      // The dense forest's number: base vertices keep theirs; a midpoint is corner `edge` of
      // its owner's central child (base_shape.h).
      uint32_t dense = v;
      if (level > 0) {
        const IdEdge o = f.origin(v);
        dense = base_->faces(level)[4 * o.id.index()][o.edge];
      }
      value_.push_back(base_values_[dense]);
      gamma_.push_back(0);
      continue;
    }
    const IdEdge o = f.origin(v);
    double predicted = 0;
    if (kind == Predictor::kLinear) {
      // The edge's ends are corners of its owner, present since v was made on its edge.
      const auto& c = f.corners(*f.find(o.id));
      predicted = linear_prediction(value_[c[(o.edge + 1) % 3]], value_[c[(o.edge + 2) % 3]]);
    } else {
      predicted = predicted_from_sites(o);
    }
    const double at = source(f.position(v));
    const double g = std::nearbyint((at - predicted) / q);
    gamma_.push_back(static_cast<int64_t>(g));
    value_.push_back(predicted + g * q);
    ++stats_.deep_vertices;
    stats_.max_vertex_error = std::max(stats_.max_vertex_error, std::abs(value_.back() - at));
  }
}

// The basis' prediction of the vertex new on edge o.edge of o.id from Figure 5's sites.
double SourceRefinement::predicted_from_sites(IdEdge o) const {
  const SparseForest& f = *forest_;
  const Predictor kind = predictor(options_.basis);
  {
    const EdgeStencil s = edge_stencil(f.shape(), o.id, o.edge);
    // The stencil's sites that are present (a Linear forest keeps only the edge's ends); the
    // prediction must read present ones alone.
    std::array<uint32_t, 8> site;
    site.fill(SparseForest::kNone);
    std::array<Vec3, 8> position{};
    for (int k = 0; k < 8; ++k) {
      if (!s.site[k].valid()) continue;
      if (const auto t = f.find(s.site[k].face)) {
        site[k] = f.corners(*t)[s.site[k].slot];
        position[k] = f.position(site[k]);
      }
    }
    const SitePrediction p = site_prediction(kind, s, position);
    std::array<double, 8> at{};
    for (int k = 0; k < p.count; ++k) {
      if (site[p.raw[k]] == SparseForest::kNone)
        throw std::logic_error("a prediction site is missing: the restriction failed");
      at[k] = value_[site[p.raw[k]]];
    }
    return predicted_value(p, at);
  }
}

// Sample s (of row weight `weight`, in base face `face`) against the surface drawn: its figures
// into p, and the leaf holding it asked for when it misses by more than T above M.
void SourceRefinement::measure_sample(const SourceSample& s, double weight, uint32_t face,
                                      Pass& p) const {
  const int L = base_->level();
  const auto present = forest_->find(TriangleId::from_index(L, face));
  const Vec3 q = to_unit_vector(s.at);
  const double d = std::abs(drawn_in(q, face) - s.value);
  ++p.samples;
  p.max = std::max(p.max, d);
  p.sq += weight * d * d;
  p.abs += weight * d;
  p.ref += weight * std::abs(s.value);
  p.weight += weight;
  if (d <= options_.tolerance) return;
  const TriangleId leaf =
      present ? forest_->id(leaf_below(*present, q)) : TriangleId::from_index(L, face);
  if (leaf.level() < options_.max_level) {
    p.ask.push_back(leaf);
  } else {
    ++p.over;
  }
}

SourceRefinement::Pass SourceRefinement::measure(const SourceSamples& samples,
                                                 const std::vector<std::vector<uint32_t>>& faces,
                                                 const std::vector<uint8_t>* dirty) const {
  // Each row's figures apart, summed in row order below: the same sums (and the header's rms)
  // whatever the number of cores.
  std::vector<Pass> rows(faces.size());
  parallel_for(
      faces.size(),
      [&](size_t begin, size_t end) {
        std::vector<SourceSample> row;
        for (size_t r = begin; r < end; ++r) {
          auto wanted = [&](uint32_t f) { return f != kOutside && (!dirty || (*dirty)[f]); };
          if (std::none_of(faces[r].begin(), faces[r].end(), wanted)) continue;
          double w = 0;
          samples.row(r, row, w);
          for (size_t k = 0; k < row.size(); ++k) {
            if (wanted(faces[r][k])) measure_sample(row[k], w, faces[r][k], rows[r]);
          }
          auto& ask = rows[r].ask;  // a leaf once a row, not once a sample that misses
          std::sort(ask.begin(), ask.end());
          ask.erase(std::unique(ask.begin(), ask.end()), ask.end());
        }
      },
      1);
  Pass all;
  for (Pass& mine : rows) {
    all.ask.insert(all.ask.end(), mine.ask.begin(), mine.ask.end());
    all.samples += mine.samples;
    all.over += mine.over;
    all.max = std::max(all.max, mine.max);
    all.sq += mine.sq;
    all.abs += mine.abs;
    all.ref += mine.ref;
    all.weight += mine.weight;
  }
  // Sorted ids are coarse-first within a root's quadtree order, the same whatever the split.
  std::sort(all.ask.begin(), all.ask.end());
  all.ask.erase(std::unique(all.ask.begin(), all.ask.end()), all.ask.end());
  return all;
}

namespace {

// Calls credit(u) for face t and every face below it that holds q, its edges included (to
// rounding): a sample on an edge lies in the faces on both sides, at every level, and a client may
// draw either.
template <typename Credit>
void credit_down(const SparseForest& f, uint32_t t, const Vec3& q, const Credit& credit) {
  credit(t);
  if (!f.subdivided(t)) return;
  for (int c = 0; c < 4; ++c) {
    const uint32_t k = f.child(t, c);
    const auto& v = f.corners(k);
    if (inside_weight(q, f.position(v[0]), f.position(v[1]), f.position(v[2])) >= -1e-12)
      credit_down(f, k, q, credit);
  }
}

}  // namespace

// flat_bound's three terms: the samples' along each sample's path from its base face to its leaf,
// the edges' from each vertex below L up the faces whose edges hold it, the pieces' per face.
void SourceRefinement::measure_flat(const SourceSamples& samples,
                                    const std::vector<std::vector<uint32_t>>& faces) {
  const SparseForest& f = *forest_;
  const int L = base_->level();
  const uint32_t n = f.triangle_count();
  auto slots = std::make_unique<std::atomic<uint32_t>[]>(n);
  for (uint32_t t = 0; t < n; ++t) slots[t].store(0, std::memory_order_relaxed);
  auto flat = [&](uint32_t t, const Vec3& q) {
    const auto& c = f.corners(t);
    return interpolate_gnomonic(q, f.position(c[0]), f.position(c[1]), f.position(c[2]),
                                value_[c[0]], value_[c[1]], value_[c[2]]);
  };
  for_each_row(samples, [&](size_t r, std::span<const SourceSample> row, double) {
    for (size_t k = 0; k < row.size(); ++k) {
      if (faces[r][k] == kOutside) continue;
      const TriangleId base_face = TriangleId::from_index(L, faces[r][k]);
      const Vec3 q = to_unit_vector(row[k].at);
      auto credit = [&](uint32_t u) {
        atomic_max_bound(slots[u], std::abs(flat(u, q) - row[k].value));
      };
      if (const auto t = f.find(base_face)) credit_down(f, *t, q, credit);
      // On the base face's edge: the faces across, and theirs below, hold it too.
      const auto c = triangle_vertices(f.shape(), base_face);
      for (int e = 0; e < 3; ++e) {
        if (std::abs(triple(q, (*c)[(e + 1) % 3], (*c)[(e + 2) % 3])) > 1e-12) continue;
        if (const auto across = edge_neighbour(f.shape(), base_face, e)) {
          if (const auto u = f.find(across->id)) credit_down(f, *u, q, credit);
        }
      }
    }
  });
  // A vertex new on edge e of face X lies strictly inside that edge, and inside edge e of X's
  // parent while X is a corner child whose edge e halves the parent's (child c >= 1 keeps corner
  // c - 1; its edge c - 1 is inside the parent), and so on up; the same from the face across.
  // A leaf's fans count a vertex only when the face across, which made it, is subdivided: leaf_
  // holds that edge term until the bounds below.
  std::vector<float> edge(n, 0);
  leaf_.assign(n, 0);
  hanging_.assign(n, 0);
  for (uint32_t v = 0; v < f.vertex_count(); ++v) {
    if (f.vertex_level(v) <= L) continue;
    const IdEdge o = f.origin(v);
    std::array<std::optional<IdEdge>, 2> side = {o, edge_neighbour(f.shape(), o.id, o.edge)};
    // Each side's own face (the walk's first) says whether it made v.
    std::array<std::optional<uint32_t>, 2> own{};
    for (int k = 0; k < 2; ++k) {
      if (side[k]) own[k] = f.find(side[k]->id);
    }
    for (int k = 0; k < 2; ++k) {
      const auto& s = side[k];
      if (!s) continue;
      const auto& across = own[1 - k];
      const bool made_across = across && f.subdivided(*across);
      TriangleId x = s->id;
      for (std::optional<uint32_t> t = own[k]; x.level() >= L; t = f.find(x)) {
        if (t) {
          const float d = bound_to_float(std::abs(value_[v] - flat(*t, f.position(v))));
          edge[*t] = std::max(edge[*t], d);
          if (made_across) {
            leaf_[*t] = std::max(leaf_[*t], d);
            hanging_[*t] = 1;
          }
        }
        if (x.level() == L) break;
        const int c = x.child_position(x.level());
        if (c == 0 || c - 1 == s->edge) break;
        x = x.parent();
      }
    }
  }
  flat_.assign(n, 0);
  for (uint32_t t = 0; t < n; ++t) {
    if (f.id(t).level() < L) continue;
    const auto& c = f.corners(t);
    double theta = 0, lo = value_[c[0]], hi = lo;
    for (int k = 0; k < 3; ++k) {
      const Vec3 d = f.position(c[k]) - f.position(c[(k + 1) % 3]);
      theta = std::max(theta, 2 * std::asin(std::min(1.0, norm(d) / 2)));
      lo = std::min(lo, value_[c[k]]);
      hi = std::max(hi, value_[c[k]]);
    }
    const double sampled = std::bit_cast<float>(slots[t].load(std::memory_order_relaxed));
    const double pieces = 0.375 * theta * theta * (hi - lo);
    flat_[t] = bound_to_float(sampled + static_cast<double>(edge[t]) + pieces);
    leaf_[t] = bound_to_float(sampled + static_cast<double>(leaf_[t]) + pieces);
  }
}

std::vector<std::vector<float>> SourceRefinement::edge_errors(std::span<const int> levels) const {
  if (levels.empty()) return {};
  const SparseForest& f = *forest_;
  const int L = base_->level();
  // slot[a]: where level a is in `levels`, or -1.
  std::vector<int> slot(static_cast<size_t>(L) + 1, -1);
  std::vector<std::unique_ptr<std::atomic<uint32_t>[]>> worst(levels.size());
  int coarsest = L;
  for (size_t i = 0; i < levels.size(); ++i) {
    if (levels[i] < 0 || levels[i] > L) throw std::invalid_argument("levels must lie in 0..L");
    const size_t faces = base_->face_count(levels[i]);
    worst[i] = std::make_unique<std::atomic<uint32_t>[]>(faces);
    for (size_t k = 0; k < faces; ++k) worst[i][k].store(0, std::memory_order_relaxed);
    slot[static_cast<size_t>(levels[i])] = static_cast<int>(i);
    coarsest = std::min(coarsest, levels[i]);
  }
  const auto p = base_->positions();
  const int finest = *std::max_element(levels.begin(), levels.end());
  // The level of the coarsest face on side s whose edge holds the midpoint of s's edge (or the
  // coarsest level asked).
  auto top = [&](IdEdge s) {
    for (TriangleId x = s.id;;) {
      const int j = x.level();
      if (j <= coarsest) return j;
      const int c = x.child_position(j);
      if (c == 0 || c - 1 == s.edge) return j;  // the parent holds it inside
      x = x.parent();
    }
  };
  auto made_by = [&](const std::optional<IdEdge>& face) {
    if (!face) return false;
    const auto t = f.find(face->id);
    return t && f.subdivided(*t);
  };
  parallel_for(f.vertex_count(), [&](size_t begin, size_t end) {
    for (auto v = static_cast<uint32_t>(begin); v < end; ++v) {
      if (f.vertex_level(v) <= L) continue;
      // v halves edge o.edge of its origin, and of the face across: up each side while the
      // face's parent keeps v on its edge of the same number (measure_flat's walk), to L and on.
      // Both sides stop at the same level; most vertices, inside their level-L face, stop below
      // every level asked, and cost no search.
      const IdEdge o = f.origin(v);
      if (top(o) > finest) continue;
      const std::array<std::optional<IdEdge>, 2> side = {o,
                                                         edge_neighbour(f.shape(), o.id, o.edge)};
      for (int k = 0; k < 2; ++k) {
        const auto& s = side[static_cast<size_t>(k)];
        // The faces on this side draw v as a leaf only when the face across made it.
        if (!s || !made_by(side[static_cast<size_t>(1 - k)])) continue;
        for (TriangleId x = s->id;;) {
          const int j = x.level();
          if (j <= L && slot[static_cast<size_t>(j)] >= 0) {
            const uint64_t face = x.index();
            const Triangle& c = base_->faces(j)[face];
            const double flat =
                interpolate_gnomonic(f.position(v), p[c[0]], p[c[1]], p[c[2]], base_values_[c[0]],
                                     base_values_[c[1]], base_values_[c[2]]);
            atomic_max_bound(worst[static_cast<size_t>(slot[static_cast<size_t>(j)])][face],
                             std::abs(value_[v] - flat));
          }
          if (j <= coarsest) break;
          const int c = x.child_position(j);
          if (c == 0 || c - 1 == s->edge) break;  // the parent holds v inside it
          x = x.parent();
        }
      }
    }
  });
  std::vector<std::vector<float>> out(levels.size());
  for (size_t i = 0; i < levels.size(); ++i) {
    out[i].resize(base_->face_count(levels[i]));
    for (size_t k = 0; k < out[i].size(); ++k)
      out[i][k] = std::bit_cast<float>(worst[i][k].load(std::memory_order_relaxed));
  }
  return out;
}

std::optional<double> SourceRefinement::drawn_at(const Vec3& q) const {
  const auto id = locate(base_->shape(), q, base_->level());
  if (!id) return std::nullopt;
  return drawn_in(q, static_cast<uint32_t>(id->index()));
}

// In base face f: drawn flat from the base when the refined forest does not hold f (then no
// neighbour of f is subdivided either, since the restriction would have made f present), else
// the leaf below it, fanned.
double SourceRefinement::drawn_in(const Vec3& q, uint32_t f) const {
  const int L = base_->level();
  if (const auto t = forest_->find(TriangleId::from_index(L, f)))
    return fanned_at(q, leaf_below(*t, q));
  const Triangle& c = base_->faces(L)[f];
  const auto p = base_->positions();
  return interpolate_gnomonic(q, p[c[0]], p[c[1]], p[c[2]], base_values_[c[0]], base_values_[c[1]],
                              base_values_[c[2]]);
}

// Down the subdivided faces from t to the leaf holding q: at each level the child in which q's
// smallest barycentric weight is largest (a point on an edge goes to either side, both of which
// draw the same value there).
uint32_t SourceRefinement::leaf_below(uint32_t t, const Vec3& q) const {
  while (forest_->subdivided(t)) t = leaf_child(t, q);
  return t;
}

uint32_t SourceRefinement::leaf_child(uint32_t t, const Vec3& q) const {
  const SparseForest& f = *forest_;
  uint32_t best = f.child(t, 0);
  double weight = -std::numeric_limits<double>::infinity();
  for (int c = 0; c < 4; ++c) {
    const uint32_t k = f.child(t, c);
    const auto& v = f.corners(k);
    const double w = inside_weight(q, f.position(v[0]), f.position(v[1]), f.position(v[2]));
    if (w > weight) {
      weight = w;
      best = k;
    }
  }
  return best;
}

// The leaf drawn as leaf_fan.h cuts it (every vertex of the refined forest is drawn), in the
// piece that holds q.
double SourceRefinement::fanned_at(const Vec3& q, uint32_t leaf) const {
  const SparseForest& f = *forest_;
  auto midpoint = [&](uint32_t x, uint32_t y) {
    return f.find_vertex(edge_midpoint(f.position(x), f.position(y)));
  };
  std::array<uint32_t, 3> best{};
  double weight = -std::numeric_limits<double>::infinity();
  auto consider = [&](uint32_t a, uint32_t b, uint32_t c) {
    const double w = inside_weight(q, f.position(a), f.position(b), f.position(c));
    if (w > weight) {
      weight = w;
      best = {a, b, c};
    }
  };
  const auto& c = f.corners(leaf);
  fan_leaf(c[0], c[1], c[2], kAllLeafEdges, midpoint, consider);
  return interpolate_gnomonic(q, f.position(best[0]), f.position(best[1]), f.position(best[2]),
                              value_[best[0]], value_[best[1]], value_[best[2]]);
}

}  // namespace spherelet
