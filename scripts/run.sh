#!/usr/bin/env bash
# Set-up, build and the main job: the ETOPO5 earth served at http://localhost:8080, with the
# browser globe at / (web-client/, built here). The first run
# builds the default forest (ETOPO5, icosahedron, lifted Butterfly, level 10, refined below it to
# 50 m) into $SPHERELET_DATA (default /var/lib/spherelet), which takes about a minute and a half.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release
cmake --build --preset release --target spherelet spherelet_client_wasm
# The browser globe (web-client/): npm packages when the lockfile changed, then vite's build.
bash scripts/build-web.sh build/release/web-client/wasm/spherelet_client.wasm
web=(--web web-client/dist)
exec build/release/cli/spherelet serve --address 0.0.0.0 --port 8080 "${web[@]}" "$@"
