#include "experiment.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "spherelet/experiments/brdf.h"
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
  double incidence_azimuth = 30;  // brdf, degrees
  bool no_reemission = false;     // brdf
  bool deep_refinement = false;   // earth: Figure 11 (middle)
  int deep_level = 0;             // 0: level + 1
  int deep_max_exponent = 12;
  bool l1_rule = false;   // earth
  int lifting_depth = 2;  // earth, the oracle
  std::string lifting = "finest";
  std::string samples = "error-level";
  double threshold_scale = 1;
  std::vector<std::string> bases;  // earth, brdf; empty: the paper's eight
};

// "eight bases" or "2 bases (--bases)", for messages.
std::string bases_text(const ExperimentOptions& o) {
  return o.bases.empty() ? "eight bases" : std::to_string(o.bases.size()) + " bases (--bases)";
}

std::vector<Basis> bases_of(const ExperimentOptions& o) {
  std::vector<Basis> out;
  for (const std::string& name : o.bases) out.push_back(*parse_basis(name));
  return out;
}

// The curve options every experiment shares (compression_curve.h).
experiments::CurveOptions curve_options(const ExperimentOptions& o) {
  experiments::CurveOptions c;
  c.lifting = *parse_lifting_integrals(o.lifting);
  c.sampling = *experiments::parse_sampling(o.samples);
  c.threshold_scale = o.threshold_scale;
  return c;
}

// What the expansion to `level` started from, for messages and plot titles: "samples at level
// 10, finest lifting" (and the threshold scale when it is not 1).
std::string variant(const ExperimentOptions& o, int level) {
  const bool below = o.samples == "error-level";
  std::string s = "samples at level " + std::to_string(below ? level + 1 : level) + ", " +
                  o.lifting + " lifting";
  if (o.threshold_scale != 1) {
    char scale[48];
    std::snprintf(scale, sizeof scale, ", thresholds x %.6g", o.threshold_scale);
    s += scale;
  }
  return s;
}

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
  std::fprintf(stderr, "sqrt-abs: expanding on the %s to level %d (error at level %d; %s)...\n",
               shape.c_str(), level, level + 1, variant(o, level).c_str());
  const auto result = experiments::run_sqrt_abs(*parse_shape(shape), level, 17, curve_options(o));
  write_curves(o, result.points,
               "f = sqrt(|s_x|): Linear and lifted Linear (Figure 10)\n" + variant(o, level));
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

// Figure 11 (middle) and section 5.1's memory figures: the oracle's points beside the paper's.
void write_deep_refinement(const ExperimentOptions& o, const experiments::EarthOptions& e,
                           const experiments::EarthResult& result) {
  std::printf(
      "deep refinement to level %d (errors at level %d; lifting depth %d; the oracle lifts with "
      "the paper's rule at each vertex's finest present level), the oracle's own memory:\n",
      e.deep_level, e.deep_level + 1, e.lifting_depth);
  if (e.curve.threshold_scale != 1) {
    std::printf("thresholds are %.6g x 2^-i; the paper's column is at 2^-9 and 2^-10\n",
                e.curve.threshold_scale);
  }
  std::printf("%-18s %9s %12s %11s %10s %8s %22s\n", "basis", "threshold", "coefficients",
              "relative l1", "oracle MB", "seconds", "paper: coefficients, MB");
  for (const auto& d : result.deep) {
    const int i = d.point.exponent;
    const char* paper = i == 9 ? "4616, 27 (10 data)" : i == 10 ? "10287, 43" : "";
    std::printf("%-18s %6s-%-2d %12zu %11.4f %10.1f %8.2f %22s\n",
                std::string(basis_name(d.point.basis)).c_str(), "2^", i, d.point.coefficients,
                d.point.error.relative_l1, static_cast<double>(d.stats.peak_bytes) / 1e6, d.seconds,
                paper);
  }
  std::printf("the raster the oracle reads: %.1f MB\n",
              static_cast<double>(result.raster_bytes) / 1e6);
  for (Basis basis : e.deep_bases) {
    std::vector<experiments::CurvePoint> oracle, dense;
    for (const auto& d : result.deep) {
      if (d.point.basis == basis) oracle.push_back(d.point);
    }
    for (const auto& p : result.points) {
      if (p.basis == basis) dense.push_back(p);
    }
    std::printf(
        "%s, coefficients for relative l1 7 %% / 5 %% (interpolated): oracle %.0f / %.0f, "
        "dense %.0f / %.0f\n",
        std::string(basis_name(basis)).c_str(), experiments::coefficients_for_error(oracle, 0.07),
        experiments::coefficients_for_error(oracle, 0.05),
        experiments::coefficients_for_error(dense, 0.07),
        experiments::coefficients_for_error(dense, 0.05));
  }
  const std::filesystem::path dir(o.out);
  const auto csv = dir / "earth-deep-refinement.csv";
  write_file(csv, experiments::deep_refinement_csv(result, e));
  const auto png = dir / "earth-deep-refinement.png";
  std::string error;
  const std::string title = "ETOPO5, deep-refinement oracle to level " +
                            std::to_string(e.deep_level) +
                            " (Figure 11, middle)\ndense: " + variant(o, e.level);
  if (!experiments::plot_curves(csv, png, {title}, &error)) throw std::runtime_error(error);
  std::printf("wrote %s and %s\n", csv.c_str(), png.c_str());
}

void run_earth(const ExperimentOptions& o) {
  experiments::EarthOptions e;
  e.raster = o.raster;
  e.halve_resolution = !o.full_resolution;
  if (!o.shape.empty()) e.shape = *parse_shape(o.shape);
  if (o.level > 0) e.level = o.level;
  e.curve = curve_options(o);
  e.bases = bases_of(o);
  if (o.l1_rule) e.curve.rule = ThresholdRule::kL1;
  if (o.deep_refinement) {
    e.deep_level = o.deep_level > 0 ? o.deep_level : e.level + 1;
    e.deep_max_exponent = o.deep_max_exponent;
    e.lifting_depth = o.lifting_depth;
  }
  std::fprintf(stderr, "earth: %s on the %s to level %d (error at level %d; %s), %s...\n",
               e.raster.c_str(), std::string(shape_name(e.shape)).c_str(), e.level, e.level + 1,
               variant(o, e.level).c_str(), bases_text(o).c_str());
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
                   std::to_string(e.level) + " (Figure 11, left)\n" + variant(o, e.level) +
                   (o.l1_rule ? ", l1 rule" : ""));
  for (size_t i = 0; i < result.pictures.size(); ++i) {
    write_picture(o, result.pictures[i], e.picture_coefficients[i]);
  }
  if (o.deep_refinement) write_deep_refinement(o, e, result);
}

// Figure 13: a function over the hemisphere as raw float32 on its polar grid and as a PNG.
void write_hemisphere(const ExperimentOptions& o, const experiments::BrdfResult::Picture& p,
                      const std::string& name, const std::string& title, double z_max) {
  const std::string stem = (std::filesystem::path(o.out) / name).string();
  write_file(stem + ".f32", std::string(reinterpret_cast<const char*>(p.values.data()),
                                        p.values.size() * sizeof(float)));
  std::string error;
  if (!experiments::plot_hemisphere(stem + ".f32", p.rows, p.cols, stem + ".png", title, z_max,
                                    &error)) {
    throw std::runtime_error(error);
  }
  std::printf("picture: %s -> %s.png\n", title.c_str(), stem.c_str());
}

void print_brdf_tables(const experiments::BrdfResult& r) {
  std::printf("Figure 13, lifted Butterfly:\n%9s %13s %11s %13s %11s\n", "threshold",
              "paper coeffs", "paper l1", "our coeffs", "our l1");
  for (const auto& row : r.paper_rows) {
    std::printf("%6s-%-2d %13zu %11.3f %13zu %11.4f\n", "2^", row.exponent, row.paper_coefficients,
                row.paper_relative_l1, row.lifted_butterfly.coefficients,
                row.lifted_butterfly.error.relative_l1);
  }
  std::printf("coefficients needed for the paper's errors:\n%-18s %10s %10s %10s\n", "basis",
              "l1 0.35", "l1 0.065", "l1 0.015");
  for (const auto& b : r.bases) {
    std::printf("%-18s %10.0f %10.0f %10.0f\n", std::string(basis_name(b.basis)).c_str(),
                b.at_paper_errors[0], b.at_paper_errors[1], b.at_paper_errors[2]);
  }
  std::printf("%-18s %10d %10d %10d\n", "paper (lifted bf.)", 19, 73, 203);
}

void print_brdf_regions(const experiments::BrdfResult& r, const experiments::BrdfOptions& b) {
  if (r.regions.empty()) return;
  std::printf(
      "where the lifted Butterfly's error and kept wavelets sit (lobe: within %g deg of the "
      "mirror direction; band: within %g deg of the horizon, outside the lobe; rest: the "
      "others):\n%9s %7s %6s %8s %8s %8s %8s %6s %6s %6s\n",
      b.lobe_degrees, b.horizon_degrees, "threshold", "coeffs", "roots", "l1", "l1 lobe", "l1 band",
      "l1 rest", "lobe", "band", "rest");
  for (const auto& row : r.regions) {
    std::printf("%6s-%-2d %7zu %6zu %8.4f %8.4f %8.4f %8.4f %6zu %6zu %6zu\n", "2^",
                row.point.exponent, row.point.coefficients, row.roots, row.point.error.relative_l1,
                row.part[0].relative_l1, row.part[1].relative_l1, row.part[2].relative_l1,
                row.part[0].wavelets, row.part[1].wavelets, row.part[2].wavelets);
  }
}

// Figure 13 as the paper made it: the deep-refinement oracle's points beside the paper's.
void write_brdf_deep_refinement(const ExperimentOptions& o, const experiments::BrdfOptions& b,
                                const experiments::BrdfResult& r) {
  std::printf(
      "deep refinement to level %d, lifted Butterfly (errors at level %d; lifting depth %d; the "
      "oracle lifts with the paper's rule at each vertex's finest present level):\n"
      "%9s %12s %9s %10s %11s %10s %8s %18s\n",
      b.level, b.level + 1, b.lifting_depth, "threshold", "coefficients", "vertices", "triangles",
      "relative l1", "oracle MB", "seconds", "paper: coeffs, l1");
  for (const auto& d : r.deep) {
    const int i = d.point.exponent;
    const char* paper = i == 3 ? "19, 0.35" : i == 6 ? "73, 0.065" : i == 9 ? "203, 0.015" : "";
    std::printf("%6s-%-2d %12zu %9u %10u %11.4f %10.2f %8.2f %18s\n", "2^", i, d.point.coefficients,
                d.vertices, d.triangles, d.point.error.relative_l1,
                static_cast<double>(d.stats.peak_bytes) / 1e6, d.seconds, paper);
  }
  std::vector<experiments::CurvePoint> oracle;
  for (const auto& d : r.deep) oracle.push_back(d.point);
  std::printf(
      "oracle, coefficients for the paper's l1 0.35 / 0.065 / 0.015 (interpolated): %.0f / "
      "%.0f / %.0f\n",
      experiments::coefficients_for_error(oracle, 0.35),
      experiments::coefficients_for_error(oracle, 0.065),
      experiments::coefficients_for_error(oracle, 0.015));
  const std::filesystem::path dir(o.out);
  const auto csv = dir / "brdf-deep-refinement.csv";
  write_file(csv, experiments::brdf_deep_refinement_csv(r, b));
  const auto png = dir / "brdf-deep-refinement.png";
  std::string error;
  const std::string title = "Schlick BRDF, deep-refinement oracle to level " +
                            std::to_string(b.level) + " (Figure 13)\ndense: " + variant(o, b.level);
  if (!experiments::plot_curves(csv, png, {title}, &error)) throw std::runtime_error(error);
  std::printf("wrote %s and %s\n", csv.c_str(), png.c_str());
}

void run_brdf(const ExperimentOptions& o) {
  if (!o.shape.empty() && o.shape != "hemisphere") {
    throw std::runtime_error("brdf expands over the hemisphere only, not the " + o.shape);
  }
  experiments::BrdfOptions b;
  if (o.level > 0) b.level = o.level;
  b.phi_i = o.incidence_azimuth * std::numbers::pi / 180;
  b.reemission = !o.no_reemission;
  b.curve = curve_options(o);
  b.bases = bases_of(o);
  b.deep_refinement = o.deep_refinement;
  b.deep_max_exponent = o.deep_max_exponent;
  b.lifting_depth = o.lifting_depth;
  char setting[160];
  std::snprintf(setting, sizeof setting, "Schlick%s, theta_i = pi/3 at %g deg, r = 0.05, p = 1",
                b.reemission ? "" : " without re-emission", o.incidence_azimuth);
  std::fprintf(stderr, "brdf: %s, hemisphere to level %d (error at level %d; %s), %s...\n", setting,
               b.level, b.level + 1, variant(o, b.level).c_str(), bases_text(o).c_str());
  const auto result = experiments::run_brdf(b);
  print_brdf_tables(result);
  print_brdf_regions(result, b);
  if (b.deep_refinement) write_brdf_deep_refinement(o, b, result);
  char curves_title[120];
  std::snprintf(curves_title, sizeof curves_title,
                "Schlick BRDF%s, azimuth %g deg, level %d (Figure 11, right)",
                b.reemission ? "" : " without re-emission", o.incidence_azimuth, b.level);
  write_curves(o, result.points, curves_title + std::string("\n") + variant(o, b.level));
  const auto& exact = result.exact.values;
  const double top = *std::max_element(exact.begin(), exact.end());
  write_hemisphere(o, result.exact, "brdf-exact", std::string("cos(theta_o) f_r: ") + setting, top);
  for (const auto& p : result.pictures) {
    char title[160];
    std::snprintf(title, sizeof title,
                  "lifted Butterfly, threshold 2^-%d: %zu coefficients, relative l1 %.3f "
                  "(Figure 13)",
                  p.point.exponent, p.point.coefficients, p.point.error.relative_l1);
    write_hemisphere(o, p, "brdf-lifted-butterfly-threshold" + std::to_string(p.point.exponent),
                     title, top);
  }
}

}  // namespace

void add_experiment_command(CLI::App& app) {
  auto o = std::make_shared<ExperimentOptions>();
  CLI::App* cmd = app.add_subcommand("experiment", "The paper's experiments: CSV and PNG plots");
  cmd->add_option("name", o->name, "Experiment")
      ->required()
      ->check(CLI::IsMember({"sqrt-abs", "earth", "brdf"}));
  cmd->add_option("--out", o->out, "Output folder")->capture_default_str();
  cmd->add_option("--shape", o->shape,
                  "Base shape (default: icosahedron for sqrt-abs, tetrahedron for earth; brdf: "
                  "hemisphere only)")
      ->check(CLI::IsMember({"tetrahedron", "octahedron", "icosahedron", "hemisphere"}));
  cmd->add_option("--level", o->level,
                  "Finest level of the expansion (default: 8 for sqrt-abs, 9 for earth and brdf)")
      ->check(CLI::Range(2, 10));
  cmd->add_option("--raster", o->raster, "earth: the raster to expand (any GDAL dataset name)")
      ->capture_default_str();
  cmd->add_flag("--full-resolution", o->full_resolution,
                "earth: expand the raster as it is, not halved as the paper did (5' -> 10')");
  cmd->add_option("--incidence-azimuth", o->incidence_azimuth,
                  "brdf: azimuth of the incoming direction in degrees from x (30: the plane of "
                  "incidence through two base vertices)")
      ->capture_default_str()
      ->check(CLI::Range(-360.0, 360.0));
  cmd->add_flag("--no-reemission", o->no_reemission,
                "brdf: leave out Schlick's re-emission term (1 - G G') / (4 pi v v')");
  cmd->add_flag("--l1-rule", o->l1_rule,
                "earth: threshold |gamma| by the wavelet's l1 norm, supp(psi), instead of section "
                "5's sqrt(supp(psi))");
  cmd->add_flag("--deep-refinement", o->deep_refinement,
                "earth: also run the deep-refinement oracle (section 4.3, Figure 11 middle) with "
                "lifted Butterfly, one level deeper than --level unless --deep-level says; about "
                "a minute at level 10. brdf: the oracle to --level with lifted Butterfly "
                "(Figure 13), when it is among the bases");
  cmd->add_option("--deep-level", o->deep_level, "earth: the oracle's deepest level")
      ->check(CLI::Range(1, 11));
  cmd->add_option("--bases", o->bases,
                  "earth, brdf: the bases to expand with, comma-separated (default: all but lazy)")
      ->delimiter(',')
      ->check(CLI::IsMember({"linear", "lifted-linear", "quadratic", "lifted-quadratic",
                             "butterfly", "lifted-butterfly", "bio-haar", "lifted-bio-haar"}));
  cmd->add_option("--lifting-depth", o->lifting_depth,
                  "earth, brdf: levels the oracle samples below its leaves for the lifted bases "
                  "(0: the paper's procedure)")
      ->check(CLI::Range(0, 6))
      ->capture_default_str();
  cmd->add_option("--lifting", o->lifting,
                  "The lifted vertex bases' integrals I_{j,k} (section 3.5): finest, the paper's "
                  "one-point rule at the finest level coarsened; local, the one-point rule at "
                  "each level (basis.h). Not the deep-refinement oracle's")
      ->check(CLI::IsMember({"finest", "local"}))
      ->capture_default_str();
  cmd->add_option("--samples", o->samples,
                  "Where the expansion to --level starts: error-level, f sampled one level "
                  "below (where the error is measured), analysed, and the finest gammas "
                  "dropped; expansion-level, f sampled at --level, as the paper")
      ->check(CLI::IsMember({"error-level", "expansion-level"}))
      ->capture_default_str();
  cmd->add_option("--threshold-scale", o->threshold_scale,
                  "Multiply every threshold 2^-i (dense curves, pictures, the oracle) by this")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--deep-max-exponent", o->deep_max_exponent,
                  "earth, brdf: the oracle's thresholds are 2^-i for i = 0..this")
      ->check(CLI::Range(0, 17))
      ->capture_default_str();
  cmd->callback([o] {
    prepare_output(*o);
    if (o->name == "sqrt-abs") run_sqrt_abs(*o);
    if (o->name == "earth") run_earth(*o);
    if (o->name == "brdf") run_brdf(*o);
  });
}

}  // namespace spherelet::cli
