#!/usr/bin/env bash
# The malformed-request battery (malformed.py) against `spherelet serve --web` on loopback, then
# a clean SIGTERM. Usage: bash scripts/reliability/malformed.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
source scripts/reliability/lib.sh
forest=$(small_forest)
mkdir -p "$WORK/site/web/js"
echo '<!doctype html><p>spherelet</p>' > "$WORK/site/web/index.html"
echo 'console.log(1);' > "$WORK/site/web/js/app.js"
secret="SECRET-$RANDOM-$RANDOM"
echo "$secret" > "$WORK/site/secret.txt"
ln -sfn ../secret.txt "$WORK/site/web/link.txt"
ln -sfn .. "$WORK/site/web/up"
start_server "$forest" --web "$WORK/site/web"
trap 'kill $SERVER_PID 2>/dev/null || true' EXIT
rc=0
$PY scripts/reliability/malformed.py "$PORT" "$secret" || rc=$?
stop_server || { echo "malformed: FAIL: the server did not exit 0"; exit 1; }
trap - EXIT
exit $rc
