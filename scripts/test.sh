#!/usr/bin/env bash
# Set-up, build (warnings are errors) and every test. Called by .ci/run; the README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."
# phase NAME: prints the seconds since the last phase (CI has 90 minutes for all of them).
last=$SECONDS
phase() { echo "test.sh: $1: $((SECONDS - last)) s"; last=$SECONDS; }
bash scripts/setup.sh
# The web client's npm packages (its Node tests in ctest use them), only when the lockfile changed.
stamp=web-client/node_modules/.spherelet-lock.sha256
if ! (cd web-client && sha256sum -c --status "../$stamp" 2>/dev/null); then
  (cd web-client && npm ci --no-audit --no-fund && sha256sum package-lock.json >"../$stamp")
fi
phase "set-up and npm packages"
cmake --preset ci
cmake --build --preset ci
phase "ci build"
ctest --preset ci --parallel "$(nproc)"
phase "ctest"

# Load and faults on loopback against the real server (docs/reliability.md): malformed requests,
# corrupt forests, kill -9 during build, SIGTERM drain, 1,000 keep-alive connections, 500
# slow-loris connections (its p99 printed, not asserted; about 3 minutes).
bash scripts/reliability/run-all.sh --ci
phase "reliability scripts"

# The browser globe: unit tests, the vite build, end to end in headless Chromium (build/e2e/).
bash scripts/test-web.sh build/ci/cli/spherelet
phase "web tests"

# The whole C++ suite under AddressSanitizer + UndefinedBehaviorSanitizer (clang; every UBSan
# check fatal, LeakSanitizer on) with a smoke run of each fuzz target, then the server tests under
# ThreadSanitizer (docs/reliability.md, "Sanitizers"). SPHERELET_SANITIZERS=0 skips them, for a
# quicker local run only: CI never sets it.
if [[ ${SPHERELET_SANITIZERS:-1} != 0 ]]; then
  bash scripts/test-sanitizers.sh
  phase "sanitizers"
fi
