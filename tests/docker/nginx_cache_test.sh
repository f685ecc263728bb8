#!/usr/bin/env bash
# nginx (Debian's package) with docker/nginx/nginx.conf, the compose file's own configuration, in
# front of two `spherelet-serve serve` processes (the container image's binary) on loopback (issue 6), on a small forest built here from
# Debian's etopo60. Checks that
#   1. a repeated patch or region request is a cache hit (X-Cache-Status MISS, then HIT) with the
#      replica's own bytes, while /v1/info (no-cache) and errors (no-store) are never stored;
#   2. both replicas give identical ETags, nginx passes them on, and If-None-Match gives a 304;
#   3. killing one replica (SIGKILL) under wrk load loses no client request: wrk reports no socket
#      error and no non-2xx answer, and the log shows requests retried on the other replica.
# Usage: nginx_cache_test.sh SPHERELET SPHERELET_SERVE   (the two binaries; ctest runs it, ~15 s)
set -euo pipefail

BIN=$(realpath "$1")
SERVE=$(realpath "$2")
CONF_DIR=$(realpath "$(dirname "$0")/../../docker/nginx")
for tool in nginx wrk curl; do
  command -v "$tool" > /dev/null || [[ -x /usr/sbin/$tool ]] ||
    { echo "FAIL: $tool is missing (scripts/setup.sh installs it)"; exit 1; }
done
NGINX=$(command -v nginx || echo /usr/sbin/nginx)

WORK=$(mktemp -d /tmp/spherelet-nginx-test-XXXXXX)
chmod 755 "$WORK"  # nginx's workers run as an unprivileged user when the test runs as root
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  wait 2> /dev/null || true
  rm -rf "$WORK"
}
trap cleanup EXIT

fail() {
  echo "FAIL: $*"
  for f in "$WORK"/*.log; do echo "--- $f (last lines)"; tail -n 20 "$f"; done
  exit 1
}
check() {  # check DESCRIPTION ACTUAL EXPECTED
  [[ $2 == "$3" ]] || fail "$1: got '$2', expected '$3'"
  echo "ok: $1"
}

# The forest: etopo60 (1 degree) to icosahedron level 6 with patches of two levels, ~1 s.
FOREST=$WORK/etopo60.forest
"$BIN" build --input 'NETCDF:"/usr/share/ferret-vis/data/etopo60.cdf":ROSE' --output "$FOREST" \
  --level 6 --band 2 --quantum 0.5 > "$WORK/build.log" 2>&1 || fail "spherelet build failed"

# Two replicas on ephemeral loopback ports; each prints its URL once it listens.
start_replica() {  # start_replica NAME -> sets port_NAME, pid_NAME
  "$SERVE" serve --forest "$FOREST" --port 0 --threads 1 --quiet > "$WORK/$1.out" 2> "$WORK/$1.log" &
  local pid=$! url=""
  pids+=("$pid")
  for _ in $(seq 100); do
    url=$(sed -n 's/^spherelet: serving .* at \(http:.*\)$/\1/p' "$WORK/$1.out")
    [[ -n $url ]] && break
    kill -0 "$pid" 2> /dev/null || fail "replica $1 exited at start"
    sleep 0.1
  done
  [[ -n $url ]] || fail "replica $1 did not start listening"
  printf -v "port_$1" '%s' "${url##*:}"
  printf -v "pid_$1" '%s' "$pid"
}
start_replica a
start_replica b
A=127.0.0.1:$port_a B=127.0.0.1:$port_b

# nginx: the repository's nginx.conf, verbatim, beside this test's own replicas.conf (the
# repository's server line, once per replica, with only the address changed) and listen.conf.
mkdir -p "$WORK/nginx"
ln -s "$CONF_DIR/nginx.conf" "$WORK/nginx/nginx.conf"
line=$(grep -E '^server spherelet:8080 ' "$CONF_DIR/replicas.conf") ||
  fail "no 'server spherelet:8080 ...' line in $CONF_DIR/replicas.conf"
{ echo "${line/spherelet:8080/$A}"; echo "${line/spherelet:8080/$B}"; } > "$WORK/nginx/replicas.conf"
NGINX_PORT=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
echo "listen 127.0.0.1:$NGINX_PORT;" > "$WORK/nginx/listen.conf"
nginx_cmd=("$NGINX" -e stderr -p "$WORK/nginx/" -c "$WORK/nginx/nginx.conf")
"${nginx_cmd[@]}" -t > "$WORK/nginx-t.log" 2>&1 || fail "nginx -t rejects the configuration"
"${nginx_cmd[@]}" -g 'daemon off;' > "$WORK/access.log" 2> "$WORK/nginx.log" &
pids+=("$!")
N=http://127.0.0.1:$NGINX_PORT
for _ in $(seq 100); do curl -sf -o /dev/null "$N/healthz" && break; sleep 0.1; done
curl -sf -o /dev/null "$N/healthz" || fail "nginx does not answer"

header() {  # header NAME URL [curl args...]: the value of one response header
  local name=$1 url=$2
  shift 2
  curl -s -o /dev/null -w "%header{$name}" "$@" "$url"
}
status() { curl -s -o /dev/null -w '%{http_code}' "$@"; }

# 1. The cache.
P=/v1/patch/07-01  # a level-2 patch (patch levels 0, 2, 4 of a level-6 forest with band 2)
check "patch, first request" "$(header X-Cache-Status "$N$P")" MISS
check "patch, repeated" "$(header X-Cache-Status "$N$P")" HIT
cmp -s <(curl -s "$N$P") <(curl -s "http://$A$P") || fail "the cached patch differs from the replica's"
echo "ok: the cached patch is the replica's bytes"
R='/v1/region?bbox=-10,30,20,50&max_error=100'
check "region, first request" "$(header X-Cache-Status "$N$R")" MISS
check "region, repeated" "$(header X-Cache-Status "$N$R")" HIT
cmp -s <(curl -s "$N$R") <(curl -s "http://$B$R") || fail "the cached region differs from the replica's"
echo "ok: the cached region stream is the replica's bytes"
curl -s -o /dev/null "$N/v1/info"
check "info (no-cache) is not stored" "$(header X-Cache-Status "$N/v1/info")" MISS
check "an error is a 404" "$(status "$N/v1/patch/07-0")" 404
check "an error (no-store) is not stored" "$(header X-Cache-Status "$N/v1/patch/07-0")" MISS
check "patch with gzip, first request" "$(header X-Cache-Status "$N$P" -H 'Accept-Encoding: gzip')" MISS
check "patch with gzip, repeated" "$(header X-Cache-Status "$N$P" -H 'Accept-Encoding: gzip')" HIT
check "the identity body is still cached beside it (Vary)" "$(header X-Cache-Status "$N$P")" HIT

# 2. ETags.
for path in /v1/info /v1/patch/00 /v1/patch/07-01 /v1/patch/19-3210 "$R"; do
  ea=$(header ETag "http://$A$path")
  eb=$(header ETag "http://$B$path")
  [[ -n $ea ]] || fail "no ETag from replica a for $path"
  check "replicas a and b give one ETag for $path" "$eb" "$ea"
  check "nginx passes on the ETag of $path" "$(header ETag "$N$path")" "$ea"
done
check "If-None-Match through nginx" "$(status -H "If-None-Match: $(header ETag "$N$P")" "$N$P")" 304

# 3. One replica killed under load. Every URL is new (elevations at random points, patches with a
# max_error never asked before), so every request goes through the cache to a replica.
cat > "$WORK/load.lua" <<'LUA'
math.randomseed(7)
local roots, i = 20, 0
request = function()
  i = i + 1
  if i % 2 == 0 then
    return wrk.format("GET", string.format("/v1/elevation?lat=%.6f&lon=%.6f",
                                           math.random() * 180 - 90, math.random() * 360 - 180))
  end
  return wrk.format("GET", string.format("/v1/patch/%02d-%d%d?max_error=%d",
                                         math.random(0, roots - 1), math.random(0, 3),
                                         math.random(0, 3), i))
end
LUA
: > "$WORK/access.log"  # nginx keeps its descriptor; the log restarts here
wrk -t2 -c16 -d5s -s "$WORK/load.lua" "$N" > "$WORK/wrk.log" 2>&1 &
wrk_pid=$!
pids+=("$wrk_pid")
sleep 2
kill -0 "$pid_a" || fail "replica a died before it was killed"
served_a=$(grep -c "upstream=\"$A\"" "$WORK/access.log" || true)
served_b=$(grep -c "upstream=\"$B\"" "$WORK/access.log" || true)
((served_a > 0 && served_b > 0)) || fail "the load did not reach both replicas (a $served_a, b $served_b)"
echo "ok: before the kill both replicas served the load (a $served_a, b $served_b requests)"
kill -KILL "$pid_a"
{ wait "$pid_a"; } 2> /dev/null || true
wait "$wrk_pid" || fail "wrk failed"
cat "$WORK/wrk.log"
requests=$(awk '/requests in/ { print $1 }' "$WORK/wrk.log")
((requests > 100)) || fail "wrk made only ${requests:-0} requests"
! grep -q 'Socket errors' "$WORK/wrk.log" || fail "wrk saw socket errors"
! grep -q 'Non-2xx or 3xx' "$WORK/wrk.log" || fail "wrk saw error answers"
echo "ok: $requests requests under load, none lost, with replica a killed"
retried=$(grep -c "upstream=\"$A, $B\"" "$WORK/access.log" || true)
((retried > 0)) || fail "no request was retried on replica b after replica a went"
echo "ok: $retried requests failed on the killed replica and were answered by the other one"
check "the cache still answers with one replica" "$(status "$N$P")" 200
echo "PASS"
