#!/usr/bin/env bash
# SIGTERM under load: in-flight region streams complete, new connections are refused, the server
# exits 0 within its grace (drain.py). Usage: bash scripts/reliability/drain.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
source scripts/reliability/lib.sh
forest=$(small_forest)
lua=$(patches_lua)
start_server "$forest"
trap 'kill -9 $SERVER_PID 2>/dev/null || true' EXIT
rc=0
$PY scripts/reliability/drain.py "$SERVER_PID" "$PORT" "$lua" "$WORK/sigterm.at" || rc=$?
exit_status=0
wait "$SERVER_PID" || exit_status=$?
exited=$($PY -c 'import sys, time; print("%.2f" % (time.time() - float(open(sys.argv[1]).read())))' "$WORK/sigterm.at")
trap - EXIT
if ((rc != 0 || exit_status != 0)); then
  echo "drain: FAIL: streams/refusal check $rc, server exit status $exit_status"
  exit 1
fi
echo "drain: PASS: every in-flight stream completed, server exited 0, seen ${exited} s after SIGTERM"
