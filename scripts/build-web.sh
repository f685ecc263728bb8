#!/usr/bin/env bash
# Builds the browser globe into web-client/dist: npm packages (only when the lockfile changed),
# then vite. With the path of an already built WebAssembly core as $1 it is copied in and vite
# runs alone; otherwise `npm run build` compiles the core first (web-client/wasm/build-wasm.sh).
set -euo pipefail
cd "$(dirname "$0")/../web-client"
stamp=node_modules/.spherelet-lock.sha256
if ! sha256sum -c --status "$stamp" 2>/dev/null; then
  npm ci --no-audit --no-fund
  sha256sum package-lock.json >"$stamp"
fi
if [[ -n "${1:-}" && -f "$1" ]]; then
  cp "$1" src/synthesis/spherelet_client.wasm
  npx vite build
else
  npm run build
fi
