#!/usr/bin/env bash
# Set-up, build and the main job. Until the server exists (issue 4) that is the demo of section
# 3.8: f = sqrt(|s_x|) on the icosahedron, analysed, thresholded and synthesised with each basis.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release
cmake --build --preset release --target spherelet
exec build/release/cli/spherelet demo "$@"
