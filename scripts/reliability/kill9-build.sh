#!/usr/bin/env bash
# kill -9 at random moments of `spherelet build` never leaves a torn forest: a good forest is built
# first, then ROUNDS builds into the same path (another basis, so another digest) are killed with
# SIGKILL after a random delay within a build's duration. After each, the path must hold either
# the old forest or the new one, whole (`spherelet info` reads and checks every checksum), and
# temporary files left beside it are counted; one whole build after the kills must leave none
# (write_forest removes the temporaries of dead writers). Usage: bash scripts/reliability/kill9-build.sh [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/../.."
source scripts/reliability/lib.sh
ROUNDS=${1:-20}
dir="$WORK/kill9"
mkdir -p "$dir"
out="$dir/earth.forest"
build() {  # basis
  "$BIN" build --input "$ETOPO60" --output "$out" --level 7 --band 2 --basis "$1" > /dev/null 2>&1
}
digest() { "$BIN" info "$out" | $PY -c 'import json,sys; print(json.load(sys.stdin)["digest"])'; }
t0=$(date +%s%N)
build lifted-butterfly
old=$(digest)
t1=$(date +%s%N)
build lifted-linear
t2=$(date +%s%N)
new=$(digest)
build lifted-butterfly
# The slower of two builds, so that on a busy machine some kills still come after the rename.
ms=$((($(( t1 - t0 > t2 - t1 ? t1 - t0 : t2 - t1 ))) / 1000000))
echo "kill9: a build takes ${ms} ms; digests $old (butterfly) and $new (linear)"
seen_old=0 seen_new=0
for round in $(seq "$ROUNDS"); do
  basis=lifted-linear
  ((round % 2)) || basis=lifted-butterfly
  "$BIN" build --input "$ETOPO60" --output "$out" --level 7 --band 2 --basis $basis \
    > /dev/null 2>&1 &
  pid=$!
  # Half the kills anywhere in the build, half in its last fifth, where the file is written.
  if ((round % 4 < 2)); then delay=$((RANDOM % (ms + 50))); else delay=$((ms * 4 / 5 + RANDOM % (ms / 5 + 50))); fi
  sleep "$((delay / 1000)).$(printf '%03d' $((delay % 1000)))"
  kill -9 "$pid" 2> /dev/null || true
  wait "$pid" 2> /dev/null || true
  if ! d=$(digest 2> "$dir/info.err"); then
    echo "kill9: FAIL: round $round (killed after ${delay} ms) left a torn forest:"
    cat "$dir/info.err"
    exit 1
  fi
  [[ $d == "$old" ]] && seen_old=$((seen_old + 1))
  [[ $d == "$new" ]] && seen_new=$((seen_new + 1))
  [[ $d == "$old" || $d == "$new" ]] || { echo "kill9: FAIL: unexpected digest $d"; exit 1; }
done
temporaries() { find "$dir" -maxdepth 1 -type f -name '.earth.forest.??????' | wc -l; }
left=$(temporaries)
# Each build removes the temporaries of the builds killed before it (unlocked: their writer is
# dead), so one whole build after the kills leaves none.
build lifted-linear
[[ $(digest) == "$new" ]] || { echo "kill9: FAIL: the build after the kills is not the linear forest"; exit 1; }
after=$(temporaries)
if ((after != 0)); then
  echo "kill9: FAIL: $after temporary files of killed builds still beside the forest after a whole build:"
  ls -la "$dir"
  exit 1
fi
echo "kill9: PASS: $ROUNDS builds killed at random moments; the forest was whole every time" \
  "($seen_old times the butterfly one, $seen_new the linear one); $left temporary files beside it" \
  "after the last kill, 0 after the next whole build"
