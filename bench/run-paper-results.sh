#!/usr/bin/env bash
# Every command of docs/paper-results.md, each into its own folder, one after the other, niced,
# with its wall time and peak resident set (from /usr/bin/time) in OUT/times.txt:
#
#   bash bench/run-paper-results.sh [OUT]            # about 35 minutes on 2 shared cores
#   bash bench/run-paper-results.sh OUT --heavy      # and the icosahedron to level 10 (two runs of
#                                                    # 5-10 minutes and about 11 GB each)
#
# SPHERELET (default build/ci/cli/spherelet) is the binary; OUT defaults to paper-results-out.
# The tables of the doc are read off each folder's stdout and CSVs.
set -euo pipefail
cd "$(dirname "$0")/.."
spherelet=${SPHERELET:-build/ci/cli/spherelet}
out=${1:-paper-results-out}
heavy=${2:-}
mkdir -p "$out"
times="$out/times.txt"
: >"$times"

run() {
  local name=$1
  shift
  mkdir -p "$out/$name"
  /usr/bin/time -f "%e s wall, %M KB peak" -o "$out/$name/time" nice "$spherelet" experiment "$@" \
    --out "$out/$name" >"$out/$name/stdout" 2>"$out/$name/stderr"
  echo "$name: $(tail -n 1 "$out/$name/time"), load $(cut -d' ' -f1-3 /proc/loadavg) :: $*" \
    | tee -a "$times"
}

for samples in error-level expansion-level; do
  for lifting in finest local; do
    run "sqrt-abs-$samples-$lifting" sqrt-abs --level 8 --samples "$samples" --lifting "$lifting"
    run "earth-$samples-$lifting" earth --samples "$samples" --lifting "$lifting"
    run "brdf-$samples-$lifting" brdf --samples "$samples" --lifting "$lifting"
  done
  run "sqrt-abs-level6-$samples" sqrt-abs --level 6 --samples "$samples"
  run "earth-l1-$samples" earth --l1-rule --samples "$samples"
  run "earth-full-$samples" earth --full-resolution --samples "$samples"
  run "brdf-no-reemission-$samples" brdf --no-reemission --samples "$samples"
  run "brdf-azimuth0-$samples" brdf --incidence-azimuth 0 --samples "$samples"
  run "brdf-azimuth45-$samples" brdf --incidence-azimuth 45 --samples "$samples"
  run "brdf-level6-azimuth0-$samples" brdf --level 6 --incidence-azimuth 0 --samples "$samples"
done
run brdf-deep brdf --deep-refinement --bases lifted-butterfly
run brdf-deep-depth0 brdf --deep-refinement --lifting-depth 0 --bases lifted-butterfly
run brdf-deep-no-reemission brdf --deep-refinement --no-reemission --bases lifted-butterfly
run earth-deep earth --deep-refinement
run earth-deep-expansion-level earth --deep-refinement --samples expansion-level \
  --bases lifted-butterfly
run earth-deep-sqrt2 earth --deep-refinement --threshold-scale 1.4142135623730951 \
  --bases lifted-butterfly --deep-max-exponent 11
run earth-deep-depth0 earth --deep-refinement --lifting-depth 0 --bases lifted-butterfly
BUILD=$(dirname "$(dirname "$spherelet")") nice bash bench/run-deep-refinement.sh \
  --lifting-depth 0 --no-dense --exponents 6,8,9,10,12 >"$out/bench-deep-depth0.txt"
BUILD=$(dirname "$(dirname "$spherelet")") nice bash bench/run-deep-refinement.sh \
  --no-dense --exponents 6,8,9,10,12 >"$out/bench-deep-depth2.txt"
if [[ "$heavy" == --heavy ]]; then
  run earth-icosahedron10-error-level earth --shape icosahedron --level 10
  run earth-icosahedron10-expansion-level earth --shape icosahedron --level 10 \
    --samples expansion-level
fi
