#include "demo.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "spherelet/core/error_metrics.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/threshold.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet::cli {
namespace {

struct DemoOptions {
  std::string shape = "icosahedron";
  std::vector<std::string> bases = {"linear", "lifted-linear"};
  int level = 8;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void run_basis(const GeodesicForest& forest, Basis basis) {
  const int level = forest.level();
  const auto f = [](const Vec3& s) { return std::sqrt(std::abs(s.x)); };
  auto t0 = std::chrono::steady_clock::now();
  const auto transform = make_transform(forest, basis);
  const double setup = seconds_since(t0);
  const bool faces = is_face_basis(basis);
  const FlatVector<double> samples =
      faces ? sample_faces(forest, level, f) : sample_vertices(forest, level, f);
  const FlatVector<double> weights =
      faces ? face_areas(forest, level) : vertex_areas(forest, level);
  std::printf("\n%s (filters %.3f s)\n%10s %12s %12s %10s %10s\n",
              std::string(basis_name(basis)).c_str(), setup, "threshold", "coefficients", "rel. l1",
              "analysis", "synthesis");
  for (int i = 0; i <= 12; i += 2) {
    const double eps = std::ldexp(1.0, -i);
    FlatVector<double> c = samples;
    t0 = std::chrono::steady_clock::now();
    transform->analyse(c, level);
    const double analysis = seconds_since(t0);
    const ThresholdCount count = apply_threshold(*transform, c, level, eps, 1.0);
    t0 = std::chrono::steady_clock::now();
    transform->synthesise(c, 0, level);
    const double synthesis = seconds_since(t0);
    std::printf("%10s %12zu %12.5f %9.1fms %9.1fms\n", ("2^-" + std::to_string(i)).c_str(),
                count.kept, error_norms(samples, c, weights).relative_l1, analysis * 1e3,
                synthesis * 1e3);
  }
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto options = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "Analyse, threshold and synthesise f = sqrt(|s_x|) (the paper's section 3.8)");
  cmd->add_option("--shape", options->shape, "Base shape")
      ->check(CLI::IsMember({"tetrahedron", "octahedron", "icosahedron", "hemisphere"}))
      ->capture_default_str();
  std::vector<std::string> names;
  for (Basis b : all_bases()) names.emplace_back(basis_name(b));
  cmd->add_option("--basis", options->bases, "Bases to compare")
      ->check(CLI::IsMember(names))
      ->capture_default_str();
  cmd->add_option("--level", options->level, "Finest subdivision level")
      ->check(CLI::Range(1, 10))
      ->capture_default_str();
  cmd->callback([options] {
    const auto t0 = std::chrono::steady_clock::now();
    const GeodesicForest forest(*parse_shape(options->shape), options->level);
    std::printf("f = sqrt(|s_x|) on the %s to level %d: %u vertices, %u faces (set up in %.3f s)\n",
                options->shape.c_str(), options->level, forest.vertex_count(options->level),
                forest.face_count(options->level), seconds_since(t0));
    for (const std::string& name : options->bases) run_basis(forest, *parse_basis(name));
  });
}

}  // namespace spherelet::cli
