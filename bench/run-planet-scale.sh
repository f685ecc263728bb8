#!/usr/bin/env bash
# Issue 18's first target, at a size this machine can build: a synthetic global raster
# (tools/spherelet-synthetic-dem: ETOPO5 + seeded fractal detail) built to the served earth's
# defaults (level 10, two levels a patch, refined to 50 m, gammas in steps of 16 m), side by side
# with what any terrain pipeline pays first: GDAL's gdal_translate of the same raster to a tiled,
# deflated GeoTIFF, then gdaladdo's averaged overviews (2x to 64x). Wall and CPU seconds and peak
# memory of each, and the ratio.
# Usage: bench/run-planet-scale.sh [WIDTH HEIGHT [BUILD_DIR]]   (default 8640 4320: 2.5', 37 M
# samples; GEBCO's 86400 x 43200 is beyond what `spherelet build` reads today: the raster is held
# whole in memory as doubles, 30 GB)
set -euo pipefail
W=${1:-8640}
H=${2:-4320}
BUILD=$(realpath "${3:-build/ci}")
command -v gdal_translate > /dev/null || apt-get install -y gdal-bin > /dev/null
WORK=$(mktemp -d /tmp/spherelet-planet-XXXXXX)
trap 'rm -rf "$WORK"' EXIT
RASTER=$WORK/earth-synthetic-${W}x${H}.tif

# shellcheck source=bench/measure.sh
source "$(dirname "$0")/measure.sh"

"$BUILD/tools/spherelet-synthetic-dem" --out "$RASTER" --width "$W" --height "$H" > /dev/null 2>&1
echo "raster: $(basename "$RASTER"), $(du -m "$RASTER" | cut -f1) MB"
{
  measure gdal_translate gdal_translate -q -co TILED=YES -co COMPRESS=DEFLATE -co PREDICTOR=2 \
    -co BIGTIFF=IF_SAFER "$RASTER" "$WORK/translated.tif"
  measure gdaladdo gdaladdo -q -r average "$WORK/translated.tif" 2 4 8 16 32 64
  measure spherelet_build "$BUILD/cli/spherelet" build --input "$RASTER" --output \
    "$WORK/synthetic.forest" --level 10 --band 2 --tolerance 50 --quantum 16
} | tee "$WORK/figures"
awk '{wall[$1]=$2; cpu[$1]=$3; peak[$1]=$4}
     END {g = wall["gdal_translate"] + wall["gdaladdo"]; gc = cpu["gdal_translate"] + cpu["gdaladdo"];
          printf "GDAL (translate + overviews): %.1f s wall, %.1f s CPU; spherelet build: %.1f s wall, %.1f s CPU, peak %d MB\n",
                 g, gc, wall["spherelet_build"], cpu["spherelet_build"], peak["spherelet_build"];
          printf "ratio (build / GDAL): %.2fx wall, %.2fx CPU\n", wall["spherelet_build"] / g, cpu["spherelet_build"] / gc}' \
  "$WORK/figures"
tail -n 2 "$WORK/spherelet_build.out"
