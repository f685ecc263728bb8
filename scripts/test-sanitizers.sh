#!/usr/bin/env bash
# The whole C++ suite under AddressSanitizer + UndefinedBehaviorSanitizer (clang; every UBSan check
# fatal, LeakSanitizer on), with a 10 s smoke run of each fuzz target, then the server tests under
# ThreadSanitizer (docs/reliability.md, "Sanitizers"). Called by scripts/test.sh after the ci
# build's tests; prints each step's seconds. Usage: bash scripts/test-sanitizers.sh
#
# Each GoogleTest binary runs its tests in one process (ctest would start one process, and the
# sanitizer's runtime and the test's set-up, per test: about 1,100 of them), two binaries at a
# time; the tests that are not GoogleTest (the fuzz smoke runs, the nginx test of the CLI's
# binaries) run through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# tests/tsan.supp: one proven false positive inside GDAL (the server tests read etopo60 with it).
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp

# The one test left to the plain build (scripts/test.sh runs it there): the served configuration on
# etopo20 is the etopo60 promise tests' code on 9 times the samples, and the plain build's slowest
# test (42 s); the client binary took 470 s under the sanitizers with it, and CI's 90 minutes were
# nearly used.
declare -A skip=([spherelet_client_tests]='SourcePromise.Etopo20AtTheServedConfiguration*')

# run_binaries LOGDIR BINARY...: each binary in its own folder (where ctest would run it), two at a
# time, the longest first; each log's tail is shown on failure. Fails if any binary fails.
run_binaries() {
  local logs=$PWD/$1 rc=0 pids=() names=() i
  shift
  mkdir -p "$logs"
  for bin in "$@"; do
    while (($(jobs -rp | wc -l) >= 2)); do wait -n || true; done
    (cd "$(dirname "$bin")" && /usr/bin/time -o "$logs/$(basename "$bin").time" \
      -f "%e s wall, CPU %U s user %S s system" "./$(basename "$bin")" --gtest_brief=1 \
      ${skip[$(basename "$bin")]:+"--gtest_filter=-${skip[$(basename "$bin")]}"} \
      > "$logs/$(basename "$bin").log" 2>&1) &
    pids+=($!)
    names+=("$bin")
  done
  for i in "${!pids[@]}"; do
    if wait "${pids[$i]}"; then
      echo "test-sanitizers: ${names[$i]}: $(grep -h '^\[  PASSED  \]' "$logs/$(basename "${names[$i]}").log")" \
        "$(cat "$logs/$(basename "${names[$i]}").time")"
    else
      echo "test-sanitizers: FAIL: ${names[$i]}:"
      tail -n 60 "$logs/$(basename "${names[$i]}").log"
      rc=1
    fi
  done
  return $rc
}

start=$SECONDS
cmake --preset asan-ubsan > /dev/null
nice /usr/bin/time -f "test-sanitizers: asan-ubsan build CPU %U s user %S s system" \
  cmake --build --preset asan-ubsan
built=$SECONDS
b=build/asan-ubsan/tests
# Longest first, as measured on 2026-12-21 (seconds under the sanitizers: service 478, core 360,
# store 341, client 201, server 45, experiment 27, ingest 1).
run_binaries build/asan-ubsan/logs $b/spherelet_service_tests $b/spherelet_core_tests \
  $b/spherelet_store_tests $b/spherelet_client_tests $b/server/spherelet_server_tests \
  $b/spherelet_experiment_tests $b/spherelet_ingest_tests
/usr/bin/time -f "test-sanitizers: fuzz smoke runs and the nginx test: CPU %U s user %S s system" \
  ctest --preset asan-ubsan --parallel 2 -R '^(fuzz|docker)\.'
echo "test-sanitizers: asan-ubsan: build $((built - start)) s, tests $((SECONDS - built)) s"

start=$SECONDS
cmake --preset tsan > /dev/null
nice /usr/bin/time -f "test-sanitizers: tsan build CPU %U s user %S s system" cmake --build --preset tsan
built=$SECONDS
run_binaries build/tsan/logs build/tsan/tests/server/spherelet_server_tests
echo "test-sanitizers: tsan: build $((built - start)) s, tests $((SECONDS - built)) s"
