#!/usr/bin/env bash
# 500 slow-loris connections while ordinary clients still get p99 <= 50 ms (slowloris.py says
# how). Usage: bash scripts/reliability/slowloris.sh [SECONDS] (default 20).
set -euo pipefail
cd "$(dirname "$0")/../.."
source scripts/reliability/lib.sh
ulimit -n 20000 2> /dev/null || true
forest=$(small_forest)
lua=$(patches_lua)
start_server "$forest"
trap 'kill $SERVER_PID 2>/dev/null || true' EXIT
rc=0
$PY scripts/reliability/slowloris.py "$PORT" "$lua" "${1:-20}" || rc=$?
stop_server || { echo "slowloris: FAIL: the server did not exit 0"; exit 1; }
trap - EXIT
exit $rc
