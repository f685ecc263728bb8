#!/usr/bin/env bash
# Issue 18, part 5: a build split into N parts (`spherelet build --part K/N`, run one after
# another here as a batch engine would run them side by side) and joined (`spherelet merge`),
# against the single build in the same run: each command's wall and CPU seconds and peak memory,
# the parts' and merge's CPU over the single build's, their peaks over its peak, and whether the
# merged file is the single build's byte for byte. With PEER (another spherelet, for example the
# previous commit's), its single build first, for the single build's cost against it.
# Usage: bench/run-split-build.sh [N [BUILD_DIR]] [-- BUILD_OPTIONS...]
#   default: 4 parts of the served earth's build (ETOPO5, level 10, two levels a patch, refined
#   to 50 m, gammas in steps of 16 m)
set -euo pipefail
positional=()
while (($#)) && [ "$1" != "--" ]; do
  positional+=("$1")
  shift
done
[ "${1:-}" = "--" ] && shift
N=${positional[0]:-4}
BUILD=$(realpath "${positional[1]:-build/ci}")
OPTIONS=("$@")
[ ${#OPTIONS[@]} -gt 0 ] || OPTIONS=(--level 10 --band 2 --tolerance 50 --quantum 16)
WORK=$(mktemp -d /tmp/spherelet-split-XXXXXX)
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=bench/measure.sh
source "$(dirname "$0")/measure.sh"
S=$BUILD/cli/spherelet
echo "build ${OPTIONS[*]}, $N parts; label wall_s cpu_s peak_MB"
if [ -n "${PEER:-}" ]; then
  measure peer-single "$PEER" build "${OPTIONS[@]}" --output "$WORK/peer.forest" | tee -a "$WORK/all"
fi
measure single "$S" build "${OPTIONS[@]}" --output "$WORK/single.forest" | tee -a "$WORK/all"
for k in $(seq 1 "$N"); do
  measure "part-$k" "$S" build "${OPTIONS[@]}" --output "$WORK/split.forest" --part "$k/$N" \
    | tee -a "$WORK/all"
  grep -h "^wrote" "$WORK/part-$k.out"
done
measure merge "$S" merge "$WORK"/split.forest.part-* | tee -a "$WORK/all"
if cmp -s "$WORK/single.forest" "$WORK/split.forest"; then same=yes; else same=NO; fi
python3 - "$WORK/all" "$same" "$(stat -c %s "$WORK/single.forest")" << 'PY'
import sys
rows = {l.split()[0]: [float(x) for x in l.split()[1:]] for l in open(sys.argv[1])}
single = rows["single"]
parts = [v for k, v in rows.items() if k.startswith("part-")]
merge = rows["merge"]
cpu = sum(p[1] for p in parts) + merge[1]
print(f"parts + merge: CPU {cpu:.1f} s = {cpu / single[1]:.2f}x the single build's {single[1]:.1f} s "
      f"(parts {sum(p[1] for p in parts):.1f} s, merge {merge[1]:.1f} s)")
print(f"peak: largest part {max(p[2] for p in parts):.0f} MB = {max(p[2] for p in parts) / single[2]:.2f}x "
      f"the single build's {single[2]:.0f} MB; merge {merge[2]:.0f} MB = {merge[2] / single[2]:.2f}x")
print(f"wall with the parts side by side on N machines: slowest part + merge = "
      f"{max(p[0] for p in parts) + merge[0]:.1f} s against {single[0]:.1f} s")
print(f"merged file byte-identical to the single build's ({int(sys.argv[3]):,} bytes): {sys.argv[2]}")
if "peer-single" in rows:
    p = rows["peer-single"]
    print(f"single build against PEER's: wall {single[0] / p[0]:.2f}x, CPU {single[1] / p[1]:.2f}x, "
          f"peak {single[2] / p[2]:.2f}x")
PY
