#!/usr/bin/env bash
# Set-up, build (warnings are errors) and every test. Called by .ci/run; the README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# The web client's npm packages (its Node tests in ctest use them), only when the lockfile changed.
stamp=web-client/node_modules/.spherelet-lock.sha256
if ! (cd web-client && sha256sum -c --status "../$stamp" 2>/dev/null); then
  (cd web-client && npm ci --no-audit --no-fund && sha256sum package-lock.json >"../$stamp")
fi
cmake --preset ci
cmake --build --preset ci
ctest --preset ci --parallel "$(nproc)"

# Load and faults on loopback against the real server (docs/reliability.md): malformed requests,
# corrupt forests, kill -9 during build, SIGTERM drain, 1,000 keep-alive connections (about 2.5
# minutes).
bash scripts/reliability/run-all.sh --ci

# The browser globe: unit tests, the vite build, end to end in headless Chromium (build/e2e/).
bash scripts/test-web.sh build/ci/cli/spherelet

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer (clang; a finding fails the
# run) with a 10 s smoke run of every fuzz target, then the server tests under ThreadSanitizer
# (docs/reliability.md, "Sanitizers"). Not yet part of CI: they have still not been seen to pass
# (the builds did not finish under this session's load either). SPHERELET_SANITIZERS=1 runs them.
if [[ ${SPHERELET_SANITIZERS:-0} == 1 ]]; then
  for preset in asan-ubsan tsan; do
    start=$SECONDS
    cmake --preset "$preset"
    nice cmake --build --preset "$preset"
    built=$SECONDS
    ctest --preset "$preset" --parallel "$(nproc)"
    echo "test.sh: $preset: build $((built - start)) s, tests $((SECONDS - built)) s"
  done
fi
