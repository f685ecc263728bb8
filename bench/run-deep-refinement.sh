#!/usr/bin/env bash
# The deep-refinement oracle on ETOPO5 (section 5.1, Figure 11 middle), with the paper's figures
# for comparison: builds bench/deep_refinement_bench.cpp against an existing build's libraries
# and runs it. Arguments go to the program (see its header), e.g.
#
#   bash bench/run-deep-refinement.sh                        # tetrahedron, level 10, 2^-9 and 2^-10
#   BUILD=build/release bash bench/run-deep-refinement.sh --exponents 6,7,8,9,10,11,12
#
# BUILD (default build/release, configured with the release preset when missing) is a CMake build
# directory of this tree; its spherelet_core and spherelet_ingest are brought up to date first.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD:-build/release}
if [[ "$build" == build/release && ! -f build/release/CMakeCache.txt ]]; then
  cmake --preset release >/dev/null
fi
cmake --build "$build" --target spherelet_core spherelet_ingest >/dev/null
exe="$build/bench/deep_refinement_bench"
mkdir -p "$(dirname "$exe")"
# shellcheck disable=SC2046
c++ -std=c++20 -O3 -DNDEBUG -Wall -Wextra -Icore/include -Iingest/include \
  bench/deep_refinement_bench.cpp "$build/ingest/libspherelet_ingest.a" \
  "$build/core/libspherelet_core.a" $(pkg-config --libs gdal 2>/dev/null || echo -lgdal) -o "$exe"
"$exe" "$@"
