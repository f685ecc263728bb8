#pragma once

// The C functions over ClientCore that the WebAssembly module exports (web-client/src/synthesis/
// core.js calls them) and that the native tool calls too, so both targets run the same code.
// One core per module instance. Functions that can fail return 0 on success and -1 on failure,
// with the reason in sp_error(). 64-bit triangle ids travel as two 32-bit halves (high, low), so
// that no JavaScript BigInt crosses the boundary.

#include <cstdint>

extern "C" {

// Scratch memory in the module for bytes and strings handed in. sp_alloc returns 0 on failure.
uint8_t* sp_alloc(uint32_t bytes);
void sp_free(uint8_t* p);

// Drops everything held and starts from /v1/info's fields: shape and basis by their names
// (NUL-terminated), finest level, band, quantum, one root lambda per base vertex, and the lifting
// rule by name ("finest", "local", "local-refined"; empty or null: "finest", what forests without
// the field use), and the levels per deep patch (Info.deep_band; 0 without deep levels).
int sp_reset(const char* shape, const char* basis, int level, int band, double quantum,
             const double* root_lambda, uint32_t root_count, const char* lifting, int deep_band);

// One Patch message's fields (mask: a deep patch's, empty otherwise); changes nothing on failure.
int sp_apply_patch(uint32_t id_high, uint32_t id_low, int first_level, int last_level,
                   uint32_t coefficient_count, double quantum, const uint8_t* coefficients,
                   uint32_t byte_count, const uint8_t* mask, uint32_t mask_bytes);
// How many patches were dropped (the patch and those inside it), or -1 with no core.
int sp_remove_patch(uint32_t id_high, uint32_t id_low);

// Synthesises what is held; the views below stay valid until the next call that changes the core.
int sp_synthesise(void);
uint32_t sp_vertex_count(void);
const float* sp_positions(void);  // 3 per vertex
const float* sp_heights(void);
const double* sp_values(void);         // the heights unrounded
const double* sp_positions_f64(void);  // the unit vectors unrounded, 3 per vertex
uint32_t sp_index_count(void);
const uint32_t* sp_indices(void);
int sp_deepest_level(void);
// Per vertex, the level it is new at (0 for the base shape's vertices): what a view's deepest
// visible level is read from.
const uint8_t* sp_levels(void);

// The held surface at (lat, lon) in degrees, or NaN.
double sp_elevation(double lat, double lon);

// 0 coefficients, 1 patches, 2 vertices, 3 triangles, 4 bytes held; -1 for another key.
double sp_stat(int key);

// One synthesis of what is held, the transform alone (no mesh), for benchmarks that time it from
// outside: returns the number of coefficients synthesised, or -1 with no core.
int sp_synthesis_pass(void);

// The reason of the last failure (NUL-terminated, in the module's memory).
const char* sp_error(void);
}
