#!/usr/bin/env bash
# Issue 17's targets, measured side by side in one run: a 256 x 256 Terrarium tile synthesised and
# encoded (CPU per tile along the zoom path to Mount Everest, no tile cached anywhere), points in
# bulk (per second per core), and tiles from spherelet's tile cache against nginx (one worker)
# serving the same PNGs from disk, with wrk on loopback.
#   bash bench/run-map-tiles.sh [FOREST]      (default: the ETOPO5 forest bench/run-all builds)
# BIN and TILE_BENCH pick the binaries (default the ci preset's); OUT the results' folder; GRID
# the ETOPO5 netCDF the pyramid is warped from (ferret-datasets); SAMPLE the tiles measured at
# each zoom of the pyramid that has more (default 256).
# Prints a Markdown summary; the raw results stay in $OUT.
set -euo pipefail
cd "$(dirname "$0")/.."
for p in wrk nginx-light curl; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$p" >/dev/null
done
BIN=${BIN:-build/ci/cli/spherelet}
TILE_BENCH=${TILE_BENCH:-build/ci/bench/spherelet_tile_bench}
[[ -x $BIN && -x $TILE_BENCH ]] || {
  cmake --preset ci >/dev/null && cmake --build --preset ci --target spherelet spherelet_tile_bench
}
WORK=${WORK:-/tmp/spherelet-serve-bench}
OUT=${OUT:-build/map-tiles-run}
mkdir -p "$WORK" "$OUT"
FOREST=${1:-$WORK/etopo5-icosahedron-10.forest}
[[ -f $FOREST ]] || "$BIN" build --output "$FOREST"
PY=/usr/bin/python3

# 1. CPU per tile and points per second, without HTTP.
"$TILE_BENCH" "$FOREST" --benchmark_format=json --benchmark_min_time=0.5 > "$OUT/tile_bench.json"

# 2. The Terrarium pyramid of zooms 0-8 by GDAL (warp + PNG driver) and by spherelet, per tile.
GRID=${GRID:-/usr/share/ferret-vis/data/etopo5.cdf}
PYRAMID=${PYRAMID:-build/ci/bench/spherelet_gdal_pyramid}
[[ -x $PYRAMID ]] || cmake --build --preset ci --target spherelet_gdal_pyramid
"$PYRAMID" "$GRID" "$FOREST" 8 "${SAMPLE:-256}" > "$OUT/pyramid.json"

# 3. Cached tiles against nginx: 13 zooms x 16 tiles along each zoom's row of the Everest path.
SP=${SP:-18191} NG=${NG:-18192}
"$BIN" serve --forest "$FOREST" --port $SP --quiet > "$WORK/tiles-serve.out" 2>&1 &
serve_pid=$!
trap 'kill $serve_pid ${nginx_pid:-} 2>/dev/null || true' EXIT
for _ in $(seq 600); do grep -q serving "$WORK/tiles-serve.out" && break; sleep 0.1; done
rm -rf "$WORK/tiles-www" && mkdir -p "$WORK/tiles-www"
$PY - "$WORK/tile-names.txt" <<'PY'
import math, sys
lat, lon = 27.988, 86.925
with open(sys.argv[1], "w") as f:
    for z in range(13):
        n = 2 ** z
        x = int((lon + 180) / 360 * n)
        y = int((1 - math.asinh(math.tan(math.radians(lat))) / math.pi) / 2 * n)
        for k in range(min(16, n)):
            f.write("terrarium/%d/%d/%d.png\n" % (z, (x + k) % n, y))
PY
while read -r t; do
  mkdir -p "$WORK/tiles-www/v1/tiles/$(dirname "$t")"
  curl -sf -o "$WORK/tiles-www/v1/tiles/$t" "http://127.0.0.1:$SP/v1/tiles/$t"
done < "$WORK/tile-names.txt"
cat > "$WORK/tiles-nginx.conf" <<CONF
worker_processes 1;
daemon off;
pid $WORK/tiles-nginx.pid;
error_log $WORK/tiles-nginx-error.log;
events { worker_connections 1024; }
http {
  access_log off;
  default_type image/png;
  keepalive_requests 100000;
  server { listen 127.0.0.1:$NG; root $WORK/tiles-www; etag on; }
}
CONF
nginx -c "$WORK/tiles-nginx.conf" &
nginx_pid=$!
sleep 1
cat > "$WORK/tiles.lua" <<LUA
local names = {}
for line in io.lines("$WORK/tile-names.txt") do names[#names+1] = line end
local i = 0
request = function()
  i = i + 1
  return wrk.format("GET", "/v1/tiles/" .. names[(i % #names) + 1])
end
LUA
ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }
run() {  # port pid -> "requests/s cpu-us/request"
  local before after out n
  out="$OUT/wrk-tiles-$1.txt"
  before=$(ticks "$2")
  wrk -t1 -c64 -d8s --latency -s "$WORK/tiles.lua" "http://127.0.0.1:$1" > "$out"
  after=$(ticks "$2")
  n=$(awk '/requests in/ {print $1}' "$out")
  echo "$(awk '/Requests\/sec/ {print $2}' "$out") $($PY -c "print(round(($after - $before) * 1e6 / $(getconf CLK_TCK) / $n, 1))")"
}
ng_worker=$(ps -o pid= --ppid "$(cat "$WORK/tiles-nginx.pid")" | head -1 | tr -d " ")
read -r ng_rps ng_cpu < <(run $NG "$ng_worker")
read -r sp_rps sp_cpu < <(run $SP $serve_pid)
hits=$(curl -sI "http://127.0.0.1:$SP/v1/tiles/$(head -1 "$WORK/tile-names.txt")" | tr -d '\r' |
  awk -F': ' 'tolower($1) == "x-spherelet-cache" {print $2}')
echo "ng_rps=$ng_rps ng_cpu=$ng_cpu sp_rps=$sp_rps sp_cpu=$sp_cpu cache=$hits" > "$OUT/tiles-vs-nginx.env"

# 4. The summary.
$PY - "$OUT" <<'PY'
import json, re, statistics, sys
out = sys.argv[1]
b = json.load(open(f"{out}/tile_bench.json"))["benchmarks"]
ms = {r["name"]: r["cpu_time"] for r in b if r.get("time_unit") == "ms"}
synth = {int(re.search(r"z:(\d+)/", n).group(1)): t for n, t in ms.items() if "synthesis" in n}
enc = {int(re.search(r"z:(\d+)/", n).group(1)): t for n, t in ms.items() if "encode" in n}
byts = {int(re.search(r"z:(\d+)/", r["name"]).group(1)): r["bytes"] for r in b if "encode" in r["name"]}
total = [synth[z] + enc[z] for z in sorted(synth)]
print("| zoom | synthesis (ms CPU) | PNG (ms CPU) | total | bytes |")
print("|---:|---:|---:|---:|---:|")
for z in sorted(synth):
    print(f"| {z} | {synth[z]:.1f} | {enc[z]:.1f} | {synth[z] + enc[z]:.1f} | {byts[z]:,.0f} |")
med = statistics.median(total)
print(f"\nMedian over the path: **{med:.1f} ms** of CPU per tile, target 5 ms "
      f"({med / 5:.1f}x over).\n")
print("| points (batches of 10,000) | points/s per core | target 100,000 |")
print("|---|---:|---:|")
for r in b:
    if r["name"].startswith("points/"):
        ips = r["items_per_second"]
        print(f"| {r['name'][7:]} | {ips:,.0f} | {ips / 1e5:.2f}x |")
env = dict(kv.split("=") for kv in open(f"{out}/tiles-vs-nginx.env").read().split())
sp, ng = float(env["sp_rps"]), float(env["ng_rps"])
print(f"\nCached tiles (208 tiles of the path, wrk -t1 -c64 -d8s, X-Spherelet-Cache: {env['cache']}): "
      f"spherelet {sp:,.0f} requests/s ({env['sp_cpu']} us CPU each), nginx {ng:,.0f} "
      f"({env['ng_cpu']} us): **{sp / ng:.2f}x nginx**, target 1.0x.")
zs = json.load(open(f"{out}/pyramid.json"))["zooms"]
print("\nThe Terrarium pyramid of zooms 0-8, GDAL (warp to the tile, bilinear, then its PNG driver) "
      "against spherelet (tile_grid, the server's encoder), on the same tiles; errors against "
      "ETOPO5's bilinear surface at the pixel centres:\n")
print("| zoom | tiles (measured) | GDAL ms/tile | spherelet ms/tile | GDAL KB/tile | spherelet KB/tile "
      "| GDAL max / mean error (m) | spherelet max / mean error (m) | spherelet's stated bound |")
print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
tg = ts = bg = bs = 0
for r in zs:
    n = r["tiles"]
    tg += r["gdal_ms"] * n; ts += r["spherelet_ms"] * n
    bg += r["gdal_bytes"] * n; bs += r["spherelet_bytes"] * n
    print(f"| {r['z']} | {n:,} ({r['measured']}) | {r['gdal_ms']:.1f} | {r['spherelet_ms']:.1f} | "
          f"{r['gdal_bytes'] / 1e3:.1f} | {r['spherelet_bytes'] / 1e3:.1f} | "
          f"{r['gdal_max_error']:.0f} / {r['gdal_mean_error']:.1f} | "
          f"{r['spherelet_max_error']:.0f} / {r['spherelet_mean_error']:.1f} | {r['spherelet_max_bound']:.0f} |")
print(f"\nThe whole pyramid ({sum(r['tiles'] for r in zs):,} tiles; sampled zooms scaled by their "
      f"counts): GDAL {tg / 1e3:,.0f} s and {bg / 1e6:,.0f} MB, spherelet {ts / 1e3:,.0f} s and "
      f"{bs / 1e6:,.0f} MB: **{ts / tg:.2f}x the time, {bs / bg:.2f}x the bytes**.")
PY
