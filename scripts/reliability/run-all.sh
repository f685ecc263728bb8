#!/usr/bin/env bash
# Every reliability script in turn (about 3 minutes): malformed requests, corrupt forests,
# kill -9 during build, SIGTERM under load, 1,000 keep-alive connections for 30 s, and slow-loris.
# `--ci` (what scripts/test.sh runs) leaves out only slow-loris, whose pass is a latency figure
# (p99 <= 50 ms) that a busy machine misses (docs/reliability.md). The 1,000-connection load is in
# CI since the server accepts every waiting connection at once: 10 of 10 runs passed at load 14-20.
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
