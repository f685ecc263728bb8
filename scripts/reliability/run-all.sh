#!/usr/bin/env bash
# Every reliability script in turn (about 3 minutes): malformed requests, corrupt forests,
# kill -9 during build, SIGTERM under load, 1,000 keep-alive connections for 30 s, and slow-loris.
# `--ci` (what scripts/test.sh runs) runs slow-loris with --ci too: its p99 bar (<= 50 ms) is a
# latency, which a busy machine misses, so CI prints it as a figure and asserts the rest (every
# connection held, every answer right, still serving; docs/reliability.md).
# BIN=path/to/spherelet (default build/ci/cli/spherelet).
set -euo pipefail
cd "$(dirname "$0")"
export WORK=${WORK:-$(mktemp -d /tmp/spherelet-reliability-XXXXXX)}
ci=()
[[ ${1:-} == --ci ]] && ci=(--ci)
for s in malformed.sh corrupt-forest.sh kill9-build.sh drain.sh load.sh slowloris.sh; do
  echo "== $s"
  if [[ $s == slowloris.sh ]]; then bash "$s" "${ci[@]}"; else bash "$s"; fi
done
rm -rf "$WORK"
