#!/usr/bin/env bash
# Builds docker/Dockerfile without a Docker engine, with buildah (docker/README.md, "Verified here
# without a Docker engine"), then starts the server inside the image with `buildah run` on the
# host's network and checks over loopback: /healthz, /v1/info (the ETOPO5 level-10 forest), a
# patch with its ETag and a 304, the web client at /, the image's HEALTHCHECK command, the
# unprivileged user, and a graceful stop on SIGTERM. Prints the build time and the image's size.
#   bash docker/test-image.sh        (as root; installs buildah, podman, debootstrap; ~10-20 min)
# Not run by CI: the image build compiles the server and builds the level-10 forest (about 2 GB
# and a minute or two on 2 cores) every time.
set -euo pipefail
cd "$(dirname "$0")/.."
IMAGE=${IMAGE:-localhost/spherelet:test}
for p in buildah podman debootstrap curl; do
  dpkg-query -W -f='${Status}' "$p" 2> /dev/null | grep -q "install ok installed" ||
    DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y -qq \
      --no-install-recommends "$p" > /dev/null
done
fail() {
  echo "FAIL: $*"
  [[ -f ${LOG:-} ]] && tail -n 30 "$LOG"
  exit 1
}
check() {  # check DESCRIPTION ACTUAL EXPECTED
  [[ $2 == "$3" ]] || fail "$1: got '$2', expected '$3'"
  echo "ok: $1"
}

# The base images, made locally (nothing can be pulled here): a minbase bookworm, trimmed as the
# official bookworm-slim is (no apt caches, no documentation, man pages or translations), tagged
# with the names the Dockerfile's FROM lines use.
if ! podman image exists docker.io/library/debian:bookworm-slim; then
  ROOTFS=$(mktemp -d /var/tmp/spherelet-rootfs-XXXXXX)
  debootstrap --variant=minbase bookworm "$ROOTFS" http://deb.debian.org/debian > /dev/null
  cat > "$ROOTFS/etc/dpkg/dpkg.cfg.d/docker" << 'CFG'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/groff/*
path-exclude /usr/share/info/*
path-exclude /usr/share/lintian/*
path-exclude /usr/share/linda/*
path-exclude /usr/share/locale/*
CFG
  find "$ROOTFS/usr/share/doc" -mindepth 1 -not -name copyright -not -type d -delete
  rm -rf "$ROOTFS"/usr/share/{man,groff,info,lintian,linda,locale}/* "$ROOTFS"/var/cache/apt/*.bin \
    "$ROOTFS"/var/cache/apt/archives/*.deb "$ROOTFS"/var/lib/apt/lists/*
  tar -C "$ROOTFS" -c . | podman import - docker.io/library/debian:bookworm-slim > /dev/null
  podman tag docker.io/library/debian:bookworm-slim docker.io/library/debian:bookworm
  rm -rf "$ROOTFS"
fi
base_size=$(podman image inspect docker.io/library/debian:bookworm-slim --format '{{.Size}}')

start=$(date +%s)
# A host whose TLS goes through an intercepting proxy (this one) trusts the proxy's CA through
# NODE_EXTRA_CA_CERTS; the npm steps of the build get the same file.
ca=()
[[ -f ${NODE_EXTRA_CA_CERTS:-} ]] && ca=(--volume "$NODE_EXTRA_CA_CERTS:/run/build-ca.crt:ro"
  --build-arg NODE_EXTRA_CA_CERTS=/run/build-ca.crt)
buildah bud --isolation chroot --network host --format docker --layers --jobs 2 "${ca[@]}" \
  -f docker/Dockerfile -t "$IMAGE" . || fail "buildah bud failed"
build_seconds=$(($(date +%s) - start))
size=$(podman image inspect "$IMAGE" --format '{{.Size}}')
# What a registry would store and a pull would fetch: the layers compressed.
packed=$(podman save --format docker-archive "$IMAGE" 2> /dev/null | gzip -6 | wc -c)

WORK=$(mktemp -d /tmp/spherelet-image-test-XXXXXX)
LOG=$WORK/serve.log
c=$(buildah from "$IMAGE")
cleanup() {
  [[ -n ${run_pid:-} ]] && kill "$run_pid" 2> /dev/null
  buildah rm "$c" > /dev/null 2>&1 || true
  rm -rf "$WORK"
}
trap cleanup EXIT
run() { buildah run --isolation chroot --network host "$@"; }

check "the image runs as the unprivileged user" "$(run "$c" -- id -un)" spherelet
config=$(buildah inspect --type image "$IMAGE")
jq() { /usr/bin/python3 -c "import json,sys; c=json.load(sys.stdin)['Docker']['config']; print($1)" <<< "$config"; }
check "the image exposes 8080" "$(jq '" ".join(c["ExposedPorts"])')" 8080/tcp
check "the image's command" "$(jq '" ".join(c["Entrypoint"] + c["Cmd"])')" \
  "spherelet serve --address 0.0.0.0 --port 8080 --web /usr/share/spherelet/web"

# The image's own command, on a free loopback port instead of 0.0.0.0:8080 (this machine is
# shared; only loopback is used for tests).
PORT=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
mapfile -t cmd < <(jq '"\n".join(c["Entrypoint"] + c["Cmd"])' |
  sed -e "s/^0\.0\.0\.0$/127.0.0.1/" -e "s/^8080$/$PORT/")
started=$(date +%s.%N)
run "$c" -- "${cmd[@]}" > "$WORK/serve.out" 2> "$LOG" &
run_pid=$!
U=http://127.0.0.1:$PORT
for _ in $(seq 600); do
  curl -sf -o /dev/null "$U/healthz" && break
  kill -0 "$run_pid" 2> /dev/null || fail "the server exited at start"
  sleep 0.1
done
ready=$(/usr/bin/python3 -c "print(round($(date +%s.%N) - $started, 1))")
check "/healthz" "$(curl -s "$U/healthz")" ok
info=$(curl -sf "$U/v1/info") || fail "/v1/info failed"
field() { /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)[sys.argv[1]])" "$1" <<< "$info"; }
check "/v1/info: the shape" "$(field shape)" icosahedron
check "/v1/info: the basis" "$(field basis)" lifted-butterfly
check "/v1/info: the level" "$(field level)" 10
curl -sf -D "$WORK/patch.h" -o "$WORK/patch.bin" "$U/v1/patch/07-01201230" || fail "the patch failed"
tr -d '\r' < "$WORK/patch.h" | grep -qi '^content-type: application/x-protobuf' ||
  fail "the patch is not protobuf"
[[ -s $WORK/patch.bin ]] || fail "the patch is empty"
etag=$(tr -d '\r' < "$WORK/patch.h" | awk -F': ' 'tolower($1) == "etag" { print $2 }')
[[ $etag == \"$(field forest_version)-07-01201230\" ]] || fail "the patch's ETag is '$etag'"
echo "ok: the patch 07-01201230 ($(stat -c %s "$WORK/patch.bin") bytes, ETag $etag)"
check "If-None-Match" "$(curl -s -o /dev/null -w '%{http_code}' -H "If-None-Match: $etag" \
  "$U/v1/patch/07-01201230")" 304
web=$(curl -s -o /dev/null -w '%{http_code} %{content_type}' "$U/")
echo "web client at /: $web; files: $(run "$c" -- find /usr/share/spherelet/web -type f | wc -l)"
health=$(jq '" ".join(c["Healthcheck"]["Test"][1:])')
[[ -n $health ]] || fail "no HEALTHCHECK in the image"
hc=$(jq 'c["Healthcheck"]["Test"][-1]' | sed "s|/8080|/$PORT|")
run "$c" -- bash -c "$hc" || fail "the image's HEALTHCHECK fails on a healthy server"
echo "ok: the image's HEALTHCHECK passes"
server_pid=""
for p in $(pgrep -x spherelet || true); do  # the server of this test: the one on $PORT
  [[ $(tr '\0' ' ' < "/proc/$p/cmdline") == *"--port $PORT "* ]] && server_pid=$p
done
[[ -n $server_pid ]] || fail "cannot find the server's process"
rss=$(ps -o rss= -p "$server_pid")
kill -TERM "$server_pid"
wait "$run_pid" || fail "the server did not stop cleanly on SIGTERM"
run_pid=""
echo "ok: SIGTERM stops the server (exit 0)"
echo "PASS: built in ${build_seconds} s; image $((size / 1000000)) MB, $((packed / 1000000)) MB gzipped" \
  "(base bookworm-slim $((base_size / 1000000)) MB, spherelet's layers $(((size - base_size) / 1000000)) MB);" \
  "ready to serve ${ready} s after start; resident ${rss} kB"
