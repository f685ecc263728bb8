#!/usr/bin/env bash
# The web client's tests: unit tests (Node's runner), the page built with vite, then end to end in
# headless Chromium against the real `spherelet serve` on an etopo60 forest
# (web-client/tests/e2e/), the OpenAPI description validated (tests/api/), and MapLibre GL JS and
# CesiumJS on its tiles and meshes (web-client/tests/maps/). Called by
# scripts/test.sh after the C++ tests:
#   bash scripts/test-web.sh [SPHERELET_BINARY] [CORE.wasm]
# Screenshots, figures.json (first globe on screen, the zoom's numbers) and the page's console
# go to build/e2e/ (SPHERELET_E2E_OUT to change).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${1:-build/ci/cli/spherelet}")
# Absolute: build-web.sh runs in web-client/, where a relative path would miss the module and em++
# would compile it again.
wasm=$(realpath -m "${2:-build/ci/web-client/wasm/spherelet_client.wasm}")
bash scripts/build-web.sh "$wasm"
cd web-client
node --test tests/unit/
SPHERELET="$bin" SPHERELET_E2E_OUT="${SPHERELET_E2E_OUT:-$PWD/../build/e2e}" \
  timeout 600 node --test tests/e2e/globe.test.mjs
# /v1/openapi.json validated by @apidevtools/swagger-parser (tests/api/).
SPHERELET="$bin" timeout 300 node --test tests/api/openapi.test.mjs
# MapLibre GL JS (npm maplibre-gl) on the server's raster-dem tiles (tests/maps/).
SPHERELET="$bin" SPHERELET_E2E_OUT="${SPHERELET_E2E_OUT:-$PWD/../build/e2e}" \
  timeout 600 node --test tests/maps/maplibre.test.mjs
# CesiumJS (npm cesium) on the server's quantized-mesh terrain (tests/maps/).
SPHERELET="$bin" SPHERELET_E2E_OUT="${SPHERELET_E2E_OUT:-$PWD/../build/e2e}" \
  timeout 600 node --test tests/maps/cesium.test.mjs
