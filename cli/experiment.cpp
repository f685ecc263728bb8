#include "experiment.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

#include "spherelet/experiments/earth.h"
#include "spherelet/experiments/plot.h"
#include "spherelet/experiments/sqrt_abs.h"

namespace spherelet::cli {
namespace {

struct ExperimentOptions {
  std::string name;
  std::string out = "experiments-out";
  std::string shape;  // empty: the experiment's own default
  int level = 0;      // 0: the experiment's own default
  std::string raster = experiments::kEtopo5;
  bool full_resolution = false;
};

// Written next to its final name and renamed, so a failure never leaves half a file.
void write_file(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".partial";
  try {
    {
      std::ofstream out(tmp, std::ios::binary);
      out << text;
      if (!out.flush()) throw std::runtime_error("cannot write " + tmp.string());
    }
    std::filesystem::rename(tmp, path);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
}

// The output folder, made (or found unusable) before any long computation starts.
void prepare_output(const ExperimentOptions& o) {
  std::filesystem::create_directories(o.out);
  const auto probe = std::filesystem::path(o.out) / ".spherelet-write-test";
  write_file(probe, "");
  std::filesystem::remove(probe);
}

// Writes NAME.csv and NAME.png into the output folder.
void write_curves(const ExperimentOptions& o, const std::vector<experiments::CurvePoint>& points,
                  const std::string& title) {
  const std::filesystem::path dir(o.out);
  const auto csv = dir / (o.name + ".csv");
  write_file(csv, experiments::curves_csv(points));
  std::string error;
  const auto png = dir / (o.name + ".png");
  if (!experiments::plot_curves(csv, png, {title}, &error)) throw std::runtime_error(error);
  std::printf("wrote %s and %s\n", csv.c_str(), png.c_str());
}

void run_sqrt_abs(const ExperimentOptions& o) {
  const std::string shape = o.shape.empty() ? "icosahedron" : o.shape;
  const int level = o.level > 0 ? o.level : 8;
  std::fprintf(stderr, "sqrt-abs: expanding on the %s to level %d (error at level %d)...\n",
               shape.c_str(), level, level + 1);
  const auto result = experiments::run_sqrt_abs(*parse_shape(shape), level);
  write_curves(o, result.points, "f = sqrt(|s_x|): Linear and lifted Linear (Figure 10)");
  std::printf("relative l1   linear coeffs   lifted coeffs   lifted / linear\n");
  for (const auto& r : result.ratios) {
    std::printf("%11.4g %15.0f %15.0f %17.2f\n", r.relative_l1, r.linear, r.lifted,
                r.lifted / r.linear);
  }
}

// Figure 12: the map as raw float32 (for other tools) and as a pseudo-coloured PNG.
void write_picture(const ExperimentOptions& o, const experiments::EarthResult::Picture& p,
                   size_t target) {
  const std::string stem =
      (std::filesystem::path(o.out) / ("earth-butterfly-" + std::to_string(target))).string();
  write_file(stem + ".f32", std::string(reinterpret_cast<const char*>(p.metres.data()),
                                        p.metres.size() * sizeof(float)));
  char title[160];
  std::snprintf(title, sizeof title, "Butterfly, %zu coefficients, relative l1 %.3f (Figure 12)",
                p.point.coefficients, p.point.error.relative_l1);
  std::string error;
  if (!experiments::plot_map(stem + ".f32", p.width, p.height, stem + ".png", title, &error)) {
    throw std::runtime_error(error);
  }
  std::printf("picture: %zu coefficients%s, relative l1 %.4f -> %s.png\n", p.point.coefficients,
              p.point.coefficients < target * 95 / 100 ? " (all the expansion holds)" : "",
              p.point.error.relative_l1, stem.c_str());
}

void run_earth(const ExperimentOptions& o) {
  experiments::EarthOptions e;
  e.raster = o.raster;
  e.halve_resolution = !o.full_resolution;
  if (!o.shape.empty()) e.shape = *parse_shape(o.shape);
  if (o.level > 0) e.level = o.level;
  std::fprintf(stderr, "earth: %s on the %s to level %d, eight bases...\n", e.raster.c_str(),
               std::string(shape_name(e.shape)).c_str(), e.level);
  const auto result = experiments::run_earth(e);
  std::printf("%s\n%-18s %16s %16s\n", result.raster.c_str(), "basis", "coeffs at 7 %",
              "coeffs at 2 %");
  for (const auto& r : result.rows) {
    std::printf("%-18s %16.0f %16.0f\n", std::string(basis_name(r.basis)).c_str(), r.at_7_percent,
                r.at_2_percent);
  }
  std::printf("%-18s %16d %16d\n", "paper (any basis)", 7200, 119000);
  const std::string source = o.raster == experiments::kEtopo5 ? "ETOPO5" : o.raster;
  write_curves(o, result.points,
               source + ", " + std::string(shape_name(e.shape)) + " to level " +
                   std::to_string(e.level) + " (Figure 11, left)");
  for (size_t i = 0; i < result.pictures.size(); ++i) {
    write_picture(o, result.pictures[i], e.picture_coefficients[i]);
  }
}

}  // namespace

void add_experiment_command(CLI::App& app) {
  auto o = std::make_shared<ExperimentOptions>();
  CLI::App* cmd = app.add_subcommand("experiment", "The paper's experiments: CSV and PNG plots");
  cmd->add_option("name", o->name, "Experiment")
      ->required()
      ->check(CLI::IsMember({"sqrt-abs", "earth"}));
  cmd->add_option("--out", o->out, "Output folder")->capture_default_str();
  cmd->add_option("--shape", o->shape,
                  "Base shape (default: icosahedron for sqrt-abs, tetrahedron for earth)")
      ->check(CLI::IsMember({"tetrahedron", "octahedron", "icosahedron", "hemisphere"}));
  cmd->add_option("--level", o->level,
                  "Finest level of the expansion (default: 8 for sqrt-abs, 9 for earth)")
      ->check(CLI::Range(2, 10));
  cmd->add_option("--raster", o->raster, "earth: the raster to expand (any GDAL dataset name)")
      ->capture_default_str();
  cmd->add_flag("--full-resolution", o->full_resolution,
                "earth: expand the raster as it is, not halved as the paper did (5' -> 10')");
  cmd->callback([o] {
    prepare_output(*o);
    if (o->name == "sqrt-abs") run_sqrt_abs(*o);
    if (o->name == "earth") run_earth(*o);
  });
}

}  // namespace spherelet::cli
