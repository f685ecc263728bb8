#!/usr/bin/env bash
# What one spherelet server holds, and what the cache of docker/compose.yaml adds (issue 6): one
# `spherelet-serve` on the ETOPO5 level-10 forest, and Debian's nginx with docker/nginx/nginx.conf
# in front of it, measured in the same run with wrk on loopback:
#   1. patches straight from spherelet (1,000 patches of the deepest patch level, keep-alive);
#   2. the same URLs through nginx, every one a cache hit (the peer: nginx serving from its cache);
#   3. through nginx with URLs never asked before (every request a miss, proxied to spherelet);
# then the resident memory of spherelet and of nginx's processes.
# Usage: bash bench/run-cache-scaleout.sh [FOREST] (default: the ETOPO5 level-10 forest in $WORK)
set -euo pipefail
cd "$(dirname "$0")/.."
for p in wrk nginx-light curl; do
  dpkg-query -W -f='${Status}' "$p" 2> /dev/null | grep -q "install ok installed" ||
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$p" > /dev/null
done
BUILD=${BUILD:-build/release}
[[ -x $BUILD/cli/spherelet-serve ]] || { cmake --preset release > /dev/null &&
  cmake --build --preset release --target spherelet spherelet-serve; }
WORK=${WORK:-/tmp/spherelet-cache-bench}
mkdir -p "$WORK/nginx"
chmod 755 "$WORK"
FOREST=${1:-$WORK/etopo5-icosahedron-10.forest}
[[ -f $FOREST ]] || "$BUILD/cli/spherelet" build --output "$FOREST"
DURATION=${DURATION:-8s}
free_port() { /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
SP=$(free_port)

"$BUILD/cli/spherelet-serve" serve --forest "$FOREST" --port "$SP" --quiet > "$WORK/serve.out" 2>&1 &
serve_pid=$!
trap 'kill $serve_pid ${nginx_pid:-} 2> /dev/null || true' EXIT
for _ in $(seq 120); do grep -q serving "$WORK/serve.out" && break; sleep 1; done
ln -sf "$(realpath docker/nginx/nginx.conf)" "$WORK/nginx/nginx.conf"
sed "s/spherelet:8080/127.0.0.1:$SP/" docker/nginx/replicas.conf > "$WORK/nginx/replicas.conf"
NG=$(free_port)
echo "listen 127.0.0.1:$NG;" > "$WORK/nginx/listen.conf"
rm -rf "$WORK/nginx/cache"
nginx -e stderr -p "$WORK/nginx/" -c "$WORK/nginx/nginx.conf" -g 'daemon off;' \
  > /dev/null 2> "$WORK/nginx.log" &
nginx_pid=$!
for _ in $(seq 50); do curl -sf -o /dev/null "http://127.0.0.1:$NG/healthz" && break; sleep 0.1; done

/usr/bin/python3 - "$WORK/names.txt" "http://127.0.0.1:$SP/v1/info" << 'PY'
import json, random, sys, urllib.request
level = json.load(urllib.request.urlopen(sys.argv[2]))["patch_levels"][-1]
r = random.Random(1)
with open(sys.argv[1], "w") as f:
    for _ in range(1000):
        f.write("%02d-%s\n" % (r.randrange(20), "".join(str(r.randrange(4)) for _ in range(level))))
PY
PATCH_LEVEL=$(head -1 "$WORK/names.txt" | cut -d- -f2 | tr -d '\n' | wc -c)
# Warm nginx's cache with every URL of runs 1 and 2.
while read -r n; do curl -sf -o /dev/null "http://127.0.0.1:$NG/v1/patch/$n"; done < "$WORK/names.txt"
cat > "$WORK/patches.lua" << LUA
local names = {}
for line in io.lines("$WORK/names.txt") do names[#names+1] = line end
local i, fresh = 0, os.getenv("FRESH") == "1"
request = function()
  i = i + 1
  local path = "/v1/patch/" .. names[(i % #names) + 1]
  -- A max_error never asked before makes a URL the cache has not seen (the answer is the same).
  if fresh then path = path .. "?max_error=" .. i .. "." .. math.random(1, 1000000) end
  return wrk.format("GET", path)
end
LUA
run() {  # run PORT [FRESH] -> "requests/s p99"
  FRESH=${2:-0} wrk -t1 -c64 -d"$DURATION" --latency -s "$WORK/patches.lua" \
    "http://127.0.0.1:$1" > "$WORK/wrk-$1-${2:-0}.txt"
  grep -q 'Non-2xx\|Socket errors' "$WORK/wrk-$1-${2:-0}.txt" && cat "$WORK/wrk-$1-${2:-0}.txt" >&2
  echo "$(awk '/Requests\/sec/ {print $2}' "$WORK/wrk-$1-${2:-0}.txt")" \
    "$(awk '$1 == "99%" {print $2}' "$WORK/wrk-$1-${2:-0}.txt")"
}
read -r sp_rps sp_p99 < <(run "$SP")
read -r hit_rps hit_p99 < <(run "$NG")
read -r miss_rps miss_p99 < <(run "$NG" 1)
ratio() { /usr/bin/python3 -c "print(round($1 / $2, 2))"; }
rss_nginx=$(ps -o rss= --ppid "$nginx_pid" | awk '{s += $1} END {print s}')
echo "patch requests, wrk -t1 -c64 -d$DURATION, 1,000 level-$PATCH_LEVEL patches of $(basename "$FOREST"):"
echo "  spherelet alone:             $sp_rps req/s, p99 $sp_p99"
echo "  nginx cache, every one a hit: $hit_rps req/s, p99 $hit_p99 ($(ratio "$hit_rps" "$sp_rps")x spherelet)"
echo "  nginx cache, every one a miss: $miss_rps req/s, p99 $miss_p99 ($(ratio "$miss_rps" "$sp_rps")x spherelet)"
echo "resident memory: spherelet $(ps -o rss= -p "$serve_pid") kB;" \
  "nginx master $(ps -o rss= -p "$nginx_pid") kB + workers $rss_nginx kB;" \
  "cache on disk $(du -sk "$WORK/nginx/cache" | cut -f1) kB; forest file $(stat -c %s "$FOREST") B"
