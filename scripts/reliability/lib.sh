# Sourced by the reliability scripts (docs/reliability.md): the binary, a small real forest from
# Debian's etopo60, and a `spherelet serve` on an ephemeral loopback port. Loopback only.
BIN=${BIN:-build/ci/cli/spherelet}
PY=/usr/bin/python3
ETOPO60='NETCDF:"/usr/share/ferret-vis/data/etopo60.cdf":ROSE'
WORK=${WORK:-$(mktemp -d /tmp/spherelet-reliability-XXXXXX)}
mkdir -p "$WORK"
[[ -x $BIN ]] || { echo "no $BIN: build the ci preset first" >&2; exit 1; }

# The 1-degree earth to icosahedron level 7, patches of two levels (patch levels 0, 1, 3, 5).
small_forest() {
  local path=${1:-$WORK/etopo60-7.forest}
  [[ -f $path ]] || "$BIN" build --input "$ETOPO60" --output "$path" --level 7 --band 2 \
    --quantum 0.5 > "$WORK/build.log" 2>&1 || { cat "$WORK/build.log" >&2; exit 1; }
  echo "$path"
}

# start_server FOREST [ARGS...]: sets SERVER_PID and PORT once the server says it is serving.
# With SERVE_NOFILE=N the server starts with a soft open-file limit of N (its hard limit kept).
start_server() {
  local out
  out=$(mktemp "$WORK/serve-XXXXXX")
  # shellcheck disable=SC2016
  bash -c '[[ -z ${SERVE_NOFILE:-} ]] || ulimit -S -n "$SERVE_NOFILE"; exec "$@"' _ \
    "$BIN" serve --forest "$1" --port 0 --quiet "${@:2}" > "$out" 2> "$out.err" &
  SERVER_PID=$!
  for _ in $(seq 200); do
    grep -q serving "$out" && break
    kill -0 "$SERVER_PID" 2> /dev/null || break
    sleep 0.05
  done
  PORT=$(sed -n 's/.*127\.0\.0\.1:\([0-9]*\).*/\1/p' "$out")
  [[ -n $PORT ]] || { echo "the server did not start:" >&2; cat "$out.err" >&2; exit 1; }
}

# stop_server: SIGTERM, and the exit status of the server.
stop_server() {
  kill -TERM "$SERVER_PID" 2> /dev/null || true
  local rc=0
  wait "$SERVER_PID" || rc=$?
  return $rc
}

# wrk's Lua script over patch names of the small forest (level 5, a patch level).
patches_lua() {
  $PY - "$WORK/names.txt" << 'PY'
import random, sys
r = random.Random(1)
with open(sys.argv[1], "w") as f:
    for _ in range(1000):
        f.write("%02d-%s\n" % (r.randrange(20), "".join(str(r.randrange(4)) for _ in range(5))))
PY
  cat > "$WORK/patches.lua" << LUA
local names = {}
for line in io.lines("$WORK/names.txt") do names[#names+1] = line end
local i = 0
request = function()
  i = i + 1
  return wrk.format("GET", "/v1/patch/" .. names[(i % #names) + 1])
end
LUA
  echo "$WORK/patches.lua"
}
