#include "forest_commands.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "build_progress.h"
#include "spherelet/core/hashing.h"
#include "spherelet/ingest/raster.h"
#include "spherelet/ingest/raster_layers.h"
#include "spherelet/ingest/regional_source.h"
#include "spherelet/service/forest_service.h"
#include "spherelet/store/forest_builder.h"
#include "spherelet/store/forest_part.h"

namespace spherelet::cli {
namespace {

constexpr const char* kEtopo5 = "NETCDF:\"/usr/share/ferret-vis/data/etopo5.cdf\":ROSE";

struct BuildCommand {
  std::string input = kEtopo5;
  std::vector<std::string> overlays;  // --overlay: finer regional rasters drawn over the input
  std::string output;
  std::string shape = "icosahedron", basis = "lifted-butterfly", lifting = "local-refined";
  int level = 10, band = 3;
  double quantum = 1;
  // Refinement below the base level (source_refinement.h): as typed, checked by depth_options.
  std::string tolerance, max_level;
  int deep_band = 3;
  std::string body;  // --body: for a raster whose file gives no CRS
  std::string part;  // --part K/N: one share of a split build (forest_part.h)
  bool timings = false;
};

// The body the forest lies on: the raster's CRS's (body.h); --body only for a raster without a
// CRS (ETOPO's netCDF files carry none: then the earth), and refused when it contradicts the CRS.
ingest::Body forest_body(const ingest::Raster& raster, const std::string& flag) {
  std::optional<ingest::Body> named;
  if (!flag.empty()) {
    named = ingest::known_body(flag);
    if (!named) {
      throw UsageError("--body must be one of " + ingest::known_body_names() + ", not '" + flag +
                       "'");
    }
  }
  if (!raster.body) return named.value_or(ingest::Body{});
  if (named && named->name != raster.body->name) {
    throw UsageError("--body " + flag + " contradicts the raster's CRS, which is on " +
                     raster.body->name + " (--body is for rasters without a CRS)");
  }
  return *raster.body;
}

// The max level when only a tolerance is given: level 20's triangles are about 7 m across on the
// icosahedron, finer than any raster spherelet reads needs (ETOPO5 at T = 20 m goes to 17).
constexpr int kDefaultMaxLevel = 20;

// --tolerance T and --max-level M into the build's options, refusing what cannot be built: T not
// a number, negative, infinite or below the quantum; M not an integer, at or below the base
// level, or beyond 29; M without T.
void depth_options(const BuildCommand& o, BuildOptions& b) {
  if (o.tolerance.empty()) {
    if (!o.max_level.empty()) throw UsageError("--max-level needs --tolerance");
    return;
  }
  char* end = nullptr;
  const double t = std::strtod(o.tolerance.c_str(), &end);
  if (end == o.tolerance.c_str() || *end != '\0' || !std::isfinite(t) || t < 0)
    throw UsageError("--tolerance must be a number of the raster's units, not '" + o.tolerance +
                     "'");
  if (t < o.quantum) {
    char q[32];
    std::snprintf(q, sizeof q, "%g", o.quantum);
    throw UsageError("--tolerance " + o.tolerance + " is below the quantum (" + q +
                     "): the forest cannot hold the source closer");
  }
  int m = kDefaultMaxLevel;
  if (!o.max_level.empty()) {
    const long v = std::strtol(o.max_level.c_str(), &end, 10);
    if (end == o.max_level.c_str() || *end != '\0' || v <= o.level || v > TriangleId::kMaxLevel)
      throw UsageError("--max-level must be an integer in " + std::to_string(o.level + 1) + ".." +
                       std::to_string(TriangleId::kMaxLevel) + " (above --level), not '" +
                       o.max_level + "'");
    m = static_cast<int>(v);
  }
  b.tolerance = t;
  b.max_level = m;
  b.deep_band = o.deep_band;
}

// What a build reads: the input beneath (NODATA filled) with the overlays over it (holes kept, so
// that the input shows through them), all on the forest's body; or, when the input covers part of
// the sphere and nothing is drawn over it, that raster alone as a regional forest's source.
struct BuildSource {
  std::unique_ptr<ingest::RasterLayers> layers;
  std::unique_ptr<ingest::RegionalSource> regional;

  const ingest::Raster& input() const { return layers ? layers->base() : regional->raster(); }
  const SourceSamples& samples() const {
    return layers ? static_cast<const SourceSamples&>(*layers) : *regional;
  }
  double at(LatLon p) const { return layers ? layers->at(p) : regional->at(p); }
};

BuildSource read_source(const BuildCommand& o) {
  std::string error;
  // Holes kept, to know where they were should the raster be regional; filled below otherwise.
  auto base = ingest::load_raster(o.input, &error, {.keep_holes = true});
  if (!base) throw std::runtime_error(error);
  base->body = forest_body(*base, o.body);
  const bool global = ingest::RasterSampler(*base).global();
  std::vector<bool> holes;
  if (!global && o.overlays.empty() && base->missing > 0) {
    for (double v : base->values) holes.push_back(std::isnan(v));
  }
  if (!ingest::fill_holes(*base, &error)) throw std::runtime_error(error);
  BuildSource source;
  try {
    if (!global && o.overlays.empty()) {
      source.regional = std::make_unique<ingest::RegionalSource>(std::move(*base), holes);
      return source;
    }
    if (!global) {
      throw std::runtime_error(o.input +
                               " does not cover the whole sphere; --overlay draws "
                               "over a global --input");
    }
    std::vector<ingest::Raster> overlays;
    for (const std::string& path : o.overlays) {
      auto r = ingest::load_raster(path, &error, {.keep_holes = true});
      if (!r) throw std::runtime_error(error);
      overlays.push_back(std::move(*r));
    }
    source.layers = std::make_unique<ingest::RasterLayers>(std::move(*base), std::move(overlays));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());  // the data's fault, not the command line's
  }
  return source;
}

std::string default_output(const BuildCommand& o) {
  return (o.input == kEtopo5 ? std::string("etopo5") : std::string("forest")) + "-" + o.shape +
         "-" + std::to_string(o.level) + ".forest";
}

// The build's options from the command's; the source's own (its description, body, footprint)
// come in with it.
BuildOptions build_options(const BuildCommand& o) {
  BuildOptions b;
  const auto shape = parse_shape(o.shape);
  const auto basis = parse_basis(o.basis);
  if (!shape) throw std::invalid_argument("unknown shape " + o.shape);
  if (!basis) throw std::invalid_argument("unknown basis " + o.basis);
  b.shape = *shape;
  b.basis = *basis;
  b.lifting = *parse_lifting_integrals(o.lifting);
  b.level = o.level;
  b.band = o.band;
  b.quantum = o.quantum;
  depth_options(o, b);
  return b;
}

void take_source(const BuildSource& source, BuildOptions& b) {
  b.source = source.layers ? source.layers->description() : source.regional->description();
  b.body = source.input().body->name;
  b.radius = source.input().body->radius;
  if (source.regional) {
    b.footprint = source.regional->footprint();
    b.holes = source.regional->holes();
  }
}

// A digest of every sample the build measures against (position and value, row by row in
// order): parts and their merge must have read the same raster.
std::string source_digest(const SourceSamples& samples) {
  std::vector<uint64_t> rows(samples.row_count());
  for_each_row(samples, [&](size_t r, std::span<const SourceSample> row, double weight) {
    uint64_t h = mix64(r ^ std::bit_cast<uint64_t>(weight));
    for (const SourceSample& x : row) {
      h = mix64(h ^ std::bit_cast<uint64_t>(x.at.lat));
      h = mix64(h ^ std::bit_cast<uint64_t>(x.at.lon));
      h = mix64(h ^ std::bit_cast<uint64_t>(x.value));
    }
    rows[r] = h;
  });
  uint64_t h = rows.size();
  for (uint64_t x : rows) h = mix64(h ^ x);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// What identifies a split build: the options that shape the forest, the formats and the piece
// level they were built for, the raster's digest, and the source's description for the header
// (so a merge reading the raster from another path still writes the single build's bytes).
nlohmann::json build_identity(const BuildCommand& o, const BuildSource& source) {
  return {
      {"input", o.input},
      {"overlays", o.overlays},
      {"shape", o.shape},
      {"basis", o.basis},
      {"lifting", o.lifting},
      {"level", o.level},
      {"band", o.band},
      {"quantum", o.quantum},
      {"tolerance", o.tolerance},
      {"max_level", o.max_level},
      {"deep_band", o.deep_band},
      {"body", o.body},
      {"format", ForestHeader::kVersion},
      {"part_format", ForestPart::kVersion},
      {"piece_level", SourceRefinementOptions{}.piece_level},
      {"source", source.layers ? source.layers->description() : source.regional->description()},
      {"world", nlohmann::json::array({source.input().body->name, source.input().body->radius})},
      {"raster", source_digest(source.samples())}};
}

// "K/N" of --part into K and N, both positive integers, K <= N (N is checked against the pieces
// once the base level is known).
std::pair<uint32_t, uint32_t> parse_part(const std::string& text) {
  const auto slash = text.find('/');
  // Digits only (strtol alone would take " 1" and "+2"), at most six of them.
  auto number = [&](const std::string& t) -> long {
    if (t.empty() || t.size() > 6 ||
        !std::all_of(t.begin(), t.end(), [](unsigned char c) { return std::isdigit(c) != 0; }))
      return -1;
    const long v = std::strtol(t.c_str(), nullptr, 10);
    return v < 1 ? -1 : v;
  };
  const long k = slash == std::string::npos ? -1 : number(text.substr(0, slash));
  const long n = slash == std::string::npos ? -1 : number(text.substr(slash + 1));
  if (k < 1 || n < 1 || k > n)
    throw UsageError("--part must be K/N with 1 <= K <= N, not '" + text + "'");
  return {static_cast<uint32_t>(k), static_cast<uint32_t>(n)};
}

// The forest built (or merged) written and reported.
void write_built(const BuildCommand& o, const BuildSource& source, const BuildOptions& b,
                 const BuiltForest& built, BuildProgress& stage) {
  stage("writing");
  std::string error;
  if (!write_forest(o.output, built.header, built.patches, &error)) throw std::runtime_error(error);
  const double seconds = stage.elapsed();
  stage.finish();
  const auto store = ForestStore::open(o.output, &error);
  if (!store) throw std::runtime_error(error);
  const ErrorSummary& e = built.header.representation_error;
  std::printf(
      "wrote %s: %s %s level %d, %llu coefficients (%llu non-zero), %zu bytes, %.1f s\n"
      "error against the raster at its %d x %d samples: max %.3g, rms %.3g, relative l1 %.3g "
      "(%s); tolerance %.3g\n",
      o.output.c_str(), o.shape.c_str(), o.basis.c_str(), o.level,
      static_cast<unsigned long long>(built.header.coefficient_count),
      static_cast<unsigned long long>(built.header.nonzero_count), store->file_size(), seconds,
      source.input().width, source.input().height, e.max, e.rms, e.relative_l1,
      built.header.units.c_str(), built.header.tolerance);
  for (const auto& v : source.layers ? source.layers->overlays()
                                     : std::vector<ingest::RasterLayers::OverlayInfo>{}) {
    std::printf("over it: %s, feathered over %d samples, %zu samples win outright\n",
                v.description.c_str(), v.feather, v.winning);
  }
  if (const auto& r = source.regional) {
    const LatLonBox& box = r->footprint();
    std::printf(
        "regional: served within %g,%g,%g,%g (west,south,east,north); beyond it the edge fades "
        "to %.4g over %.3g degrees, never served\n",
        box.west, box.south, box.east, box.north, r->mean(), r->margin());
  }
  if (built.refinement) {
    const SourceRefinementStats& r = *built.refinement;
    std::printf(
        "refined below level %d to %.3g: down to level %d, %zu deep patches, %zu deep "
        "vertices, %d passes; the base alone: tolerance %.3g\n",
        o.level, b.tolerance, built.header.deep_level, store->deep_patch_count(), r.deep_vertices,
        r.passes, built.header.base_tolerance);
  }
}

// --part K/N: the base, then share K of the refinement's pieces, written as a part file.
void run_part(const BuildCommand& o, BuildProgress& stage) {
  const auto [k, n] = parse_part(o.part);
  if (o.tolerance.empty())
    throw UsageError("--part needs --tolerance: only the refinement below --level is split");
  BuildOptions b = build_options(o);
  const uint32_t pieces = piece_count(b);
  if (n > pieces)
    throw UsageError("--part " + o.part + ": a build at level " + std::to_string(o.level) +
                     " splits into at most " + std::to_string(pieces) + " parts (its pieces)");
  BuildCommand named = o;
  if (named.output.empty()) named.output = default_output(o);
  const std::string path = named.output + ".part-" + std::to_string(k) + "-of-" + std::to_string(n);
  stage("reading the raster");
  const BuildSource source = read_source(o);
  take_source(source, b);
  const SphereFunction f = [&source](const Vec3& p) { return source.at(to_lat_lon(p)); };
  ForestPart part;
  part.build = build_identity(named, source).dump();
  part.part = k;
  part.parts = n;
  part.piece_count = pieces;
  part.pieces = build_part(b, f, source.samples(), k, n, std::ref(stage));
  stage("writing");
  std::string error;
  if (!write_part(path, part, &error)) throw std::runtime_error(error);
  const double seconds = stage.elapsed();
  stage.finish();
  size_t faces = 0;
  for (const RefinedPiece& p : part.pieces) faces += p.subdivided.size();
  std::printf("wrote %s: part %u of %u, %zu of the %u pieces, %zu faces subdivided, %.1f s\n",
              path.c_str(), k, n, part.pieces.size(), pieces, faces, seconds);
}

void run_build(BuildCommand o) {
  BuildProgress stage(!o.tolerance.empty(), o.timings);
  if (!o.part.empty()) {
    run_part(o, stage);
    return;
  }
  BuildOptions b = build_options(o);
  if (o.output.empty()) o.output = default_output(o);
  stage("reading the raster");
  const BuildSource source = read_source(o);
  take_source(source, b);
  const SphereFunction f = [&source](const Vec3& p) { return source.at(to_lat_lon(p)); };
  const BuiltForest built = build_forest(b, f, std::ref(stage), &source.samples());
  write_built(o, source, b, built, stage);
}

// The parts read and checked as one build's: every share of N once, all of the same build.
std::vector<ForestPart> read_parts(const std::vector<std::string>& paths) {
  std::vector<ForestPart> parts;
  std::string error;
  for (const std::string& path : paths) {
    auto p = read_part(path, &error);
    if (!p) throw std::runtime_error(error);
    if (!parts.empty() && (p->build != parts[0].build || p->parts != parts[0].parts))
      throw std::runtime_error(path + " is a part of another build than " + paths[0] +
                               " (other options, another raster or another N)");
    parts.push_back(std::move(*p));
  }
  const uint32_t n = parts[0].parts;
  std::map<uint32_t, size_t> given;  // K -> its file (N comes from the files: no table by N)
  for (size_t i = 0; i < parts.size(); ++i) {
    const auto [at, fresh] = given.emplace(parts[i].part, i);
    if (!fresh)
      throw std::runtime_error("part " + std::to_string(parts[i].part) + " of " +
                               std::to_string(n) + " is given twice: " + paths[at->second] +
                               " and " + paths[i]);
  }
  // The first K missing is at most one past the parts given.
  for (uint32_t k = 1; k <= n; ++k) {
    if (!given.count(k))
      throw std::runtime_error("part " + std::to_string(k) + " of " + std::to_string(n) +
                               " is missing");
  }
  return parts;
}

// The forest a part belongs beside: its path without ".part-K-of-N" (the whole path if it has no
// such suffix, which merge then refuses to overwrite: the part itself).
std::string without_part_suffix(const std::string& path) {
  const auto at = path.rfind(".part-");
  return at == std::string::npos ? path : path.substr(0, at);
}

// The recorded identity's field `key`: an integer in lo..hi.
int recorded_int(const nlohmann::json& j, const char* key, int lo, int hi) {
  const auto& v = j.at(key);
  if (!v.is_number_integer() || v.get<int64_t>() < lo || v.get<int64_t>() > hi)
    throw std::runtime_error(std::string("its ") + key + " is not an integer in " +
                             std::to_string(lo) + ".." + std::to_string(hi));
  return static_cast<int>(v.get<int64_t>());
}

// The command a part recorded (read_parts checked that every part recorded the same), with the
// merge's own --input and --output over it; throws std::runtime_error naming the part when the
// record is not one this spherelet wrote.
BuildCommand recorded_command(const std::string& path, const nlohmann::json& j,
                              const std::string& input, const std::string& output) {
  try {
    if (recorded_int(j, "format", 0, INT32_MAX) != static_cast<int>(ForestHeader::kVersion) ||
        recorded_int(j, "piece_level", 0, 64) != SourceRefinementOptions{}.piece_level)
      throw std::runtime_error("it was built by a spherelet of another format or piece level");
    BuildCommand o;
    o.input = input.empty() ? j.at("input").get<std::string>() : input;
    o.overlays = j.at("overlays").get<std::vector<std::string>>();
    o.shape = j.at("shape").get<std::string>();
    o.basis = j.at("basis").get<std::string>();
    o.lifting = j.at("lifting").get<std::string>();
    o.level = recorded_int(j, "level", 1, 11);
    o.band = recorded_int(j, "band", 1, 6);
    const auto& q = j.at("quantum");
    if (!q.is_number() || !(q.get<double>() > 0) || !std::isfinite(q.get<double>()))
      throw std::runtime_error("its quantum is not a positive number");
    o.quantum = q.get<double>();
    o.tolerance = j.at("tolerance").get<std::string>();
    o.max_level = j.at("max_level").get<std::string>();
    o.deep_band = recorded_int(j, "deep_band", 1, 6);
    o.body = j.at("body").get<std::string>();
    o.output = output.empty() ? without_part_suffix(path) : output;
    if (!parse_shape(o.shape) || !parse_basis(o.basis) || !parse_lifting_integrals(o.lifting))
      throw std::runtime_error("its shape, basis or lifting rule is unknown");
    BuildOptions checked;
    depth_options(o, checked);  // the tolerance and max level as build checks them
    return o;
  } catch (const std::exception& e) {  // nlohmann's, UsageError, ours
    throw std::runtime_error(path +
                             " does not record a build this spherelet can repeat: " + e.what());
  }
}

nlohmann::json info_json(const ForestStore& s) {
  const ForestHeader& h = s.header();
  return {{"version", h.version},
          {"digest", s.digest()},
          {"shape", shape_name(h.shape)},
          {"basis", basis_name(h.basis)},
          {"lifting_integrals", lifting_integrals_name(h.lifting)},
          {"level", h.level},
          {"band", h.band},
          {"patch_levels", s.patch_levels()},
          {"quantum", h.quantum},
          {"units", h.units},
          {"source", h.source},
          {"body", h.body},
          {"radius", h.radius},
          {"footprint", h.footprint ? nlohmann::json{{"west", h.footprint->west},
                                                     {"south", h.footprint->south},
                                                     {"east", h.footprint->east},
                                                     {"north", h.footprint->north}}
                                    : nlohmann::json(nullptr)},
          {"hole_samples", h.holes ? h.holes->hole_count() : 0},
          {"value_range", {h.min_value, h.max_value}},
          {"bound_kind", h.bounds_against_source() ? "source" : "representation"},
          {"tolerance", h.tolerance},
          {"base_tolerance", h.base_tolerance},
          {"deep_level", h.has_deep_levels() ? h.deep_level : h.level},
          {"deep_band", h.deep_band},
          {"deep_patches", s.deep_patch_count()},
          {"source_samples", h.source_samples},
          {"representation_error",
           {{"max", h.representation_error.max},
            {"rms", h.representation_error.rms},
            {"relative_l1", h.representation_error.relative_l1}}},
          {"coefficients", h.coefficient_count},
          {"nonzero_coefficients", h.nonzero_count},
          {"min_max_error", h.base_tolerance},
          {"root_lambda", h.root_lambda},
          {"bytes", s.file_size()}};
}

}  // namespace

void add_build_command(CLI::App& app) {
  auto o = std::make_shared<BuildCommand>();
  CLI::App* cmd = app.add_subcommand("build", "Build a forest file from a raster");
  cmd->add_option("--input", o->input, "Any raster GDAL reads, covering the whole sphere")
      ->capture_default_str();
  cmd->add_option("--overlay", o->overlays,
                  "A finer raster drawn over the input where it has data (repeatable; the finest "
                  "wins where they overlap; feathered over one input cell at its edges and "
                  "holes, where the input shows)");
  cmd->add_option("--output", o->output, "Forest file (default: etopo5-SHAPE-LEVEL.forest)");
  cmd->add_option("--shape", o->shape, "Base shape")
      ->check(CLI::IsMember({"tetrahedron", "octahedron", "icosahedron", "hemisphere"}))
      ->capture_default_str();
  cmd->add_option("--basis", o->basis, "Wavelet basis")
      ->check(CLI::IsMember({"linear", "lifted-linear", "quadratic", "lifted-quadratic",
                             "butterfly", "lifted-butterfly"}))
      ->capture_default_str();
  cmd->add_option("--lifting", o->lifting,
                  "Lifted bases' integrals I_{j,k} (section 3.5): local-refined (from a few "
                  "levels below each level, which sparse clients compute from triangle ids; the "
                  "wavelets' integrals vanish to 1 %), local (the one-point rule at each level: "
                  "cheaper, but lifted Quadratic's integrals stay up to 79 %) or finest (the "
                  "paper's, coarsened from level L)")
      ->check(CLI::IsMember({"local-refined", "local", "finest"}))
      ->capture_default_str();
  cmd->add_option("--level", o->level, "Finest level")
      ->check(CLI::Range(1, 11))
      ->capture_default_str();
  cmd->add_option("--band", o->band, "Levels per patch")
      ->check(CLI::Range(1, 6))
      ->capture_default_str();
  cmd->add_option("--body", o->body,
                  "The body a raster without a CRS lies on (" + ingest::known_body_names() +
                      "; default earth); a raster's CRS says it otherwise");
  cmd->add_option("--quantum", o->quantum,
                  "Quantization step of the coefficients, in the "
                  "raster's units")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--tolerance", o->tolerance,
                  "Refine below --level where the forest misses the raster by more than T (its "
                  "units) at a sample, down to --max-level: every sample within T");
  cmd->add_option(
      "--max-level", o->max_level,
      "Deepest level of that refinement (default " + std::to_string(kDefaultMaxLevel) + ")");
  cmd->add_option("--deep-band", o->deep_band, "Levels per deep patch below --level")
      ->check(CLI::Range(1, 6))
      ->capture_default_str();
  cmd->add_option("--part", o->part,
                  "K/N: build share K of N of the refinement below --level (needs --tolerance; "
                  "N up to its pieces, 320 on the icosahedron) into OUTPUT.part-K-of-N, for "
                  "`spherelet merge` to join");
  cmd->add_flag("--timings", o->timings,
                "Print each stage's wall and CPU seconds on stderr at the end");
  cmd->callback([o] { run_build(*o); });
}

void add_merge_command(CLI::App& app) {
  struct Merge {
    std::vector<std::string> parts;
    std::string input, output;
    bool timings = false;
  };
  auto m = std::make_shared<Merge>();
  CLI::App* cmd = app.add_subcommand(
      "merge", "Join the parts of a split build (build --part K/N) into its forest file");
  cmd->add_option("parts", m->parts, "Every part file of the build, in any order")->required();
  cmd->add_option("--input", m->input,
                  "The raster, where it is not at the path the parts were built from (it must "
                  "be the same raster)");
  cmd->add_option("--output", m->output,
                  "Forest file (default: beside the first part, its name without .part-K-of-N)");
  cmd->add_flag("--timings", m->timings,
                "Print each stage's wall and CPU seconds on stderr at the end");
  cmd->callback([m] {
    const std::vector<ForestPart> parts = read_parts(m->parts);
    nlohmann::json identity, world;
    std::string digest, description;
    try {
      identity = nlohmann::json::parse(parts[0].build);
      digest = identity.at("raster").get<std::string>();
      description = identity.at("source").get<std::string>();
      world = identity.at("world");
    } catch (const std::exception& e) {
      throw std::runtime_error(m->parts[0] + " does not record its build: " + e.what());
    }
    BuildCommand o = recorded_command(m->parts[0], identity, m->input, m->output);
    for (const std::string& part : m->parts) {
      std::error_code ec;
      if (part == o.output || std::filesystem::equivalent(part, o.output, ec))
        throw UsageError("the forest would overwrite the part " + part + ": give --output");
    }
    BuildProgress stage(true, m->timings, "merge");
    BuildOptions b = build_options(o);
    if (parts[0].piece_count != piece_count(b))
      throw std::runtime_error(m->parts[0] + " counts " + std::to_string(parts[0].piece_count) +
                               " pieces, where its build has " + std::to_string(piece_count(b)));
    stage("reading the raster");
    const BuildSource source = read_source(o);
    if (source_digest(source.samples()) != digest)
      throw std::runtime_error(o.input + " is not the raster the parts were built from");
    if (world != nlohmann::json::array({source.input().body->name, source.input().body->radius}))
      throw std::runtime_error(o.input + " lies on another body than the parts' raster");
    take_source(source, b);
    b.source = description;  // as the parts read it, whatever path --input gives
    std::vector<RefinedPiece> pieces;
    for (const ForestPart& p : parts) pieces.insert(pieces.end(), p.pieces.begin(), p.pieces.end());
    const SphereFunction f = [&source](const Vec3& p) { return source.at(to_lat_lon(p)); };
    BuiltForest built;
    try {
      built = build_forest(b, f, pieces, std::ref(stage), source.samples());
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());  // the parts' fault, not the command line's
    }
    write_built(o, source, b, built, stage);
  });
}

void add_info_command(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("info", "What a forest file holds, as JSON");
  cmd->add_option("file", *path, "Forest file")->required();
  cmd->callback([path] {
    std::string error;
    const auto store = ForestStore::open(*path, &error);
    if (!store) throw std::runtime_error(error);
    std::printf("%s\n", info_json(*store).dump(2).c_str());
  });
}

void add_query_command(CLI::App& app) {
  struct Query {
    std::string file;
    std::vector<double> bbox{-180, -90, 180, 90};
    double max_error = 0;
    std::optional<double> have;
    bool deep = false;
  };
  auto q = std::make_shared<Query>();
  CLI::App* cmd = app.add_subcommand("query", "The patches of a region, one JSON line each");
  cmd->add_option("file", q->file, "Forest file")->required();
  cmd->add_option("--bbox", q->bbox, "west,south,east,north in degrees")
      ->delimiter(',')
      ->expected(4);
  cmd->add_option("--max-error", q->max_error, "Error bound")
      ->required()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--have", q->have, "Bound the client already holds")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--deep", q->deep, "With the deep patches below the base level (format 4)");
  cmd->callback([q] {
    const LatLonBox box{q->bbox[0], q->bbox[1], q->bbox[2], q->bbox[3]};
    if (const auto why = check_box(box)) throw std::invalid_argument(*why);
    std::string error;
    const auto s = ForestService::open(q->file, &error);
    if (!s) throw std::runtime_error(error);
    for (TriangleId t : s->region(box, q->max_error, q->have, q->deep)) {
      nlohmann::json line{{"name", t.to_string()}};
      if (const auto d = t.level() >= s->header().level ? s->deep_patch(t) : std::nullopt) {
        line.update({{"levels", {t.level() + 1, t.level() + s->header().deep_band}},
                     {"coefficients", d->coefficient_count},
                     {"bytes", d->coefficients.size() + d->mask.size()},
                     {"bound", d->applied_bound},
                     {"deep", true}});
      } else {
        const auto p = s->patch(t);
        line.update({{"levels", {p->first_level, p->last_level}},
                     {"coefficients", p->coefficient_count},
                     {"bytes", p->coefficients.size()},
                     {"bound", p->bound}});
      }
      std::printf("%s\n", line.dump().c_str());
    }
  });
}

}  // namespace spherelet::cli
