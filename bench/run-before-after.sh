#!/usr/bin/env bash
# Two builds side by side in one run, taking turns (A B A B ...), so that a change that should not
# move the speed can be shown not to: spherelet_transform_bench (every basis at the paper's
# Table 2 size, tetrahedron level 9) and `spherelet build` of the default earth.
#   bash bench/run-before-after.sh BEFORE_BUILD_DIR AFTER_BUILD_DIR [ROUNDS]
# e.g. bench/run-before-after.sh /tmp/before/build/ci build/ci 5. Prints, per benchmark, the median
# CPU time of each side and after/before; and for the build its wall and CPU seconds and peak
# memory (GNU time) per side, with the ratios of the medians.
set -euo pipefail
before=${1:?before build dir}
after=${2:?after build dir}
rounds=${3:-5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

filter='tetrahedron/9/real_time'
for ((r = 0; r < rounds; r++)); do
  for side in before after; do
    dir=$before
    [[ $side == after ]] && dir=$after
    "$dir/bench/spherelet_transform_bench" --benchmark_filter="$filter" --benchmark_format=json \
      --benchmark_min_time=0.2 > "$work/transform-$side-$r.json" 2> /dev/null
    /usr/bin/time -f '%e %U %S %M' -o "$work/build-$side-$r.time" \
      "$dir/cli/spherelet" build --output "$work/$side.forest" > /dev/null 2>&1
  done
done

python3 - "$work" "$rounds" <<'EOF'
import json, statistics, sys
work, rounds = sys.argv[1], int(sys.argv[2])
def runs(side):
    out = {}
    for r in range(rounds):
        for b in json.load(open(f"{work}/transform-{side}-{r}.json"))["benchmarks"]:
            out.setdefault(b["name"], []).append(b["cpu_time"])
    return out
before, after = runs("before"), runs("after")
print(f"{'benchmark (CPU time, median of %d)' % rounds:58} {'before':>10} {'after':>10} {'after/before':>12}")
for name in before:
    b, a = statistics.median(before[name]), statistics.median(after.get(name, [float('nan')]))
    print(f"{name:58} {b:10.3f} {a:10.3f} {a / b:12.3f}")
def build(side):
    rows = [list(map(float, open(f"{work}/build-{side}-{r}.time").read().split())) for r in range(rounds)]
    return [statistics.median(col) for col in zip(*rows)]
bw, bu, bs, bm = build("before")
aw, au, as_, am = build("after")
print(f"\nspherelet build (ETOPO5, icosahedron 10), median of {rounds}:")
print(f"  before: wall {bw:.1f} s, cpu {bu + bs:.1f} s, peak {bm / 1024:.0f} MB")
print(f"  after:  wall {aw:.1f} s, cpu {au + as_:.1f} s, peak {am / 1024:.0f} MB")
print(f"  after/before: wall {aw / bw:.3f}, cpu {(au + as_) / (bu + bs):.3f}, peak {am / bm:.3f}")
EOF
