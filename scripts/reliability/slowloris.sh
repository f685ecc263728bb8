#!/usr/bin/env bash
# 500 slow-loris connections while ordinary clients are still served (slowloris.py says how and
# what passes). Usage: bash scripts/reliability/slowloris.sh [--ci] [SECONDS] (default 20).
# Without --ci the ordinary clients' p99 is also held to its bar (<= 50 ms); with --ci (what
# run-all.sh --ci, so CI, passes) it is printed as a figure only: a latency, which depends on how
# busy the machine is, is never asserted in CI (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/../.."
source scripts/reliability/lib.sh
bar=--p99-bar
if [[ ${1:-} == --ci ]]; then
  bar=
  shift
fi
seconds=${1:-20}
ulimit -n 20000 2> /dev/null || true
forest=$(small_forest)
patches_lua > /dev/null # writes $WORK/names.txt
start_server "$forest"
trap 'kill $SERVER_PID 2>/dev/null || true' EXIT
rc=0
# Bounded: slowloris.py stops itself at SECONDS + 60; the timeout is the backstop.
timeout --kill-after=10 $((seconds + 90)) $PY scripts/reliability/slowloris.py "$PORT" \
  "$WORK/names.txt" "$WORK" "$seconds" $bar || rc=$?
stop_server || { echo "slowloris: FAIL: the server did not exit 0"; exit 1; }
trap - EXIT
exit $rc
