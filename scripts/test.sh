#!/usr/bin/env bash
# Set-up, build (warnings are errors) and every test. Called by .ci/run; the README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset ci
cmake --build --preset ci
ctest --preset ci --parallel "$(nproc)"
