#!/usr/bin/env bash
# Issue 18, part 2: a 1" regional tile drawn over ETOPO5 (`spherelet build --overlay`). The tile is
# synthetic (tools/spherelet-synthetic-dem: ETOPO5 plus seeded fractal detail down to 2", profile
# spectrum k^-2); the build is the served earth's (level 10, two levels a patch, refined to 50 m,
# gammas in steps of 16 m), once without and once with the tile, and then etopo60 to 5 m without
# and with it. Printed: each build's wall and CPU
# seconds, peak memory, file size and deepest level, the bytes the tile adds, and the tile itself
# as a deflated Int16 GeoTIFF (what storing the raster costs) beside them. Last, the tile on its
# own as a regional forest at 5 m (docs/design.md, "Regional forests"), beside the same GeoTIFF.
# Usage: bench/run-overlay.sh [DEGREES [BUILD_DIR]]   (default 0.5: 1800 x 1800 samples over the
# Monte Rosa massif, 7.5..8 E, 45.75..46.25 N)
set -euo pipefail
SIDE=${1:-0.5}
BUILD=$(realpath "${2:-build/ci}")
WORK=$(mktemp -d /tmp/spherelet-overlay-XXXXXX)
trap 'rm -rf "$WORK"' EXIT
N=$(python3 -c "print(round($SIDE * 3600))")
BOX=$(python3 -c "print(f'7.5,45.75,{7.5 + $SIDE},{45.75 + $SIDE}')")
TILE=$WORK/alps-1arcsec-synthetic.tif
"$BUILD/tools/spherelet-synthetic-dem" --out "$TILE" --width "$N" --height "$N" --bbox "$BOX" \
  > /dev/null 2>&1
echo "tile: $(basename "$TILE"), $N x $N samples over $BOX, $(stat -c %s "$TILE") bytes (deflated Int16)"

# shellcheck source=bench/measure.sh
source "$(dirname "$0")/measure.sh"
# pair LABEL BUILD_OPTIONS...: the build without and with the tile, measured, and what it adds.
pair() {
  local label=$1
  shift
  measure "$label" "$BUILD/cli/spherelet" build "$@" --output "$WORK/$label.forest"
  measure "$label+tile" "$BUILD/cli/spherelet" build "$@" --overlay "$TILE" \
    --output "$WORK/$label+tile.forest"
  for f in "$label" "$label+tile"; do
    "$BUILD/cli/spherelet" info "$WORK/$f.forest" | python3 -c \
      "import json,sys; j=json.load(sys.stdin); print('$f', j['bytes'], j['deep_level'], j['deep_patches'], j['tolerance'])"
  done > "$WORK/info"
  python3 - "$WORK/info" "$(stat -c %s "$TILE")" << 'PY'
import sys
rows = [l.split() for l in open(sys.argv[1])]
tile = int(sys.argv[2])
for r in rows:
    print(f"  {r[0]}: {int(r[1]):,} bytes, deepest level {r[2]}, {r[3]} deep patches, tolerance {float(r[4]):.3g}")
added = int(rows[1][1]) - int(rows[0][1])
print(f"  the tile adds {added:,} bytes: {added / tile:.3f}x its deflated GeoTIFF ({tile:,} bytes)")
PY
}
# The served earth's build, then a tight tolerance over the coarse etopo60, where the tile's own
# detail (tens of metres at its finest scales) is what the forest must keep.
pair etopo5-served --level 10 --band 2 --tolerance 50 --quantum 16
pair etopo60-T5 --input /usr/share/ferret-vis/data/etopo60.cdf --level 6 --tolerance 5 \
  --quantum 1 --max-level 20
grep -h "over it" "$WORK/etopo60-T5+tile.out" || true
# The tile alone: a regional forest, served only in its footprint.
measure regional-T5 "$BUILD/cli/spherelet" build --input "$TILE" --level 6 --tolerance 5 \
  --quantum 1 --max-level 20 --output "$WORK/regional-T5.forest"
"$BUILD/cli/spherelet" info "$WORK/regional-T5.forest" | python3 -c "
import json, sys
j = json.load(sys.stdin)
tile = $(stat -c %s "$TILE")
print(f\"  regional-T5: {j['bytes']:,} bytes, deepest level {j['deep_level']}, tolerance {j['tolerance']:.3g}, \"
      f\"footprint {j['footprint']}; {j['bytes'] / tile:.3f}x the tile's deflated GeoTIFF\")"
