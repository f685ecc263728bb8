#!/usr/bin/env bash
# Side by side in one run: spherelet's transforms (Google Benchmark) and PyWavelets' bior2.2 on
# the ETOPO5 grid, reported as ratios of coefficients (samples) per second. Writes
# $OUT/transform.json, $OUT/pywt.json and prints the Markdown tables of docs/benchmarks.md.
#
#   bash bench/run-transform-vs-pywt.sh [OUT]      (default OUT=build/bench-results)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/bench-results}
mkdir -p "$out"
need=()
for p in python3-pywt python3-netcdf4 ferret-datasets; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if ((${#need[@]})); then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}"
fi
cmake --preset release >/dev/null
cmake --build --preset release --target spherelet_transform_bench
# Alternate the two so that drift of the shared machine hits both: peer, ours, peer.
/usr/bin/python3 bench/pywt_peer.py > "$out/pywt-before.json"
build/release/bench/spherelet_transform_bench --benchmark_min_time=0.3 --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/transform.json" --benchmark_out_format=json >/dev/null
/usr/bin/python3 bench/pywt_peer.py > "$out/pywt-after.json"
/usr/bin/python3 bench/transform_table.py "$out/transform.json" "$out/pywt-before.json" \
  "$out/pywt-after.json"
