#!/usr/bin/env bash
# 1,000 concurrent keep-alive connections for 30 s (wrk, two threads, patches of the small forest;
# a request unanswered after 30 s counts as an error: on a machine that is busy with other work,
# a slow answer is a latency figure, not a failure)
# against `spherelet serve` on loopback: passes with 0 socket errors and 0 non-2xx answers, and
# prints requests/s and the latency percentiles. Usage: bash scripts/reliability/load.sh
# (SECONDS_=30 CONNECTIONS=1000 to change).
set -euo pipefail
cd "$(dirname "$0")/../.."
source scripts/reliability/lib.sh
DURATION=${SECONDS_:-30} CONNECTIONS=${CONNECTIONS:-1000}
ulimit -n 20000 2> /dev/null || ulimit -n "$(ulimit -Hn)"
forest=$(small_forest)
lua=$(patches_lua)
start_server "$forest"
trap 'kill $SERVER_PID 2>/dev/null || true' EXIT
wrk -t2 -c"$CONNECTIONS" -d"${DURATION}s" --timeout 30s --latency -s "$lua" \
  "http://127.0.0.1:$PORT" > "$WORK/wrk.txt"
cat "$WORK/wrk.txt"
stop_server || { echo "load: FAIL: the server did not exit 0 after the load"; exit 1; }
trap - EXIT
if grep -qE "Socket errors|Non-2xx" "$WORK/wrk.txt"; then
  echo "load: FAIL: errors under $CONNECTIONS connections"
  exit 1
fi
p99=$(awk '$1 == "99%" {print $2}' "$WORK/wrk.txt")
rps=$(awk '/Requests\/sec/ {print $2}' "$WORK/wrk.txt")
echo "load: PASS: $CONNECTIONS keep-alive connections for ${DURATION}s, 0 errors, $rps requests/s, p99 $p99"
