// Probe (issue 2): layouts of the primal lifting's scatter (VertexTransform::update, section 3.5)
// at tetrahedron level 9, every level of lifted Butterfly's update alone, in one process, trials
// interleaved, minimum thread CPU time. Every variant but the one marked gives the library's bits
// (checked on every trial).
//
//   build/ci/bench/spherelet_update_probe [rounds]
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "spherelet/core/vertex_transform.h"
#include "thread_cpu.h"

using namespace spherelet;

namespace {
struct Row {
  double s1, s2;
  uint32_t a, b;
};
}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::atoi(argv[1]) : 60;
  const int L = 9;
  const GeodesicForest forest(ShapeKind::kTetrahedron, L);
  VertexTransform t(forest, Basis::kLiftedButterfly);
  const size_t N = forest.vertex_count(L);
  std::vector<double> input(N), c(N), ref(N);
  for (size_t i = 0; i < N; ++i) input[i] = 1e-3 * std::sin(0.001 * static_cast<double>(i));
  std::vector<std::vector<Row>> rows(L);
  std::vector<std::vector<uint64_t>> pairs(L);
  std::vector<std::vector<double>> wpairs(L);
  for (int j = 0; j < L; ++j) {
    const auto& p = t.prediction(j);
    for (size_t i = 0; i < p.count; ++i) {
      rows[j].push_back({t.lift_v1(j)[i], t.lift_v2(j)[i], p.site[0][i], p.site[1][i]});
      pairs[j].push_back(uint64_t{p.site[0][i]} | uint64_t{p.site[1][i]} << 32);
      wpairs[j].push_back(t.lift_v1(j)[i]);
      wpairs[j].push_back(t.lift_v2(j)[i]);
    }
  }
  // Prediction and update fused in one pass, the update software-pipelined `lag` new vertices
  // behind the prediction, would give the same bits if every prediction that reads v1 or v2 of m
  // ran before m's update. The lag that needs, per new vertex of the finest level:
  {
    const auto& p = t.prediction(L - 1);
    std::vector<long> last(p.first_vertex, -1);  // the last new vertex whose stencil reads k
    for (size_t i = 0; i < p.count; ++i) {
      for (int k = 0; k < 8; ++k) {
        last[p.site[k][i]] = std::max(last[p.site[k][i]], static_cast<long>(i));
      }
    }
    std::vector<long> need(p.count);
    for (size_t i = 0; i < p.count; ++i) {
      need[i] = std::max(last[p.site[0][i]], last[p.site[1][i]]) - static_cast<long>(i);
    }
    std::sort(need.begin(), need.end());
    const auto over = std::count_if(need.begin(), need.end(), [](long v) { return v > 1024; });
    std::printf("fused pass, lag needed at level %d: median %ld, largest %ld, %.1f %% over 1024\n",
                L, need[need.size() / 2], need.back(),
                100.0 * static_cast<double>(over) / static_cast<double>(need.size()));
  }
  auto plain = [&](double* cc) {
    for (int j = L - 1; j >= 0; --j) {
      const auto& p = t.prediction(j);
      const double* gamma = cc + p.first_vertex;
      const double *s1 = t.lift_v1(j).data(), *s2 = t.lift_v2(j).data();
      const uint32_t *v1 = p.site[0], *v2 = p.site[1];
      for (size_t i = 0; i < p.count; ++i) {
        const double g = gamma[i];
        const double t1 = s1[i] * g, t2 = s2[i] * g;
        const uint32_t a = v1[i], b = v2[i];
        cc[a] += t1;
        cc[b] += t2;
      }
    }
  };
  auto packed = [&](double* cc) {
    for (int j = L - 1; j >= 0; --j) {
      const auto& p = t.prediction(j);
      const double* gamma = cc + p.first_vertex;
      const Row* r = rows[j].data();
      for (size_t i = 0; i < p.count; ++i) {
        const double g = gamma[i];
        const double t1 = r[i].s1 * g, t2 = r[i].s2 * g;
        const uint32_t a = r[i].a, b = r[i].b;
        cc[a] += t1;
        cc[b] += t2;
      }
    }
  };
  auto pair64 = [&](double* cc) {
    for (int j = L - 1; j >= 0; --j) {
      const auto& p = t.prediction(j);
      const double* gamma = cc + p.first_vertex;
      const uint64_t* q = pairs[j].data();
      const double* w = wpairs[j].data();
      for (size_t i = 0; i < p.count; ++i) {
        const double g = gamma[i];
        const double t1 = w[2 * i] * g, t2 = w[2 * i + 1] * g;
        const uint64_t ab = q[i];
        cc[static_cast<uint32_t>(ab)] += t1;
        cc[ab >> 32] += t2;
      }
    }
  };
  auto wpair = [&](double* cc) {
    for (int j = L - 1; j >= 0; --j) {
      const auto& p = t.prediction(j);
      const double* gamma = cc + p.first_vertex;
      const double* w = wpairs[j].data();
      const uint32_t *v1 = p.site[0], *v2 = p.site[1];
      for (size_t i = 0; i < p.count; ++i) {
        const double g = gamma[i];
        const double t1 = w[2 * i] * g, t2 = w[2 * i + 1] * g;
        const uint32_t a = v1[i], b = v2[i];
        cc[a] += t1;
        cc[b] += t2;
      }
    }
  };
  // Not the same bits: the terms go to a separate array (no read-modify-write chains through
  // lambda), to see what the chains cost.
  std::vector<double> sink(2 * N);
  auto nochain = [&](double* cc) {
    for (int j = L - 1; j >= 0; --j) {
      const auto& p = t.prediction(j);
      const double* gamma = cc + p.first_vertex;
      const double *s1 = t.lift_v1(j).data(), *s2 = t.lift_v2(j).data();
      const uint32_t *v1 = p.site[0], *v2 = p.site[1];
      double* o = sink.data();
      for (size_t i = 0; i < p.count; ++i) {
        const double g = gamma[i];
        o[2 * i] = s1[i] * g + cc[v1[i]];
        o[2 * i + 1] = s2[i] * g + cc[v2[i]];
      }
    }
  };
  const char* names[] = {"plain (library)", "packed row {s1,s2,a,b}", "64-bit pair + weight pairs",
                         "no RMW chain (not the transform)", "weight pairs, forest indices"};
  double best[5] = {1e30, 1e30, 1e30, 1e30, 1e30};
  std::copy(input.begin(), input.end(), ref.begin());
  plain(ref.data());
  for (int r = 0; r < rounds; ++r) {
    int k = 0;
    auto run = [&](auto&& fn) {
      std::copy(input.begin(), input.end(), c.begin());
      const double t0 = thread_cpu_ms();
      fn(c.data());
      best[k] = std::min(best[k], thread_cpu_ms() - t0);
      if (k != 3 && std::memcmp(c.data(), ref.data(), N * sizeof(double)) != 0) {
        std::printf("variant %d differs\n", k);
      }
      ++k;
    };
    run(plain);
    run(packed);
    run(pair64);
    run(nochain);
    run(wpair);
  }
  for (int k = 0; k < 5; ++k) std::printf("%-36s %.4f ms\n", names[k], best[k]);
  return 0;
}
