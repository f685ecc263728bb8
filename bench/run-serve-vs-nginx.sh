#!/usr/bin/env bash
# spherelet serve against nginx (one worker) serving the same patch bodies as static files, in the
# same run, with wrk on loopback (issue 4's serving targets); then a 10 x 10 degree region's time
# to first and last byte. Usage: bash bench/run-serve-vs-nginx.sh [FOREST]
# (default: the ETOPO5 icosahedron level-10 forest, built into $WORK if missing).
set -euo pipefail
cd "$(dirname "$0")/.."
for p in wrk nginx-light curl; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$p" >/dev/null
done
BIN=${BIN:-build/release/cli/spherelet}
[[ -x $BIN ]] || { cmake --preset release >/dev/null && cmake --build --preset release --target spherelet; }
WORK=${WORK:-/tmp/spherelet-serve-bench}
mkdir -p "$WORK/www/v1/patch"
FOREST=${1:-$WORK/etopo5-icosahedron-10.forest}
[[ -f $FOREST ]] || "$BIN" build --output "$FOREST"
SP=18181 NG=18182

"$BIN" serve --forest "$FOREST" --port $SP --quiet > "$WORK/serve.out" 2>&1 &
serve_pid=$!
trap 'kill $serve_pid ${nginx_pid:-} 2>/dev/null || true' EXIT
for _ in $(seq 60); do grep -q serving "$WORK/serve.out" && break; sleep 1; done

# 1,000 random level-7 patches (a patch level of the default forest), fetched once as bodies.
/usr/bin/python3 - "$WORK/names.txt" <<'PY'
import random, sys
r = random.Random(1)
with open(sys.argv[1], "w") as f:
    for _ in range(1000):
        f.write("%02d-%s\n" % (r.randrange(20), "".join(str(r.randrange(4)) for _ in range(7))))
PY
while read -r n; do curl -sf -o "$WORK/www/v1/patch/$n" "http://127.0.0.1:$SP/v1/patch/$n"; done < "$WORK/names.txt"

cat > "$WORK/nginx.conf" <<CONF
worker_processes 1;
daemon off;
pid $WORK/nginx.pid;
error_log $WORK/nginx-error.log;
events { worker_connections 1024; }
http {
  access_log off;
  default_type application/x-protobuf;
  keepalive_requests 100000;
  server { listen 127.0.0.1:$NG; root $WORK/www; etag on; }
}
CONF
nginx -c "$WORK/nginx.conf" &
nginx_pid=$!
sleep 1
cat > "$WORK/patches.lua" <<LUA
local names = {}
for line in io.lines("$WORK/names.txt") do names[#names+1] = line end
local i = 0
request = function()
  i = i + 1
  return wrk.format("GET", "/v1/patch/" .. names[(i % #names) + 1])
end
LUA

run() {  # port -> "requests/s p99(ms)"
  wrk -t1 -c64 -d8s --latency -s "$WORK/patches.lua" "http://127.0.0.1:$1" > "$WORK/wrk-$1.txt"
  local rps p99
  rps=$(awk '/Requests\/sec/ {print $2}' "$WORK/wrk-$1.txt")
  p99=$(awk '$1 == "99%" {print $2}' "$WORK/wrk-$1.txt")
  echo "$rps $p99"
}
read -r ng_rps ng_p99 < <(run $NG)
read -r sp_rps sp_p99 < <(run $SP)
echo "patch requests (wrk -t1 -c64 -d8s, 1,000 level-7 patches)"
echo "  nginx:     $ng_rps req/s, p99 $ng_p99"
echo "  spherelet: $sp_rps req/s, p99 $sp_p99"
echo "  ratio spherelet/nginx: $(/usr/bin/python3 -c "print(round($sp_rps / $ng_rps, 2))")"
echo "10 x 10 degree region at E = 50 m (time to first byte, to last byte, bytes), 3 runs:"
for _ in 1 2 3; do
  curl -s -o /dev/null -w "  %{time_starttransfer} s  %{time_total} s  %{size_download} B\n" \
    "http://127.0.0.1:$SP/v1/region?bbox=80,20,90,30&max_error=50"
done
echo "spherelet resident memory: $(ps -o rss= -p $serve_pid) kB; forest file: $(stat -c %s "$FOREST") B"
