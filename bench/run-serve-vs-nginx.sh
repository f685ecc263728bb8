#!/usr/bin/env bash
# spherelet serve against nginx (one worker) serving the same bodies as static files, in the same
# run, on loopback (issue 4's serving targets): patch requests with wrk; a 10 x 10 degree region's
# time to first and last byte (spherelet streaming it, nginx sending the same bytes as a file);
# the server's start-up time and resident memory against the forest file's size.
# Usage: bash bench/run-serve-vs-nginx.sh [FOREST]
# (default: the ETOPO5 icosahedron level-10 forest, built into $WORK if missing). BIN=... picks
# the spherelet binary (default build/release/cli/spherelet). PIN=1 runs each server on core 0
# (spherelet with one I/O thread, nginx with its one worker) and wrk on core 1, so that the load
# generator and the server do not take turns on the same cores (the p99 question of issue 4).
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
SP=${SP:-18181} NG=${NG:-18182}  # ports on loopback
PIN=${PIN:-0}
server_cpu=() wrk_cpu=() threads=()
if [[ $PIN == 1 ]]; then server_cpu=(taskset -c 0) wrk_cpu=(taskset -c 1) threads=(--threads 1); fi

start=$(date +%s.%N)
"${server_cpu[@]}" "$BIN" serve --forest "$FOREST" --port $SP --quiet "${threads[@]}" > "$WORK/serve.out" 2>&1 &
serve_pid=$!
trap 'kill $serve_pid ${nginx_pid:-} 2>/dev/null || true' EXIT
for _ in $(seq 600); do grep -q serving "$WORK/serve.out" && break; sleep 0.1; done
started=$(date +%s.%N)
rss_start=$(ps -o rss= -p $serve_pid)

# 1,000 random patches of the deepest patch level (/v1/info), fetched once as bodies.
/usr/bin/python3 - "$WORK/names.txt" "http://127.0.0.1:$SP/v1/info" <<'PY'
import json, random, sys, urllib.request
level = json.load(urllib.request.urlopen(sys.argv[2]))["patch_levels"][-1]
r = random.Random(1)
with open(sys.argv[1], "w") as f:
    for _ in range(1000):
        f.write("%02d-%s\n" % (r.randrange(20), "".join(str(r.randrange(4)) for _ in range(level))))
PY
PATCH_LEVEL=$(head -1 "$WORK/names.txt" | cut -d- -f2 | tr -d '\n' | wc -c)
while read -r n; do curl -sf -o "$WORK/www/v1/patch/$n" "http://127.0.0.1:$SP/v1/patch/$n"; done < "$WORK/names.txt"
REGION="/v1/region?bbox=80,20,90,30&max_error=50"
curl -sf -o "$WORK/www/region.bin" "http://127.0.0.1:$SP$REGION"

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
"${server_cpu[@]}" nginx -c "$WORK/nginx.conf" &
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

# CPU time (user + system, clock ticks) a process has used: on a loaded machine, CPU per request
# says more about the server than requests per second, which are the machine's.
ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }
run() {  # port pid script -> "requests/s p99(ms) cpu-us/request mean(ms)"; wrk's output is kept
  local before after rps p99 n mean out  # in $WORK/wrk-PORT-SCRIPT.txt (one file per run)
  out="$WORK/wrk-$1-$(basename "$3" .lua).txt"
  before=$(ticks "$2")
  "${wrk_cpu[@]}" wrk -t1 -c64 -d8s --latency -s "$3" "http://127.0.0.1:$1" > "$out"
  after=$(ticks "$2")
  rps=$(awk '/Requests\/sec/ {print $2}' "$out")
  p99=$(awk '$1 == "99%" {print $2}' "$out")
  mean=$(awk '$1 == "Latency" {print $2; exit}' "$out")
  n=$(awk '/requests in/ {print $1}' "$out")
  echo "$rps $p99 $(/usr/bin/python3 -c "print(round(($after - $before) * 1e6 / $(getconf CLK_TCK) / $n, 1))") $mean"
}
# spherelet's own latency (request read to response written, /metrics' histogram): the share of
# one endpoint's requests within each bucket bound, from two scrapes around a run.
histogram() { curl -sf "http://127.0.0.1:$SP/metrics" | grep "^spherelet_http_request_duration_seconds_bucket{endpoint=\"$1\""; }
own_latency() {  # before-file after-file -> "p50<=X ms, p99<=Y ms"
  /usr/bin/python3 - "$1" "$2" <<'PY'
import re, sys
def read(path):
    out = {}
    for line in open(path):
        m = re.search(r'le="([^"]+)"} (\d+)', line)
        if m: out[m.group(1)] = int(m.group(2))
    return out
a, b = read(sys.argv[1]), read(sys.argv[2])
d = [(float("inf") if le == "+Inf" else float(le), b[le] - a.get(le, 0)) for le in b]
d.sort()
total = d[-1][1]
def q(f):
    for le, n in d:
        if n >= f * total: return "%g" % (le * 1e3)
print("p50 <= %s ms, p99 <= %s ms, p99.9 <= %s ms" % (q(0.5), q(0.99), q(0.999)))
PY
}
ng_worker=$(ps -o pid= --ppid "$(cat "$WORK/nginx.pid")" | head -1 | tr -d " ")  # ps pads short pids
read -r ng_rps ng_p99 ng_cpu ng_mean < <(run $NG "$ng_worker" "$WORK/patches.lua")
histogram patch > "$WORK/hist-before.txt"
read -r sp_rps sp_p99 sp_cpu sp_mean < <(run $SP $serve_pid "$WORK/patches.lua")
histogram patch > "$WORK/hist-after.txt"
ratio() { /usr/bin/python3 -c "print(round($1 / $2, 2))"; }
little() { /usr/bin/python3 -c "print(round(64e3 / $1, 2))"; }  # 64 connections / throughput
echo "patch requests (wrk -t1 -c64 -d8s, 1,000 level-$PATCH_LEVEL patches$([[ $PIN == 1 ]] && echo "; servers on core 0, wrk on core 1"))"
echo "  nginx:     $ng_rps req/s, p99 $ng_p99, mean $ng_mean (64 / throughput = $(little "$ng_rps") ms), $ng_cpu us of CPU per request"
echo "  spherelet: $sp_rps req/s, p99 $sp_p99, mean $sp_mean (64 / throughput = $(little "$sp_rps") ms), $sp_cpu us of CPU per request"
echo "  spherelet's own latency (/metrics histogram): $(own_latency "$WORK/hist-before.txt" "$WORK/hist-after.txt")"
echo "  ratio spherelet/nginx: $(ratio "$sp_rps" "$ng_rps") in requests/s (target >= 1.0; p99 target <= 5 ms)," \
  "$(ratio "$sp_cpu" "$ng_cpu") in CPU per request"

# Point evaluation at random points (spherelet alone: nginx has no counterpart), at every gamma.
cat > "$WORK/elevation.lua" <<'LUA'
math.randomseed(2)
request = function()
  local lat = math.deg(math.asin(2 * math.random() - 1))
  return wrk.format("GET", string.format("/v1/elevation?lat=%.6f&lon=%.6f", lat, 360 * math.random() - 180))
end
LUA
histogram elevation > "$WORK/hist-before.txt"
read -r el_rps el_p99 el_cpu el_mean < <(run $SP $serve_pid "$WORK/elevation.lua")
histogram elevation > "$WORK/hist-after.txt"
echo "elevation at random points (wrk -t1 -c64 -d8s, max_error=0)"
echo "  spherelet: $el_rps req/s, p99 $el_p99, $el_cpu us of CPU per request; own latency $(own_latency "$WORK/hist-before.txt" "$WORK/hist-after.txt")"

# Time to first and last byte (ms) of one GET, as curl measures them; median and worst of 15.
times() {  # url -> "first_median first_max whole_median whole_max bytes"
  for _ in $(seq 15); do
    curl -s -o /dev/null -w "%{time_starttransfer} %{time_total} %{size_download}\n" "$1"
  done | /usr/bin/python3 -c '
import statistics, sys
rows = [list(map(float, l.split())) for l in sys.stdin]
f = [r[0] * 1e3 for r in rows]; w = [r[1] * 1e3 for r in rows]
print("%.1f %.1f %.1f %.1f %d" % (statistics.median(f), max(f), statistics.median(w), max(w), rows[-1][2]))'
}
curl -s -o /dev/null "http://127.0.0.1:$SP$REGION"  # warm
t0=$(ticks $serve_pid)
read -r sp_f sp_fmax sp_w sp_wmax sp_bytes < <(times "http://127.0.0.1:$SP$REGION")
sp_region_cpu=$(/usr/bin/python3 -c "print(round(($(ticks $serve_pid) - $t0) * 1e3 / $(getconf CLK_TCK) / 15, 1))")
read -r ng_f ng_fmax ng_w ng_wmax ng_bytes < <(times "http://127.0.0.1:$NG/region.bin")
echo "10 x 10 degree region at E = 50 m ($sp_bytes B; 15 runs, median / worst, ms)"
echo "  nginx (the same bytes as a file): first byte $ng_f / $ng_fmax, whole $ng_w / $ng_wmax"
echo "  spherelet (streamed):             first byte $sp_f / $sp_fmax, whole $sp_w / $sp_wmax" \
  "($sp_region_cpu ms of CPU per stream, 10 ms ticks)"
echo "  ratio spherelet/nginx (medians): first byte $(ratio "$sp_f" "$ng_f"), whole $(ratio "$sp_w" "$ng_w")"
echo "  (targets: first byte <= 10 ms, whole <= 50 ms)"

size=$(stat -c %s "$FOREST")
rss=$(ps -o rss= -p $serve_pid)
ng_rss=$(ps -o rss= -p "$ng_worker")
/usr/bin/python3 - "$size" "$rss_start" "$rss" "$ng_rss" "$start" "$started" <<'PY'
import sys
size, rss0, rss, ng, t0, t1 = (float(x) for x in sys.argv[1:])
mb = 1e6
target = 1.5 * size + 50 * mb
print("memory and start-up")
print("  forest file %.1f MB; start-up (launch to listening) %.2f s" % (size / mb, t1 - t0))
print("  spherelet resident: %.1f MB after start-up, %.1f MB after the runs above" % (rss0 * 1024 / mb, rss * 1024 / mb))
print("  = %.2f x the file; target 1.5 x file + 50 MB = %.1f MB: %.2f of it" % (rss * 1024 / size, target / mb, rss * 1024 / target))
print("  nginx worker resident: %.1f MB" % (ng * 1024 / mb))
PY
