// spherelet-client: the web client's synthesis, native, on what a server sent: the /v1/info JSON
// and a /v1/region body (length-delimited Patch messages). It goes through the same C functions
// as the WebAssembly module (client_api.h), so tests compare the two on the same bytes.
//
//   spherelet-client --info INFO.json --region REGION.bin [--mesh OUT.bin] [--bench N]
//                    [--refresh BATCHES]
//
// Prints one JSON line (vertices, triangles, coefficients, patches, deepest level; with --bench,
// the fastest and median of N syntheses; with --refresh, the CPU time of the globe's refreshes:
// the stream applied again in BATCHES parts, a mesh synthesised after each). --mesh writes the mesh
// as little-endian binary: u32 vertex count n, u32 index count k, f32 positions[3n], f64 values[n],
// u32 indices[k].

#include <google/protobuf/io/coded_stream.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "client_api.h"
#include "spherelet/v1/patch.pb.h"

namespace {

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void reset_from(const nlohmann::json& info) {
  const std::string shape = info.at("shape").get<std::string>();
  const std::string basis = info.at("basis").get<std::string>();
  const std::vector<double> root = info.at("root_lambda").get<std::vector<double>>();
  const std::string lifting = info.value("lifting_integrals", "");
  if (sp_reset(shape.c_str(), basis.c_str(), info.at("level").get<int>(),
               info.at("band").get<int>(), info.at("quantum").get<double>(), root.data(),
               static_cast<uint32_t>(root.size()), lifting.c_str(),
               info.value("deep_band", 0)) != 0) {
    throw std::runtime_error(std::string("info: ") + sp_error());
  }
}

// Every Patch of a length-delimited stream, in order.
std::vector<spherelet::v1::Patch> parse_stream(const std::vector<uint8_t>& bytes) {
  google::protobuf::io::CodedInputStream in(bytes.data(), static_cast<int>(bytes.size()));
  in.SetTotalBytesLimit(INT32_MAX);
  std::vector<spherelet::v1::Patch> out;
  while (in.CurrentPosition() < static_cast<int>(bytes.size())) {
    uint32_t size = 0;
    if (!in.ReadVarint32(&size)) throw std::runtime_error("region: truncated length");
    const auto limit = in.PushLimit(static_cast<int>(size));
    spherelet::v1::Patch& patch = out.emplace_back();
    if (!patch.ParseFromCodedStream(&in) || !in.ConsumedEntireMessage() ||
        in.BytesUntilLimit() != 0) {
      throw std::runtime_error("region: patch " + std::to_string(out.size() - 1) +
                               " does not parse");
    }
    in.PopLimit(limit);
  }
  return out;
}

void apply(const spherelet::v1::Patch& patch) {
  const std::string& c = patch.coefficients();
  const std::string& m = patch.mask();
  if (sp_apply_patch(static_cast<uint32_t>(patch.id() >> 32), static_cast<uint32_t>(patch.id()),
                     patch.first_level(), patch.last_level(), patch.coefficient_count(),
                     patch.quantum(), reinterpret_cast<const uint8_t*>(c.data()),
                     static_cast<uint32_t>(c.size()), reinterpret_cast<const uint8_t*>(m.data()),
                     static_cast<uint32_t>(m.size())) != 0) {
    throw std::runtime_error("region: " + std::string(sp_error()));
  }
}

// Applies every Patch of a length-delimited stream, in order.
size_t apply_stream(const std::vector<uint8_t>& bytes) {
  const std::vector<spherelet::v1::Patch> patches = parse_stream(bytes);
  for (const auto& p : patches) apply(p);
  return patches.size();
}

void write_mesh(const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  const uint32_t n = sp_vertex_count(), k = sp_index_count();
  out.write(reinterpret_cast<const char*>(&n), 4);
  out.write(reinterpret_cast<const char*>(&k), 4);
  out.write(reinterpret_cast<const char*>(sp_positions()), std::streamsize{12} * n);
  out.write(reinterpret_cast<const char*>(sp_values()), std::streamsize{8} * n);
  out.write(reinterpret_cast<const char*>(sp_indices()), std::streamsize{4} * k);
  if (!out) throw std::runtime_error("cannot write " + path);
}

// The process's CPU time: unlike the wall clock, it does not count the time a loaded machine
// keeps the process waiting.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

nlohmann::json bench(int repeats) {
  std::vector<double> seconds;
  int coefficients = 0;
  const double cpu_start = cpu_seconds();
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    coefficients = sp_synthesis_pass();
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  const double cpu = (cpu_seconds() - cpu_start) / repeats;
  std::sort(seconds.begin(), seconds.end());
  return {{"repeats", repeats},
          {"cpu_seconds_per_run", cpu},
          {"synthesised_coefficients", coefficients},
          {"seconds_min", seconds.front()},
          {"seconds_median", seconds[seconds.size() / 2]},
          {"coefficients_per_second", coefficients / seconds[seconds.size() / 2]}};
}

// The globe's refresh as the worker does it: the stream applied in `batches` equal parts (in
// stream order, coarse to fine), the mesh synthesised after each. CPU time in all, and of the
// dearest refresh. Starts from a fresh core (reset_from).
nlohmann::json refresh(const nlohmann::json& info, const std::vector<uint8_t>& bytes, int batches) {
  const std::vector<spherelet::v1::Patch> patches = parse_stream(bytes);
  reset_from(info);
  const double start = cpu_seconds();
  double dearest = 0;
  size_t next = 0;
  for (int b = 1; b <= batches; ++b) {
    const double t0 = cpu_seconds();
    const size_t end = patches.size() * static_cast<size_t>(b) / static_cast<size_t>(batches);
    for (; next < end; ++next) apply(patches[next]);
    if (sp_synthesise() != 0) throw std::runtime_error(sp_error());
    dearest = std::max(dearest, cpu_seconds() - t0);
  }
  return {{"batches", batches},
          {"cpu_seconds", cpu_seconds() - start},
          {"dearest_refresh_cpu_seconds", dearest},
          {"vertices", sp_vertex_count()}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The web client's synthesis, native: info JSON + region stream -> mesh"};
  std::string info_path, region_path, mesh_path;
  int repeats = 0, batches = 0;
  app.add_option("--info", info_path, "the /v1/info JSON")->required();
  app.add_option("--region", region_path, "a /v1/region body")->required();
  app.add_option("--mesh", mesh_path, "write the mesh here (binary, see the source)");
  app.add_option("--bench", repeats, "time this many syntheses")->check(CLI::Range(1, 100000));
  app.add_option("--refresh", batches,
                 "then apply the stream again in this many batches, synthesising after each")
      ->check(CLI::Range(1, 100000));
  CLI11_PARSE(app, argc, argv);
  try {
    const nlohmann::json info = nlohmann::json::parse(read_file(info_path));
    const std::vector<uint8_t> region = read_file(region_path);
    reset_from(info);
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = cpu_seconds();
    const size_t patches = apply_stream(region);
    if (sp_synthesise() != 0) throw std::runtime_error(sp_error());
    const double first =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    nlohmann::json out = {{"patches", patches},
                          {"coefficients", sp_stat(0)},
                          {"vertices", sp_vertex_count()},
                          {"triangles", sp_index_count() / 3},
                          {"deepest_level", sp_deepest_level()},
                          {"bytes_held", sp_stat(4)},
                          {"apply_and_synthesise_seconds", first},
                          {"apply_and_synthesise_cpu_seconds", cpu_seconds() - cpu_start}};
    if (!mesh_path.empty()) write_mesh(mesh_path);
    if (repeats > 0) out["bench"] = bench(repeats);
    if (batches > 0) out["refresh"] = refresh(info, region, batches);
    std::cout << out.dump() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "spherelet-client: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
