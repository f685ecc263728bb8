#!/usr/bin/env bash
# 1,000 concurrent keep-alive connections for 30 s (wrk, two threads, patches of the small forest)
# against `spherelet serve` on loopback: passes with 0 socket errors and 0 non-2xx answers, and
# prints requests/s and the latency percentiles. A request unanswered after 20 s counts as an
# error (on a machine busy with other work a slow answer is a latency figure, not a failure; the
# timeout stays below the run's length so that a connection never served still counts). The
# server starts with a soft limit of 256 open files, as a systemd service would have 1,024:
# `serve` must raise it itself. Usage: bash scripts/reliability/load.sh
# (SECONDS_=30 CONNECTIONS=1000 to change).
set -euo pipefail
cd "$(dirname "$0")/../.."
source scripts/reliability/lib.sh
DURATION=${SECONDS_:-30} CONNECTIONS=${CONNECTIONS:-1000}
ulimit -n 20000 2> /dev/null || ulimit -n "$(ulimit -Hn)"
forest=$(small_forest)
lua=$(patches_lua)
SERVE_NOFILE=256 start_server "$forest"
trap 'kill $SERVER_PID 2>/dev/null || true' EXIT
wrk -t2 -c"$CONNECTIONS" -d"${DURATION}s" --timeout 20s --latency -s "$lua" \
  "http://127.0.0.1:$PORT" > "$WORK/wrk.txt" &
wrk_pid=$!
# wrk counts no error for a connection that is never answered at all (a request that never
# completes is never timed), so half-way the server itself must show every connection open.
sleep $((DURATION / 2))
open=$($PY - "$PORT" << 'PY'
import sys, urllib.request
text = urllib.request.urlopen("http://127.0.0.1:%s/metrics" % sys.argv[1], timeout=10).read()
for line in text.decode().splitlines():
    if line.startswith("spherelet_http_connections "):
        print(int(float(line.split()[1])))
PY
) || open=0
wait "$wrk_pid"
cat "$WORK/wrk.txt"
stop_server || { echo "load: FAIL: the server did not exit 0 after the load"; exit 1; }
trap - EXIT
if grep -qE "Socket errors|Non-2xx" "$WORK/wrk.txt"; then
  echo "load: FAIL: errors under $CONNECTIONS connections"
  exit 1
fi
if ((open < CONNECTIONS)); then
  echo "load: FAIL: half-way the server had ${open:-no} connections open, not $CONNECTIONS"
  exit 1
fi
p99=$(awk '$1 == "99%" {print $2}' "$WORK/wrk.txt")
rps=$(awk '/Requests\/sec/ {print $2}' "$WORK/wrk.txt")
echo "load: PASS: $CONNECTIONS keep-alive connections for ${DURATION}s ($open open at the server" \
  "half-way), 0 errors, $rps requests/s, p99 $p99"
