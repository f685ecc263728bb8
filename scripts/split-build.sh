#!/usr/bin/env bash
# A split build on one machine (docs/design.md, "Split builds"): the N parts of
# `spherelet build BUILD_OPTIONS --output OUTPUT --part K/N` under GNU parallel, JOBS at once
# (default 1: each part already uses every core, and needs about the single build's memory, so
# raise it only where memory allows), then `spherelet merge` of them into OUTPUT, the file the
# build without --part writes, byte for byte. The parts are removed once merged. On a cluster the
# same parts run as a batch engine's tasks: docker/k8s/split-build.yaml.
# Usage: scripts/split-build.sh SPHERELET N OUTPUT [BUILD_OPTIONS...]
set -euo pipefail
if (($# < 3)); then
  echo "usage: $0 SPHERELET N OUTPUT [BUILD_OPTIONS...]" >&2
  exit 2
fi
spherelet=$1 n=$2 output=$3
shift 3
# -q quotes every argument (a raster named NETCDF:"file":VAR stays one); {} is K. The first part
# that fails stops the others, and the merge is not run.
seq 1 "$n" | parallel --will-cite -q --halt now,fail=1 --jobs "${JOBS:-1}" \
  "$spherelet" build "$@" --output "$output" --part "{}/$n"
parts=()
for k in $(seq 1 "$n"); do parts+=("$output.part-$k-of-$n"); done
"$spherelet" merge "${parts[@]}" --output "$output"
rm -f "${parts[@]}"
