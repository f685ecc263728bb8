#include "client_api.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "client_core.h"

namespace {

using spherelet::client::ClientCore;
using spherelet::client::ClientInfo;

std::unique_ptr<ClientCore> core;
std::string error_text;
std::vector<double> bench_scratch;

int fail(std::string message) {
  error_text = std::move(message);
  return -1;
}

spherelet::TriangleId id_of(uint32_t high, uint32_t low) {
  return spherelet::TriangleId::from_raw(uint64_t{high} << 32 | low);
}

}  // namespace

extern "C" {

uint8_t* sp_alloc(uint32_t bytes) {
  return static_cast<uint8_t*>(std::malloc(bytes == 0 ? 1 : bytes));
}

void sp_free(uint8_t* p) {
  std::free(p);
}

int sp_reset(const char* shape, const char* basis, int level, int band, double quantum,
             const double* root_lambda, uint32_t root_count, const char* lifting, int deep_band) {
  core.reset();
  const auto s = spherelet::parse_shape(shape ? shape : "");
  if (!s) return fail(std::string("unknown shape '") + (shape ? shape : "") + "'");
  const auto b = spherelet::parse_basis(basis ? basis : "");
  if (!b) return fail(std::string("unknown basis '") + (basis ? basis : "") + "'");
  const std::string rule = lifting && *lifting ? lifting : "finest";
  const auto r = spherelet::parse_lifting_integrals(rule);
  if (!r) return fail("unknown lifting rule '" + rule + "'");
  ClientInfo info;
  info.lifting = *r;
  info.shape = *s;
  info.basis = *b;
  info.level = level;
  info.band = band;
  info.deep_band = deep_band;
  info.quantum = quantum;
  if (root_count > 0 && root_lambda == nullptr) return fail("root_lambda missing");
  info.root_lambda.assign(root_lambda, root_lambda + root_count);
  if (const auto why = spherelet::client::check_info(info)) return fail(*why);
  core = std::make_unique<ClientCore>(std::move(info));
  return 0;
}

int sp_apply_patch(uint32_t id_high, uint32_t id_low, int first_level, int last_level,
                   uint32_t coefficient_count, double quantum, const uint8_t* coefficients,
                   uint32_t byte_count, const uint8_t* mask, uint32_t mask_bytes) {
  if (!core) return fail("no forest: call reset with /v1/info first");
  if (byte_count > 0 && coefficients == nullptr) return fail("coefficient bytes missing");
  if (mask_bytes > 0 && mask == nullptr) return fail("mask bytes missing");
  spherelet::client::PatchInput p;
  p.id = id_of(id_high, id_low);
  p.first_level = first_level;
  p.last_level = last_level;
  p.coefficient_count = coefficient_count;
  p.quantum = quantum;
  p.coefficients = {coefficients, byte_count};
  p.mask = {mask, mask_bytes};
  std::string why;
  if (!core->apply_patch(p, &why)) return fail(why);
  return 0;
}

int sp_remove_patch(uint32_t id_high, uint32_t id_low) {
  if (!core) return fail("no forest: call reset with /v1/info first");
  return static_cast<int>(core->remove_patch(id_of(id_high, id_low)));
}

int sp_synthesise(void) {
  if (!core) return fail("no forest: call reset with /v1/info first");
  core->synthesise();
  return 0;
}

uint32_t sp_vertex_count(void) {
  return core ? static_cast<uint32_t>(core->synthesise().heights.size()) : 0;
}
const float* sp_positions(void) {
  return core ? core->synthesise().positions.data() : nullptr;
}
const float* sp_heights(void) {
  return core ? core->synthesise().heights.data() : nullptr;
}
const double* sp_values(void) {
  return core ? core->synthesise().values.data() : nullptr;
}
const double* sp_positions_f64(void) {
  return core ? core->synthesise().points.data() : nullptr;
}
uint32_t sp_index_count(void) {
  return core ? static_cast<uint32_t>(core->synthesise().indices.size()) : 0;
}
const uint32_t* sp_indices(void) {
  return core ? core->synthesise().indices.data() : nullptr;
}
const uint8_t* sp_levels(void) {
  return core ? core->synthesise().levels.data() : nullptr;
}

int sp_deepest_level(void) {
  return core ? core->synthesise().deepest_level : -1;
}

double sp_elevation(double lat, double lon) {
  if (!core) return std::numeric_limits<double>::quiet_NaN();
  return core->elevation({lat, lon});
}

double sp_stat(int key) {
  if (!core) return key >= 0 && key <= 4 ? 0 : -1;
  const spherelet::client::Stats s = core->stats();
  switch (key) {
    case 0:
      return static_cast<double>(s.coefficients);
    case 1:
      return static_cast<double>(s.patches);
    case 2:
      return static_cast<double>(s.vertices);
    case 3:
      return static_cast<double>(s.triangles);
    case 4:
      return static_cast<double>(s.bytes_held);
    default:
      return -1;
  }
}

int sp_synthesis_pass(void) {
  if (!core) return fail("no forest: call reset with /v1/info first");
  return static_cast<int>(core->synthesise_values(bench_scratch));
}

const char* sp_error(void) {
  return error_text.c_str();
}
}
