#!/usr/bin/env bash
# A corrupted forest is refused at start with a clear message: copies of a good forest with one
# flipped bit at a random offset (FLIPS of them) or truncated at a random length (CUTS), each given
# to `spherelet serve`; it must exit non-zero within 10 s, never print "serving", and say on stderr
# that the file is refused and why. Usage: bash scripts/reliability/corrupt-forest.sh [FLIPS] [CUTS]
set -euo pipefail
cd "$(dirname "$0")/../.."
source scripts/reliability/lib.sh
FLIPS=${1:-40} CUTS=${2:-20}
forest=$(small_forest)
size=$(stat -c %s "$forest")
bad="$WORK/bad.forest"
fail=0 n=0
declare -A reasons
try() {  # description
  n=$((n + 1))
  local rc=0
  timeout 10 "$BIN" serve --forest "$bad" --port 0 --quiet > "$WORK/bad.out" 2> "$WORK/bad.err" ||
    rc=$?
  if ((rc == 0 || rc == 124)) || grep -q serving "$WORK/bad.out" || ! grep -q "is refused" "$WORK/bad.err"; then
    echo "corrupt: FAIL: $1: exit $rc, stderr: $(cat "$WORK/bad.err")"
    fail=1
    return
  fi
  local why
  why=$(sed 's/.* is refused: //' "$WORK/bad.err" | head -1)
  reasons[$why]=$((${reasons[$why]:-0} + 1))
}
for _ in $(seq "$FLIPS"); do
  cp "$forest" "$bad"
  $PY - "$bad" "$size" << 'PY'
import random, sys
path, size = sys.argv[1], int(sys.argv[2])
at = random.randrange(size)
with open(path, "r+b") as f:
    f.seek(at)
    b = f.read(1)[0]
    f.seek(at)
    f.write(bytes([b ^ (1 << random.randrange(8))]))
PY
  try "bit flip"
done
for _ in $(seq "$CUTS"); do
  cp "$forest" "$bad"
  truncate -s $(((RANDOM * 32768 + RANDOM) % size)) "$bad"
  try "truncation to $(stat -c %s "$bad") bytes"
done
: > "$bad"
try "an empty file"
for why in "${!reasons[@]}"; do printf '  %3d x %s\n' "${reasons[$why]}" "$why"; done
((fail == 0)) || exit 1
echo "corrupt: PASS: $n damaged forests (of $size bytes) refused at start, each with its reason"
