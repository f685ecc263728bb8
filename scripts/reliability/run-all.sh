#!/usr/bin/env bash
# Every reliability script in turn (about 2.5 minutes): malformed requests, corrupt forests,
# kill -9 during build, SIGTERM under load, 1,000 keep-alive connections for 30 s, and slow-loris.
# `--ci` leaves out slow-loris, whose pass depends on a latency figure (p99 <= 50 ms), and the
# 1,000-connection load, which on a busy machine once saw most connections stall past wrk's 20 s
# timeout (docs/reliability.md): both are measurements to run here, not CI tests;
# scripts/test.sh runs `run-all.sh --ci`.
# BIN=path/to/spherelet (default build/ci/cli/spherelet).
set -euo pipefail
cd "$(dirname "$0")"
export WORK=${WORK:-$(mktemp -d /tmp/spherelet-reliability-XXXXXX)}
scripts=(malformed.sh corrupt-forest.sh kill9-build.sh drain.sh)
[[ ${1:-} == --ci ]] || scripts+=(load.sh slowloris.sh)
for s in "${scripts[@]}"; do
  echo "== $s"
  bash "$s"
done
rm -rf "$WORK"
