#!/usr/bin/env bash
# Builds the browser globe into web-client/dist: npm packages (only when the lockfile changed),
# then `npm run build` (vite, after web-client/wasm/build-wasm.sh, which does nothing when the
# core's module is newer than its sources). $1, if given, is a core module CMake already built
# (target spherelet_client_wasm): it is copied in first, so em++ does not run twice.
set -euo pipefail
cd "$(dirname "$0")/../web-client"
stamp=node_modules/.spherelet-lock.sha256
if ! sha256sum -c --status "$stamp" 2>/dev/null; then
  npm ci --no-audit --no-fund
  sha256sum package-lock.json >"$stamp"
fi
if [[ -n "${1:-}" && -f "$1" ]]; then
  cp "$1" src/synthesis/spherelet_client.wasm
fi
npm run build
