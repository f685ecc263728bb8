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

# The core and server tests under AddressSanitizer + UndefinedBehaviorSanitizer (clang; every
# UBSan check fatal, LeakSanitizer on): both were seen to pass with no report (docs/reliability.md,
# "Sanitizers"), so CI runs them on every submission. The two binaries run side by side, each
# test in-process (a fresh process per test would start ASan's runtime ~1,000 times).
start=$SECONDS
cmake --preset asan-ubsan >/dev/null
nice cmake --build --preset asan-ubsan --target spherelet_core_tests spherelet_server_tests
export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
(cd build/asan-ubsan/tests && ./spherelet_core_tests --gtest_brief=1 >../core_tests.log 2>&1) &
core=$!
server_rc=0
(cd build/asan-ubsan/tests/server && ./spherelet_server_tests --gtest_brief=1) || server_rc=$?
core_rc=0
wait "$core" || core_rc=$?
tail -n 40 build/asan-ubsan/core_tests.log
unset ASAN_OPTIONS UBSAN_OPTIONS
echo "test.sh: asan-ubsan core and server tests: $((SECONDS - start)) s (core $core_rc, server $server_rc)"
((core_rc == 0 && server_rc == 0))

# The rest of the suite under ASan + UBSan with a 10 s smoke run of every fuzz target, then the
# server tests under ThreadSanitizer. Not yet part of CI: they have not been seen to pass (the
# builds did not finish under the load of the sessions so far). SPHERELET_SANITIZERS=1 runs them.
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
