#!/usr/bin/env bash
# Every reliability script in turn (about 2.5 minutes): malformed requests, corrupt forests,
# kill -9 during build, SIGTERM under load, 1,000 keep-alive connections for 30 s, and slow-loris.
# `--ci` leaves out slow-loris, whose pass depends on a latency figure (p99 <= 50 ms) and so is
# a measurement to run here, not a CI test; scripts/test.sh runs `run-all.sh --ci`.
# BIN=path/to/spherelet (default build/ci/cli/spherelet).
set -euo pipefail
cd "$(dirname "$0")"
export WORK=${WORK:-$(mktemp -d /tmp/spherelet-reliability-XXXXXX)}
scripts=(malformed.sh corrupt-forest.sh kill9-build.sh drain.sh load.sh)
[[ ${1:-} == --ci ]] || scripts+=(slowloris.sh)
for s in "${scripts[@]}"; do
  echo "== $s"
  bash "$s"
done
rm -rf "$WORK"
