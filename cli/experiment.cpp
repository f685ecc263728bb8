#include "experiment.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

#include "spherelet/experiments/plot.h"
#include "spherelet/experiments/sqrt_abs.h"

namespace spherelet::cli {
namespace {

struct ExperimentOptions {
  std::string name;
  std::string out = "experiments-out";
  std::string shape = "icosahedron";
  int level = 8;
};

// Written next to its final name and renamed, so a failure never leaves half a file.
void write_file(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".partial";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

void run_sqrt_abs(const ExperimentOptions& o) {
  const std::filesystem::path dir(o.out);
  std::filesystem::create_directories(dir);
  std::fprintf(stderr, "sqrt-abs: expanding on the %s to level %d (error at level %d)...\n",
               o.shape.c_str(), o.level, o.level + 1);
  const auto result = experiments::run_sqrt_abs(*parse_shape(o.shape), o.level);
  const auto csv = dir / "sqrt-abs.csv";
  write_file(csv, experiments::curves_csv(result.points));
  std::string error;
  const auto png = dir / "sqrt-abs.png";
  if (!experiments::plot_curves(csv, png, {"f = sqrt(|s_x|): Linear and lifted Linear (Figure 10)"},
                                &error)) {
    throw std::runtime_error(error);
  }
  std::printf("relative l1   linear coeffs   lifted coeffs   lifted / linear\n");
  for (const auto& r : result.ratios) {
    std::printf("%11.4g %15.0f %15.0f %17.2f\n", r.relative_l1, r.linear, r.lifted,
                r.lifted / r.linear);
  }
  std::printf("wrote %s and %s\n", csv.c_str(), png.c_str());
}

}  // namespace

void add_experiment_command(CLI::App& app) {
  auto o = std::make_shared<ExperimentOptions>();
  CLI::App* cmd = app.add_subcommand("experiment", "The paper's experiments: CSV and PNG plots");
  cmd->add_option("name", o->name, "Experiment")->required()->check(CLI::IsMember({"sqrt-abs"}));
  cmd->add_option("--out", o->out, "Output folder")->capture_default_str();
  cmd->add_option("--shape", o->shape, "Base shape")
      ->check(CLI::IsMember({"tetrahedron", "octahedron", "icosahedron", "hemisphere"}))
      ->capture_default_str();
  cmd->add_option("--level", o->level, "Finest level of the expansion")
      ->check(CLI::Range(2, 10))
      ->capture_default_str();
  cmd->callback([o] {
    if (o->name == "sqrt-abs") run_sqrt_abs(*o);
  });
}

}  // namespace spherelet::cli
