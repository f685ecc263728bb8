#!/usr/bin/env bash
# Set-up, build (warnings are errors) and every test. Called by .ci/run; the README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# The web client's npm packages (its Node tests in ctest use them), only when the lockfile changed.
stamp=web-client/node_modules/.spherelet-lock.sha256
if ! (cd web-client && sha256sum -c --status "../$stamp" 2>/dev/null); then
  (cd web-client && npm ci --no-audit --no-fund && sha256sum package-lock.json >"../$stamp")
fi
cmake --preset ci
cmake --build --preset ci
ctest --preset ci --parallel "$(nproc)"

# Load and faults on loopback against the real server (docs/reliability.md): malformed requests,
# corrupt forests, kill -9 during build, SIGTERM drain, 1,000 keep-alive connections (2 minutes).
bash scripts/reliability/run-all.sh --ci
