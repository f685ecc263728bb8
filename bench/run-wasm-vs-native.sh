#!/usr/bin/env bash
# The web client's synthesis: WebAssembly in Node against the native build of the same C++, in
# one run, on one region stream of the earth forest at icosahedron level 10 (issue 5's target:
# >= 20 M coefficients/s in Node, within 2x of native; docs/benchmarks.md has the figures).
#   bash bench/run-wasm-vs-native.sh [FOREST] [BBOX] [MAX_ERROR]
# FOREST defaults to the served earth ($SPHERELET_DATA/etopo5-icosahedron-10-b2-t50-q16.forest, built by
# `spherelet build` as `spherelet serve` does if missing: about a minute and 2.9 GB); BBOX to 70,20,100,40 (the Himalaya
# and Tibet), MAX_ERROR to 0 (every coefficient there). Needs the ci build (cmake --preset ci).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$root/build/ci"
cmake --build "$build" --target spherelet spherelet-client spherelet_client_wasm >/dev/null
data="${SPHERELET_DATA:-/var/lib/spherelet}"
forest="${1:-$data/etopo5-icosahedron-10-b2-t50-q16.forest}"
if [[ ! -f "$forest" ]]; then
  mkdir -p "$(dirname "$forest")"
  "$build/cli/spherelet" build --output "$forest" --band 2 --tolerance 50 --quantum 16
fi
(cd "$root/web-client" && [[ -d node_modules/protobufjs ]] || npm ci --no-audit --no-fund)
SPHERELET="$build/cli/spherelet" SPHERELET_CLIENT="$build/web-client/wasm/spherelet-client" \
  SPHERELET_CLIENT_WASM="$build/web-client/wasm/spherelet_client.wasm" \
  node "$root/web-client/bench/synthesis-bench.mjs" --forest "$forest" \
  --bbox "${2:-70,20,100,40}" --max-error "${3:-0}" --repeats 51
