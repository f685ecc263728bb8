#!/usr/bin/env bash
# Compiles the client core (client_api.cpp, client_core.cpp and every source of core/) with
# Debian's em++ into one glue-free WebAssembly module (web-client/README.md; em++ needs NODE_PATH, below).
#   bash web-client/wasm/build-wasm.sh [OUT.wasm]   (default: web-client/src/synthesis/spherelet_client.wasm)
# CMake's spherelet_client_wasm target and `npm run build:wasm` both call this, so there is one
# set of flags. The core's sources are every file of core/src, as the spherelet_core target globs
# them: the codec layer holds nothing a browser cannot run (no files, sockets or formats; threads
# fall back to the caller's, parallel.cpp), so no list of chosen files is kept here.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-$root/web-client/src/synthesis/spherelet_client.wasm}"
exports=(sp_alloc sp_free sp_reset sp_apply_patch sp_remove_patch sp_synthesise sp_vertex_count
         sp_positions sp_heights sp_values sp_positions_f64 sp_index_count sp_indices sp_deepest_level
         sp_levels
         sp_elevation sp_stat sp_synthesis_pass sp_error)
sources=("$here/client_api.cpp" "$here/client_core.cpp" "$root"/core/src/*.cpp)
# Up to date: nothing to do (npm's prebuild calls this on every `npm run build`).
if [[ -f "$out" && -z "${SPHERELET_WASM_FORCE:-}" ]] &&
   [[ -z "$(find "$here" "$root/core/src" "$root/core/include" -newer "$out" -type f -print -quit)" ]]; then
  echo "up to date: $out"
  exit 0
fi
export NODE_PATH="${NODE_PATH:-/usr/share/nodejs}"  # em++'s JS optimiser needs acorn from here
mkdir -p "$(dirname "$out")"
tmp="${out%.wasm}.partial.wasm"  # em++ writes a bare module only for a name ending in .wasm
em++ -std=c++20 -O3 -DNDEBUG -include "$here/bit_cast_compat.h" \
  -I"$root/core/include" -I/usr/include/eigen3 \
  -sSTANDALONE_WASM --no-entry -sALLOW_MEMORY_GROWTH=1 -sINITIAL_MEMORY=33554432 \
  -sEXPORTED_FUNCTIONS="$(printf '_%s,' "${exports[@]}" | sed 's/,$//')" \
  "${sources[@]}" -o "$tmp"
mv "$tmp" "$out"
echo "wrote $out"
