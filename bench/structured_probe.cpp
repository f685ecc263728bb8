// Throwaway probe (issue 2, step 1): what lifted Butterfly and Linear analysis cost on the
// structured per-root layout (each root triangle at level j a regular triangular grid, rows
// contiguous, stencils as index arithmetic), interior only, beside the bandwidth reference and
// the library's table kernels, in one process, trials interleaved, minimum thread CPU time.
//
//   build/ci/bench/spherelet_structured_probe [tetrahedron|icosahedron] [level] [rounds]

#include <emmintrin.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/subdivision.h"
#include "spherelet/core/wavelet_transform.h"
#include "thread_cpu.h"

using namespace spherelet;

namespace {

// A triangular grid of n = 2^j: rows 0..n, row r holds columns 0..r, stored with a halo of kPad
// columns each side and kPad rows above and below (the halos would hold the neighbouring roots'
// vertices; here they hold zeros).
constexpr int kPad = 2;
struct Grid {
  int n = 0;
  std::vector<size_t> row;  // offset of column 0 of row r + kPad
  std::vector<double> v;
  explicit Grid(int n_) : n(n_) {
    size_t at = 0;
    for (int r = -kPad; r <= n + kPad; ++r) {
      const int len = std::max(r, 0) + 1 + 2 * kPad;
      row.push_back(at + kPad);
      at += static_cast<size_t>(len);
    }
    v.assign(at + 8, 0.0);
  }
  double* operator[](int r) { return v.data() + row[static_cast<size_t>(r + kPad)]; }
  size_t interior() const { return static_cast<size_t>(n + 1) * (n + 2) / 2; }
};

// Gammas of one level by type: A on row edges (r,c)-(r,c+1), B on (r,c)-(r+1,c), C on
// (r,c)-(r+1,c+1); each a grid of the coarse shape (row r: c < r for A, c <= r for B, C).
struct Level {
  Grid coarse, a, b, c;
  // Lifting weights per coarse vertex, for its six edges (in the order of the gather below).
  std::array<Grid, 6> w;
  explicit Level(int n)
      : coarse(n), a(n), b(n), c(n), w{Grid(n), Grid(n), Grid(n), Grid(n), Grid(n), Grid(n)} {
    for (auto& g : w) {
      for (size_t i = 0; i < g.v.size(); ++i) g.v[i] = 0.01 + 1e-7 * static_cast<double>(i % 97);
    }
  }
};

// One analysis level, fine grid f (n' = 2n) -> level l; lifted adds the update. `butterfly`
// selects the eight-site stencil (Figure 5), else Linear.
template <bool kButterfly, bool kLifted>
void analyse_level(Grid& f, Level& l) {
  const int n = l.coarse.n;
  Grid& C = l.coarse;
  for (int r = 0; r <= n; ++r) {
    const double* __restrict fr = f[2 * r];
    double* __restrict cr = C[r];
    for (int c = 0; c <= r; ++c) cr[c] = fr[2 * c];
  }
  for (int r = 0; r <= n; ++r) {
    const double* __restrict up = C[r - 1];
    const double* __restrict mid = C[r];
    const double* __restrict lo = C[r + 1];
    const double* __restrict lo2 = C[r + 2];
    const double* __restrict f0 = f[2 * r];
    const double* __restrict f1 = f[2 * r + 1];
    double* __restrict ga = l.a[r];
    double* __restrict gb = l.b[r];
    double* __restrict gc = l.c[r];
    const bool last = r == n;  // rows 2n+1 do not exist: B and C only for r < n
    for (int c = 0; c < r; ++c) {
      double p = 0.5 * (mid[c] + mid[c + 1]);
      if (kButterfly) {
        p += 0.125 * (lo[c + 1] + up[c]) - 0.0625 * ((lo[c] + lo[c + 2]) + (up[c - 1] + up[c + 1]));
      }
      ga[c] = f0[2 * c + 1] - p;
    }
    if (last) break;
    for (int c = 0; c <= r; ++c) {
      double p = 0.5 * (mid[c] + lo[c]);
      if (kButterfly) {
        p += 0.125 * (lo[c + 1] + mid[c - 1]) -
             0.0625 * ((mid[c + 1] + lo2[c + 1]) + (up[c - 1] + lo[c - 1]));
      }
      gb[c] = f1[2 * c] - p;
    }
    for (int c = 0; c <= r; ++c) {
      double p = 0.5 * (mid[c] + lo[c + 1]);
      if (kButterfly) {
        p += 0.125 * (lo[c] + mid[c + 1]) -
             0.0625 * ((mid[c - 1] + lo2[c + 1]) + (up[c] + lo[c + 2]));
      }
      gc[c] = f1[2 * c + 1] - p;
    }
  }
  if (!kLifted) return;
  for (int r = 0; r <= n; ++r) {
    double* __restrict cr = C[r];
    const double* __restrict a0 = l.a[r], * __restrict b0 = l.b[r], * __restrict b1 = l.b[r - 1], * __restrict c0 = l.c[r], * __restrict c1 = l.c[r - 1];
    const double* __restrict w0 = l.w[0][r], * __restrict w1 = l.w[1][r], * __restrict w2 = l.w[2][r], * __restrict w3 = l.w[3][r], * __restrict w4 = l.w[4][r], * __restrict w5 = l.w[5][r];
    int c = 0;
    for (; c + 1 <= r; c += 2) {
      auto ld = [](const double* q) { return _mm_loadu_pd(q); };
      __m128d s = _mm_add_pd(
          _mm_add_pd(
              _mm_add_pd(_mm_mul_pd(ld(w0 + c), ld(a0 + c - 1)),
                         _mm_mul_pd(ld(w1 + c), ld(a0 + c))),
              _mm_add_pd(_mm_mul_pd(ld(w2 + c), ld(b1 + c)), _mm_mul_pd(ld(w3 + c), ld(b0 + c)))),
          _mm_add_pd(_mm_mul_pd(ld(w4 + c), ld(c1 + c - 1)), _mm_mul_pd(ld(w5 + c), ld(c0 + c))));
      _mm_storeu_pd(cr + c, _mm_add_pd(ld(cr + c), s));
    }
    for (; c <= r; ++c) {
      cr[c] += ((w0[c] * a0[c - 1] + w1[c] * a0[c]) + (w2[c] * b1[c] + w3[c] * b0[c])) +
               (w4[c] * c1[c - 1] + w5[c] * c0[c]);
    }
  }
}

// The same level step in place: the gammas overwrite the new vertices' samples at the odd places
// of the level-(j+1) grid f, and the updated lambdas (even places) go to the compact level-j grid
// C, where the next level's step runs in place again. No gamma arrays of their own, no indices.
template <bool kButterfly, bool kLifted>
void step_in_place(Grid& f, Grid& C, std::array<Grid, 6>& w) {
  const int n = C.n;
  for (int r = 0; r <= n; ++r) {
    const double* up = f[2 * r - 2];
    const double* lo = f[2 * r + 2];
    const double* lo2 = f[2 * r + 4];
    double* mid = f[2 * r];  // coarse row r at its even places, A's gammas at its odd ones
    double* odd = f[2 * r + 1];
    for (int c = 0; c < r; ++c) {
      const int e = 2 * c;
      double p = 0.5 * (mid[e] + mid[e + 2]);
      if (kButterfly) {
        p += 0.125 * (lo[e + 2] + up[e]) - 0.0625 * ((lo[e] + lo[e + 4]) + (up[e - 2] + up[e + 2]));
      }
      mid[e + 1] -= p;
    }
    if (r == n) break;
    for (int c = 0; c <= r; ++c) {
      const int e = 2 * c;
      double pb = 0.5 * (mid[e] + lo[e]);
      double pc = 0.5 * (mid[e] + lo[e + 2]);
      if (kButterfly) {
        pb += 0.125 * (lo[e + 2] + mid[e - 2]) -
              0.0625 * ((mid[e + 2] + lo2[e + 2]) + (up[e - 2] + lo[e - 2]));
        pc += 0.125 * (lo[e] + mid[e + 2]) -
              0.0625 * ((mid[e - 2] + lo2[e + 2]) + (up[e] + lo[e + 4]));
      }
      odd[e] -= pb;
      odd[e + 1] -= pc;
    }
  }
  for (int r = 0; r <= n; ++r) {
    const double* mid = f[2 * r];
    const double* above = f[2 * r - 1];
    const double* below = f[2 * r + 1];
    double* __restrict out = C[r];
    if (!kLifted) {
      for (int c = 0; c <= r; ++c) out[c] = mid[2 * c];
      continue;
    }
    const double *w0 = w[0][r], *w1 = w[1][r], *w2 = w[2][r], *w3 = w[3][r], *w4 = w[4][r],
                 *w5 = w[5][r];
    for (int c = 0; c <= r; ++c) {
      const int e = 2 * c;
      out[c] =
          mid[e] +
          (((w0[c] * mid[e - 1] + w1[c] * mid[e + 1]) + (w2[c] * above[e] + w3[c] * below[e])) +
           (w4[c] * above[e - 1] + w5[c] * below[e + 1]));
    }
  }
}

struct Pyramid {
  int top;
  Grid fine;
  std::vector<Level> levels;  // levels[j]: coarse level j, j < top
  explicit Pyramid(int L) : top(L), fine(1 << L) {
    for (int j = 0; j < L; ++j) levels.emplace_back(1 << j);
  }
  template <bool kB, bool kL>
  void analyse() {
    analyse_level<kB, kL>(fine, levels[top - 1]);
    for (int j = top - 2; j >= 0; --j) analyse_level<kB, kL>(levels[j + 1].coarse, levels[j]);
  }
  // In place: overwrites `fine` with the finest level's gammas.
  template <bool kB, bool kL>
  void analyse_in_place() {
    step_in_place<kB, kL>(fine, levels[top - 1].coarse, levels[top - 1].w);
    for (int j = top - 2; j >= 0; --j) {
      step_in_place<kB, kL>(levels[j + 1].coarse, levels[j].coarse, levels[j].w);
    }
  }
};

// The forest's vertex number at each grid point of one root at the finest level (rows and columns
// as Grid): corners t0 = (0,0), t1 = (n,0), t2 = (n,n), children by subdivision.h's child_of.
std::vector<uint32_t> root_map(const GeodesicForest& forest, uint32_t root, Grid& shape_of) {
  const int L = forest.level();
  const int n = 1 << L;
  std::vector<uint32_t> map(shape_of.v.size(), 0);
  using P = std::array<int, 2>;
  std::function<void(int, uint32_t, std::array<P, 3>)> down = [&](int j, uint32_t f,
                                                                  std::array<P, 3> t) {
    if (j == L) {
      const Triangle& tri = forest.faces(L)[f];
      for (int k = 0; k < 3; ++k) map[shape_of[t[k][0]] - shape_of.v.data() + t[k][1]] = tri[k];
      return;
    }
    auto mid = [](P a, P b) { return P{(a[0] + b[0]) / 2, (a[1] + b[1]) / 2}; };
    const std::array<P, 3> m = {mid(t[1], t[2]), mid(t[2], t[0]), mid(t[0], t[1])};
    for (int c = 0; c < 4; ++c) down(j + 1, 4 * f + c, child_of(t, m, c));
  };
  down(0, root, {P{0, 0}, P{n, 0}, P{n, n}});
  return map;
}

template <typename F>
double timed(F&& f) {
  const double t0 = thread_cpu_ms();
  f();
  return thread_cpu_ms() - t0;
}

}  // namespace

int main(int argc, char** argv) {
  const ShapeKind shape = argc > 1 && std::string(argv[1]) == "icosahedron"
                              ? ShapeKind::kIcosahedron
                              : ShapeKind::kTetrahedron;
  const int L = argc > 2 ? std::atoi(argv[2]) : 9;
  const int rounds = argc > 3 ? std::atoi(argv[3]) : 60;
  const GeodesicForest forest(shape, L);
  const int R = static_cast<int>(forest.shape().root_count());
  const auto linear = make_transform(forest, Basis::kLinear);
  const auto butterfly = make_transform(forest, Basis::kButterfly);
  const auto lifted = make_transform(forest, Basis::kLiftedButterfly);
  const size_t N = forest.vertex_count(L);
  std::vector<double> input(N), c(N);
  for (size_t i = 0; i < N; ++i) input[i] = std::sin(0.001 * static_cast<double>(i));

  // One pyramid per root, each filled from its own vertices: the best case (no halos filled, no
  // irregular vertices, the root edges' vertices held by both roots).
  std::vector<Pyramid> pyr;
  std::vector<std::vector<uint32_t>> order(R);  // forest numbers of a root's vertices, grid order
  std::vector<uint32_t> slot;  // their places in the grid (the same for every root)
  for (int k = 0; k < R; ++k) {
    pyr.emplace_back(L);
    const std::vector<uint32_t> map = root_map(forest, static_cast<uint32_t>(k), pyr[k].fine);
    Grid& g = pyr[k].fine;
    for (int r = 0; r <= g.n; ++r) {
      const auto row = static_cast<uint32_t>(g[r] - g.v.data());
      for (int col = 0; col <= r; ++col) {
        order[k].push_back(map[row + static_cast<uint32_t>(col)]);
        if (k == 0) slot.push_back(row + static_cast<uint32_t>(col));
      }
    }
  }
  auto fill_fine = [&] {
    for (int k = 0; k < R; ++k) {
      double* g = pyr[k].fine.v.data();
      const uint32_t* o = order[k].data();
      for (size_t i = 0; i < slot.size(); ++i) g[slot[i]] = input[o[i]];
    }
  };
  std::vector<std::vector<uint32_t>> sorted = order;
  for (auto& s : sorted) std::sort(s.begin(), s.end());

  // The stencil arithmetic is Figure 5's: one level of structured Butterfly gives the library's
  // gammas at the interior vertices of root 0 (the far corners summed in another order, so to
  // round-off, not to the bit).
  {
    fill_fine();
    analyse_level<true, false>(pyr[0].fine, pyr[0].levels[L - 1]);
    std::copy(input.begin(), input.end(), c.begin());
    std::vector<double> once(c);
    butterfly->analyse(once, L, L - 1);
    Level& top = pyr[0].levels[L - 1];
    const std::vector<uint32_t> map = root_map(forest, 0, pyr[0].fine);
    const int n = top.coarse.n;
    double worst = 0;
    size_t compared = 0;
    auto at = [&](int fr, int fc) {
      return map[static_cast<size_t>(pyr[0].fine[fr] - pyr[0].fine.v.data()) +
                 static_cast<size_t>(fc)];
    };
    for (int r = 2; r + 3 <= n; ++r) {
      for (int col = 2; col + 3 <= r; ++col) {
        const double d[3] = {top.a[r][col] - once[at(2 * r, 2 * col + 1)],
                             top.b[r][col] - once[at(2 * r + 1, 2 * col)],
                             top.c[r][col] - once[at(2 * r + 1, 2 * col + 1)]};
        for (double x : d) worst = std::max(worst, std::fabs(x));
        compared += 3;
      }
    }
    std::printf(
        "check: %zu interior gammas of level %d, largest difference from the library's "
        "Butterfly %.1e\n",
        compared, L - 1, worst);
    if (!(worst < 1e-14)) return 1;
  }

  enum {
    kBw,
    kLin,
    kBut,
    kLift,
    kSLin,
    kSBut,
    kSLift,
    kILin,
    kIBut,
    kILift,
    kPermIn,
    kPermOut,
    kPermSorted,
    kCount
  };
  const char* names[kCount] = {"bandwidth reference (as transform_bench)",
                               "library linear",
                               "library butterfly",
                               "library lifted butterfly",
                               "structured linear, every root",
                               "structured butterfly, every root",
                               "structured lifted butterfly, every root",
                               "in place: structured linear",
                               "in place: structured butterfly",
                               "in place: structured lifted butterfly",
                               "permutation in: forest order -> grids",
                               "permutation out: grids -> forest order",
                               "in and out, indices sorted (lower bound)"};
  std::vector<double> best(kCount, 1e30);
  for (int round = 0; round < rounds; ++round) {
    auto run = [&](int k, auto&& f) { best[k] = std::min(best[k], timed(f)); };
    std::copy(input.begin(), input.end(), c.begin());
    run(kBw, [&] {
      for (int j = L - 1; j >= 0; --j) {
        double* p = c.data();
        const uint32_t end = forest.vertex_count(j + 1);
        for (uint32_t m = forest.vertex_count(j); m < end; ++m) p[m] = 0.5 * p[m] + 0.25;
      }
    });
    std::copy(input.begin(), input.end(), c.begin());
    run(kLin, [&] { linear->analyse(c, L); });
    std::copy(input.begin(), input.end(), c.begin());
    run(kBut, [&] { butterfly->analyse(c, L); });
    std::copy(input.begin(), input.end(), c.begin());
    run(kLift, [&] { lifted->analyse(c, L); });
    fill_fine();
    run(kSLin, [&] {
      for (auto& p : pyr) p.analyse<false, false>();
    });
    run(kSBut, [&] {
      for (auto& p : pyr) p.analyse<true, false>();
    });
    run(kSLift, [&] {
      for (auto& p : pyr) p.analyse<true, true>();
    });
    fill_fine();
    run(kILin, [&] {
      for (auto& p : pyr) p.analyse_in_place<false, false>();
    });
    fill_fine();
    run(kIBut, [&] {
      for (auto& p : pyr) p.analyse_in_place<true, false>();
    });
    fill_fine();
    run(kILift, [&] {
      for (auto& p : pyr) p.analyse_in_place<true, true>();
    });
    run(kPermIn, fill_fine);
    run(kPermOut, [&] {
      for (int k = 0; k < R; ++k) {
        const double* g = pyr[k].fine.v.data();
        const uint32_t* o = order[k].data();
        for (size_t i = 0; i < slot.size(); ++i) c[o[i]] = g[slot[i]];
      }
    });
    run(kPermSorted, [&] {
      for (int k = 0; k < R; ++k) {
        double* g = pyr[k].fine.v.data();
        const uint32_t* o = sorted[k].data();
        for (size_t i = 0; i < slot.size(); ++i) g[slot[i]] = input[o[i]];
        for (size_t i = 0; i < slot.size(); ++i) c[o[i]] = g[slot[i]];
      }
    });
  }
  std::printf("%s level %d: %zu vertices, %d roots of %zu; minimum thread CPU time of %d rounds\n",
              std::string(shape_name(shape)).c_str(), L, N, R, slot.size(), rounds);
  for (int k = 0; k < kCount; ++k) {
    std::printf("%-45s %9.4f ms %7.2fx bandwidth\n", names[k], best[k], best[k] / best[kBw]);
  }
  const double perms = best[kPermIn] + best[kPermOut];
  std::printf("lifted butterfly, library / structured: %.2fx; with both permutations %.2fx\n",
              best[kLift] / best[kSLift], best[kLift] / (best[kSLift] + perms));
  std::printf("butterfly, library / structured: %.2fx; with both permutations %.2fx\n",
              best[kBut] / best[kSBut], best[kBut] / (best[kSBut] + perms));
  std::printf(
      "in place: lifted butterfly, library / structured %.2fx, with both permutations "
      "%.2fx; butterfly %.2fx, %.2fx\n",
      best[kLift] / best[kILift], best[kLift] / (best[kILift] + perms), best[kBut] / best[kIBut],
      best[kBut] / (best[kIBut] + perms));
  std::printf("linear, library / structured: %.2fx; in place %.2fx\n", best[kLin] / best[kSLin],
              best[kLin] / best[kILin]);
  std::printf("structured lifted butterfly / structured linear: %.2fx\n",
              best[kSLift] / best[kSLin]);
  return pyr[0].levels[0].coarse[0][0] == 12345.0;  // keeps the results alive
}
