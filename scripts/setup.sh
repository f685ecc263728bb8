#!/usr/bin/env bash
# Installs everything spherelet needs on Debian 12 (as root). Idempotent: packages already
# present are left alone, so running it again costs one dpkg query.
set -euo pipefail

packages=(
  build-essential cmake ninja-build
  libeigen3-dev libcli11-dev zlib1g-dev libpng-dev libtiff-dev libgeotiff-dev
  nlohmann-json3-dev
  libboost1.74-dev libprotobuf-dev protobuf-compiler libspdlog-dev
  libgdal-dev ferret-datasets
  python3-matplotlib
  libgtest-dev libgmock-dev libbenchmark-dev
  nginx-light wrk curl  # tests/docker/: docker/nginx/ in front of two replicas, under wrk load
  emscripten
  clang libclang-rt-14-dev  # the asan-ubsan (with libFuzzer) and tsan presets
  time  # /usr/bin/time: scripts/test-sanitizers.sh prints the CPU time of each build and run
  parallel python3-yaml  # scripts/split-build.sh (GNU parallel); tests/cli/split_build_test.sh
  chromium  # web-client/tests/e2e/: the globe in headless Chromium
  firefox-esr xvfb xauth  # web-client/tests/firefox/: the globe in Firefox, in a virtual X server
)
# The web client's Node tests and build need node and npm: Debian's, unless another node (e.g.
# NodeSource's, which carries its own npm) is installed already.
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
