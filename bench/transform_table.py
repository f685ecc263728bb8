#!/usr/bin/env python3
"""Turns spherelet_transform_bench's JSON into the Markdown table of docs/benchmarks.md.

    build/release/bench/spherelet_transform_bench --benchmark_format=json > transform.json
    python3 bench/transform_table.py transform.json [pywt.json ...]

With PyWavelets results (bench/pywt_peer.py, run in the same session), adds the ratio of each
basis's analysis rate at icosahedron level 10 to the peer's median analysis rate.
"""
import json
import sys
from collections import defaultdict


def peer_section(rate, peers):
    runs = []
    for p in peers:
        with open(p) as f:
            runs.append(json.load(f))
    a = sorted(r["analysis_samples_per_second"] for r in runs)[len(runs) // 2]
    s = sorted(r["synthesis_samples_per_second"] for r in runs)[len(runs) // 2]
    print(f"### Against the peer: {runs[0]['peer']}, ETOPO5 grid ({runs[0]['samples']:,} samples)\n")
    print(f"Peer: analysis {a / 1e6:.1f} M samples/s, synthesis {s / 1e6:.1f} M samples/s "
          f"(median of {len(runs)} runs, each itself a median).\n")
    print("| basis (icosahedron/10) | analysis M coeff/s | / peer analysis | synthesis M coeff/s | / peer synthesis |")
    print("|---|---:|---:|---:|---:|")
    for name, r in rate.items():
        kind, *rest = name.split("/")
        if kind != "analysis" or rest[1:] != ["icosahedron", "10"]:
            continue
        syn = rate[f"synthesis/{rest[0]}/icosahedron/10"]
        print(f"| {rest[0]} | {r / 1e6:.0f} | {r / a:.2f}x | {syn / 1e6:.0f} | {syn / s:.2f}x |")
    print()


def main(path, peers):
    with open(path) as f:
        data = json.load(f)
    ms = {}
    rate = {}
    for b in data["benchmarks"]:
        # With --benchmark_repetitions, keep the medians only.
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        if b.get("run_type") == "iteration" and b.get("repetitions", 1) > 1:
            continue
        name = b.get("run_name", b["name"]).removesuffix("/real_time")
        if "table_MB" in b:
            print(f"{name}: tables {b['table_MB']:.0f} MB")
        scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
        ms[name] = b["real_time"] * scale
        rate[name] = b.get("items_per_second", 0.0)
    sizes = defaultdict(list)
    for name in ms:
        kind, *rest = name.split("/")
        if kind == "analysis":
            basis, shape, level = rest
            sizes[(shape, level)].append(basis)
    ctx = data["context"]
    caches = ", ".join(f"{c['size'] // 1024} KiB L{c['level']}" for c in ctx.get("caches", []))
    print(f"Machine: {ctx.get('num_cpus')} CPUs at {ctx.get('mhz_per_cpu')} MHz"
          f"{', caches ' + caches if caches else ''}; one thread; {ctx.get('date')}.\n")
    for (shape, level), bases in sizes.items():
        where = f"{shape}/{level}"
        band = ms[f"bandwidth/{where}"]
        linear = ms[f"analysis/linear/{where}"]
        print(f"### {shape} to level {level}\n")
        print(f"Bandwidth reference (one read+write pass per level over the vertex array): "
              f"{band:.3f} ms, {rate[f'bandwidth/{where}'] / 1e6:.0f} M vertices/s.\n")
        print("| basis | analysis ms | synthesis ms | analysis M coeff/s | analysis / bandwidth | analysis / linear |")
        print("|---|---:|---:|---:|---:|---:|")
        for basis in bases:
            a = ms[f"analysis/{basis}/{where}"]
            s = ms[f"synthesis/{basis}/{where}"]
            r = rate[f"analysis/{basis}/{where}"] / 1e6
            print(f"| {basis} | {a:.3f} | {s:.3f} | {r:.0f} | {a / band:.1f}x | {a / linear:.2f}x |")
        print()
        setup = f"setup/{where}/iterations:3"
        if setup in ms:
            print(f"Building the forest: {ms[setup]:.0f} ms.\n")
    if peers:
        peer_section(rate, peers)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
