#!/usr/bin/env bash
# `spherelet serve` with several forests, as a process (cli/serve.cpp): --forest NAME=FILE twice,
# /v1/forests naming both, each forest's info under its versioned base; the default forest's file
# replaced by rename and SIGHUP (with --watch 0, so the signal alone reloads it) serving the new
# version without a restart and with the old connection's server still answering; a damaged
# replacement refused with the old version kept; and bad --forest flags refused with one line.
# Usage: serve_forests_test.sh SPHERELET   (ctest runs it, a few seconds)
set -euo pipefail

BIN=$(realpath "$1")
WORK=$(mktemp -d /tmp/spherelet-forests-test-XXXXXX)
pid=""
cleanup() {
  [[ -n $pid ]] && kill "$pid" 2> /dev/null || true
  wait 2> /dev/null || true
  rm -rf "$WORK"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  tail -n 20 "$WORK"/serve.err 2> /dev/null || true
  exit 1
}
check() {  # check DESCRIPTION ACTUAL EXPECTED
  [[ $2 == "$3" ]] || fail "$1: got '$2', expected '$3'"
  echo "ok: $1"
}
json() {  # json URL PYTHON-EXPRESSION-OF-d
  curl -sf "$1" | python3 -c "import json,sys; d=json.load(sys.stdin); print($2)"
}

ETOPO60='NETCDF:"/usr/share/ferret-vis/data/etopo60.cdf":ROSE'
"$BIN" build --input "$ETOPO60" --output "$WORK/a.forest" --level 5 --band 2 > /dev/null
"$BIN" build --input "$ETOPO60" --output "$WORK/b.forest" --level 5 --band 2 --quantum 4 > /dev/null
cp "$WORK/a.forest" "$WORK/live.forest"

"$BIN" serve --port 0 --watch 0 --forest "earth=$WORK/live.forest" --forest "coarse=$WORK/b.forest" \
  > "$WORK/serve.out" 2> "$WORK/serve.err" &
pid=$!
url=""
for _ in $(seq 100); do
  url=$(sed -n 's/^spherelet: serving .* at \(http:.*\)$/\1/p' "$WORK/serve.out")
  [[ -n $url ]] && break
  kill -0 "$pid" 2> /dev/null || fail "serve exited at start"
  sleep 0.1
done
[[ -n $url ]] || fail "serve did not start listening"

check "two forests listed" "$(json "$url/v1/forests" "[f['name'] for f in d['forests']]")" \
  "['earth', 'coarse']"
a=$(json "$url/v1/info" "d['forest_version']")
b=$(json "$url/v1/forests/coarse/info" "d['forest_version']")
[[ $a != "$b" ]] || fail "the two forests have one version"
check "coarse's quantum under its versioned base" \
  "$(json "$url/v1/forests/coarse@$b/info" "float(d['quantum'])")" "4.0"
check "versioned routes are immutable" \
  "$(curl -sf -D - -o /dev/null "$url/v1/forests/earth@$a/patch/00" | tr -d '\r' |
     sed -n 's/^[Cc]ache-[Cc]ontrol: //p')" "public, max-age=31536000, immutable"

# Replaced by rename; with --watch 0 nothing happens until SIGHUP.
cp "$WORK/b.forest" "$WORK/next.forest" && mv "$WORK/next.forest" "$WORK/live.forest"
sleep 0.3
check "no reload before the signal" "$(json "$url/v1/info" "d['forest_version']")" "$a"
kill -HUP "$pid"
now=""
for _ in $(seq 100); do
  now=$(json "$url/v1/info" "d['forest_version']")
  [[ $now == "$b" ]] && break
  sleep 0.05
done
check "SIGHUP serves the replaced file" "$now" "$b"
kill -0 "$pid" || fail "serve exited on SIGHUP"
check "the old version is refused by name" \
  "$(curl -s "$url/v1/forests/earth@$a/info" | python3 -c "import json,sys; print(json.load(sys.stdin)['error']['code'])")" \
  "unknown_version"

# A damaged replacement: refused, logged, the version served kept.
head -c 2000 "$WORK/a.forest" > "$WORK/next.forest" && mv "$WORK/next.forest" "$WORK/live.forest"
kill -HUP "$pid"
sleep 0.5
check "a damaged file keeps the version served" "$(json "$url/v1/info" "d['forest_version']")" "$b"
grep -q "reload: earth: kept $b" "$WORK/serve.err" || fail "the refused reload is not logged"
echo "ok: the refused reload is logged"
kill "$pid"
wait "$pid" || true
pid=""

# Bad flags: one line on stderr, a non-zero exit, no server.
for flags in "--forest $WORK/a.forest --forest $WORK/b.forest" "--forest bad@name=$WORK/a.forest" \
             "--forest x=$WORK/a.forest --forest x=$WORK/b.forest" "--forest x=$WORK/missing.forest"; do
  # shellcheck disable=SC2086
  if timeout 20 "$BIN" serve --port 0 $flags > "$WORK/bad.out" 2> "$WORK/bad.err"; then
    fail "serve $flags started"
  fi
  grep -q "serving" "$WORK/bad.out" && fail "serve $flags served"
  [[ -s $WORK/bad.err ]] || fail "serve $flags said nothing"
  echo "ok: refused: $flags: $(head -n 1 "$WORK/bad.err")"
done
