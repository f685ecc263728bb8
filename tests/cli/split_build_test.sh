#!/usr/bin/env bash
# scripts/split-build.sh (GNU parallel) on etopo60: the merged forest is the single build's byte
# for byte and the parts are gone; a part that fails stops it with no forest written. And
# docker/k8s/split-build.yaml parses, with an Indexed Job whose N agrees in every place.
# Usage: split_build_test.sh SPHERELET
set -euo pipefail
spherelet=$1
root=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/spherelet-split-test-XXXXXX)
trap 'rm -rf "$work"' EXIT
options=(--input /usr/share/ferret-vis/data/etopo60.cdf --level 6 --tolerance 40 --max-level 11)
"$spherelet" build "${options[@]}" --output "$work/single.forest" > /dev/null 2>&1
JOBS=2 bash "$root/scripts/split-build.sh" "$spherelet" 3 "$work/split.forest" "${options[@]}" \
  > "$work/out" 2> "$work/err"
cmp "$work/single.forest" "$work/split.forest"
if ls "$work"/split.forest.part-* > /dev/null 2>&1; then
  echo "FAIL: parts left after the merge" >&2
  exit 1
fi
# N beyond the pieces: every part refuses it (exit 2), the merge does not run.
if bash "$root/scripts/split-build.sh" "$spherelet" 400 "$work/bad.forest" "${options[@]}" \
  > "$work/out" 2> "$work/err"; then
  echo "FAIL: a split build whose parts fail succeeded" >&2
  exit 1
fi
grep -q "splits into at most 320 parts" "$work/err"
[ ! -e "$work/bad.forest" ]
python3 - "$root/docker/k8s/split-build.yaml" << 'PY'
import re, sys, yaml
docs = list(yaml.safe_load_all(open(sys.argv[1])))
jobs = {d["metadata"]["name"]: d for d in docs if d["kind"] == "Job"}
parts, merge = jobs["spherelet-parts"]["spec"], jobs["spherelet-merge"]["spec"]
assert parts["completionMode"] == "Indexed"
n = parts["completions"]
assert parts["parallelism"] == n, "one pod per part"
build = parts["template"]["spec"]["containers"][0]["args"][0]
assert f"--part $((JOB_COMPLETION_INDEX + 1))/{n}" in build, build
wait = merge["template"]["spec"]["initContainers"][0]["args"][0]
assert f"part-*-of-{n}" in wait and f"-eq {n}" in wait, wait
run = merge["template"]["spec"]["containers"][0]["args"][0]
assert run.startswith("spherelet merge") and f"part-*-of-{n}" in run, run
out = re.search(r"--output (\S+)", build).group(1)
assert f"{out}.part-*-of-{n}" in run and f"--output {out}" in run, (build, run)
PY
echo "split build: merged = single, bad N refused, k8s manifest consistent"
