#!/usr/bin/env python3
"""Turns spherelet_transform_bench's JSON into the Markdown table of docs/benchmarks.md.

    build/release/bench/spherelet_transform_bench --benchmark_format=json > transform.json
    python3 bench/transform_table.py transform.json
"""
import json
import sys
from collections import defaultdict


def main(path):
    with open(path) as f:
        data = json.load(f)
    ms = {}
    rate = {}
    for b in data["benchmarks"]:
        name = b["name"].removesuffix("/real_time")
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
    print(f"Machine: {ctx.get('num_cpus')} CPUs at {ctx.get('mhz_per_cpu')} MHz, "
          f"caches {', '.join(str(c['size'] // 1024) + ' KiB L' + str(c['level']) for c in ctx.get('caches', []))}; "
          f"one thread; {ctx.get('date')}.\n")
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


if __name__ == "__main__":
    main(sys.argv[1])
