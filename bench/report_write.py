#!/usr/bin/python3
"""Writes bench/REPORT.md and its plots from the raw results of one bench/run-all run.

    report_write.py OUT REPORT.md PLOT_DIR

Every figure in the report is read from OUT (written by bench/run-all in the same run); this
script measures nothing itself. The prose that explains a loss is chosen by the measured verdict.
"""
import csv
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SECTION = {}


def read_env(path):
    env = {}
    with open(path) as f:
        for line in f:
            k, _, v = line.rstrip("\n").partition("=")
            env[k] = v
    return env


def read_json(path):
    with open(path) as f:
        return json.load(f)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def median(xs):
    xs = sorted(xs)
    return xs[len(xs) // 2] if len(xs) % 2 else 0.5 * (xs[len(xs) // 2 - 1] + xs[len(xs) // 2])


def fmt_rate(x):
    return f"{x / 1e6:.1f}" if x < 1e8 else f"{x / 1e6:.0f}"


def spherelet_rates(path):
    """name -> (ms, items/s), medians where repetitions were run."""
    out = {}
    for b in read_json(path)["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        if b.get("run_type") == "iteration" and b.get("repetitions", 1) > 1:
            continue
        name = b.get("run_name", b["name"]).removesuffix("/real_time")
        scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
        # items/s is by real time; the CPU-time rate is kept beside it for a loaded machine.
        cpu = b["cpu_time"] * scale
        items = b.get("items_per_second", 0.0) * b["real_time"] * scale
        out[name] = (b["real_time"] * scale, b.get("items_per_second", 0.0),
                     items / cpu if cpu > 0 else 0.0)
    return out


# ---------------------------------------------------------------- transforms

def transforms(out, plots, md):
    rates = spherelet_rates(f"{out}/transform.json")
    peers = {}
    for w in ["haar", "bior2.2", "bior4.4"]:
        runs = [read_json(f"{out}/pywt-{w}-before.json")]
        if os.path.exists(f"{out}/pywt-{w}-after.json"):
            runs.append(read_json(f"{out}/pywt-{w}-after.json"))
        peers[f"PyWavelets {w}"] = (
            runs[0]["peer"], runs[0]["samples"],
            median([r["analysis_samples_per_second"] for r in runs]),
            median([r["synthesis_samples_per_second"] for r in runs]), len(runs))
    for name in sorted(os.listdir(out)):
        m = re.fullmatch(r"healpy-time-(\d+)\.json", name)
        if m:
            r = read_json(f"{out}/{name}")
            peers[f"healpy nside {m.group(1)}"] = (
                r["peer"], r["samples"], r["analysis_samples_per_second"],
                r["synthesis_samples_per_second"], 1)
    bior = peers["PyWavelets bior2.2"]
    where = "icosahedron/10"
    band = rates.get(f"bandwidth/{where}")
    md.append("## Transforms\n")
    md.append("Samples (or coefficients) per second of one full analysis (fine to coarse) and one "
              "full synthesis, one thread. spherelet: `spherelet_transform_bench` on the "
              "icosahedron to level 10 (10,485,762 vertices; face bases 20,971,520 faces + roots), "
              "smooth test data, each figure the median of its repetitions. PyWavelets: "
              "`wavedec2`/`waverec2`, periodization, to its maximum level, on the ETOPO5 grid "
              "(2161 x 4320 = 9,335,520 samples), median of its runs, run before and after "
              "spherelet (bior2.2 both times). healpy: `map2alm` (iter=0, one pass) and `alm2map` "
              "at lmax = 3 nside - 1 on a HEALPix map, per pixel. The bandwidth reference is one "
              "read+write pass over the vertex array per level (from cache: it is the fastest "
              "conceivable pass over the same data, not DRAM bandwidth).\n")
    md.append("Rates are by elapsed (wall) time, as the peers are timed; on a loaded machine a "
              "process gets only part of a core, so spherelet's rate by its own CPU time is given "
              "beside it (PyWavelets' and healpy's would rise likewise).\n")
    md.append("| what | analysis M samples/s | synthesis M samples/s | analysis / bior2.2 "
              "| analysis time / bandwidth pass | analysis M/s by CPU time |")
    md.append("|---|---:|---:|---:|---:|---:|")
    bars = []
    if band:
        md.append(f"| bandwidth reference, icosahedron/10 | {fmt_rate(band[1])} | | "
                  f"{band[1] / bior[2]:.1f}x | 1.0x | {fmt_rate(band[2])} |")
    for name, (ms, rate, cpu_rate) in rates.items():
        kind, *rest = name.split("/")
        if kind != "analysis" or "/".join(rest[1:]) != where:
            continue
        syn = rates.get(f"synthesis/{rest[0]}/{where}", (0, 0))[1]
        ratio = f"{ms / band[0]:.1f}x" if band else ""
        md.append(f"| spherelet {rest[0]} | {fmt_rate(rate)} | {fmt_rate(syn)} | "
                  f"{rate / bior[2]:.2f}x | {ratio} | {fmt_rate(cpu_rate)} |")
        bars.append((f"spherelet {rest[0]}", rate, syn))
    for label, (peer, n, a, s, runs) in peers.items():
        md.append(f"| {label} ({n:,} samples) | {fmt_rate(a)} | {fmt_rate(s)} | "
                  f"{a / bior[2]:.2f}x | | |")
        bars.append((label, a, s))
    md.append("")
    goal = rates.get(f"analysis/lifted-butterfly/{where}")
    if goal:
        ratio = goal[1] / bior[2]
        met = ratio >= 1.5
        SECTION["transform_goal"] = (ratio, met)
        md.append(f"**Goal** (lifted Butterfly analysis at icosahedron level 10 >= 1.5x PyWavelets "
                  f"bior2.2's samples/s): {ratio:.2f}x, **{'met' if met else 'not met'}**.\n")
    tetra = {k: v for k, v in rates.items() if k.endswith("tetrahedron/9")}
    if tetra:
        lb = tetra.get("analysis/lifted-butterfly/tetrahedron/9")
        bw = tetra.get("bandwidth/tetrahedron/9")
        if lb and bw:
            md.append(f"At the paper's Table 2 size (tetrahedron level 9), lifted Butterfly analysis "
                      f"takes {lb[0]:.2f} ms (the paper: 10.64 s on a 1995 workstation), "
                      f"{lb[0] / bw[0]:.0f}x the bandwidth pass.\n")
    fig, ax = plt.subplots(figsize=(9, 0.35 * len(bars) + 1.5))
    y = range(len(bars))
    ax.barh([i + 0.2 for i in y], [b[1] / 1e6 for b in bars], 0.4, label="analysis")
    ax.barh([i - 0.2 for i in y], [b[2] / 1e6 for b in bars], 0.4, label="synthesis")
    ax.set_yticks(list(y), [b[0] for b in bars])
    ax.set_xscale("log")
    ax.set_xlabel("M samples per second (one thread, log scale)")
    ax.invert_yaxis()
    ax.legend()
    fig.tight_layout()
    fig.savefig(f"{plots}/transforms.png", dpi=110)
    plt.close(fig)
    md.append(f"![transforms]({os.path.basename(plots)}/transforms.png)\n")


# ---------------------------------------------------------------- fidelity

def loglog_at(points, x_key, y_key, y):
    """x on the curve where y_key == y, interpolated in log-log; None outside the curve's range."""
    pts = sorted((float(p[y_key]), float(p[x_key])) for p in points
                 if p[x_key] not in ("", None) and float(p[y_key]) > 0 and float(p[x_key]) > 0)
    for (y0, x0), (y1, x1) in zip(pts, pts[1:]):
        # Only between points measured close together: across a gap of more than 8x in x (the
        # level-11 curve's jump from 2^-14 to everything kept) a straight log-log line says
        # nothing.
        if y0 <= y <= y1 and max(x0, x1) <= 8 * min(x0, x1):
            if y1 == y0:
                return min(x0, x1)
            t = (math.log(y) - math.log(y0)) / (math.log(y1) - math.log(y0))
            return math.exp(math.log(x0) + t * (math.log(x1) - math.log(x0)))
    return None


def fidelity(out, plots, md, env):
    sp = []
    # The default level's files first (fidelity-spherelet.csv, then -deep, -more), -11 last.
    names = [n for n in os.listdir(out) if re.fullmatch(r"fidelity-spherelet.*\.csv", n)]
    for name in sorted(names, key=lambda n: (n.endswith("-11.csv"), len(n), n)):
        if True:
            sp += read_csv(f"{out}/{name}")
    for r in sp:
        r["basis"] = f"{r['basis']} L{r['level']}"
    # Curves run from few coefficients to many, whichever invocation measured a point.
    order = list(dict.fromkeys(r["basis"] for r in sp))
    sp.sort(key=lambda r: (order.index(r["basis"]), int(r["coefficients"])))
    zfp = read_csv(f"{out}/fidelity-zfp.csv")
    pw = read_csv(f"{out}/fidelity-pywt.csv")
    hp = read_csv(f"{out}/fidelity-healpy.csv")
    bases = list(dict.fromkeys(r["basis"] for r in sp))
    level = env["fidelity_level"]
    md.append("## Fidelity against the grid\n")
    md.append(f"Every error is measured at the {env['grid'].upper()} grid's own samples, weighted "
              "by cos(latitude): relative l1 = sum w|f-g| / sum w|f|, relative l2 = "
              "sqrt(sum w(f-g)^2 / sum w f^2), max = max |f-g| (metres). spherelet "
              f"(`spherelet_fidelity_bench`, bench/fidelity.cpp): the grid sampled bilinearly at the "
              f"icosahedron's level-{level} vertices (L{level}; L11 where shown: one level finer), "
              "analysed, thresholded by section 5's rule at eps = 2^-i (2^-30: everything kept, the "
              "expansion's floor; the L11 curve is measured to 2^-14 and at everything kept, the "
              "plotted line between those two is not data), the kept gammas quantized to whole metres as `spherelet build` does, "
              "synthesised and evaluated at the grid samples (gnomonic linear interpolation on the "
              "finest triangles). Its coefficients: the non-zero quantized gammas plus the roots; "
              "its bytes: the gammas packed as the forest file packs them (zero runs + zigzag "
              "varints), plus 8 per root. ZFP: `zfpy.compress_numpy` of the float64 grid in "
              "fixed-accuracy mode, bytes = the compressed stream. Spherical harmonics: the grid "
              "sampled bilinearly onto HEALPix pixels, `healpy.map2alm` (iter=1) to lmax = 3 nside "
              "- 1, band-limited to lmax, `alm2map` and healpy's bilinear interpolation back to "
              "the grid samples; coefficients = (lmax+1)^2 real numbers. PyWavelets: bior4.4 "
              "`wavedec2` (periodization) of the grid, keeping the N largest coefficients by "
              "magnitude, `waverec2`.\n")
    md.append("| method | setting | coefficients | bytes | rel. l1 | rel. l2 | max m | rms m |")
    md.append("|---|---|---:|---:|---:|---:|---:|---:|")
    for r in sp:
        eps = "all" if r["exponent"] == "30" else f"eps 2^-{r['exponent']}"
        md.append(f"| spherelet {r['basis']} | {eps} | {int(r['coefficients']):,} "
                  f"| {int(r['bytes']):,} | {float(r['relative_l1']):.3g} | "
                  f"{float(r['relative_l2']):.3g} | {float(r['max_abs']):.0f} | "
                  f"{float(r['rms']):.1f} |")
    for rows in (zfp, hp, pw):
        for r in rows:
            c = f"{int(r['coefficients']):,}" if r["coefficients"] else ""
            b = f"{int(r['bytes']):,}" if r["bytes"] else ""
            md.append(f"| {r['peer']} | {r['setting']} | {c} | {b} | "
                      f"{float(r['relative_l1']):.3g} | {float(r['relative_l2']):.3g} | "
                      f"{float(r['max_abs']):.0f} | {float(r['rms']):.1f} |")
    md.append("")

    # Plots: error against coefficients (l1, l2) and against bytes (l2, max).
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for ax, key in zip(axes, ["relative_l1", "relative_l2"]):
        for b in bases:
            rows = [r for r in sp if r["basis"] == b]
            ax.plot([int(r["coefficients"]) for r in rows], [float(r[key]) for r in rows], "o-",
                    label=f"spherelet {b}", ms=3)
        ax.plot([int(r["coefficients"]) for r in hp], [float(r[key]) for r in hp], "s--",
                label="spherical harmonics (healpy)", ms=4)
        ax.plot([int(r["coefficients"]) for r in pw], [float(r[key]) for r in pw], "^--",
                label="PyWavelets bior4.4, N largest", ms=4)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("coefficients kept")
        ax.set_ylabel(key.replace("_", " "))
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{plots}/fidelity-coefficients.png", dpi=110)
    plt.close(fig)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for ax, key in zip(axes, ["relative_l2", "max_abs"]):
        for b in bases:
            rows = [r for r in sp if r["basis"] == b]
            ax.plot([int(r["bytes"]) for r in rows], [float(r[key]) for r in rows], "o-",
                    label=f"spherelet {b}", ms=3)
        ax.plot([int(r["bytes"]) for r in zfp], [float(r[key]) for r in zfp], "s--",
                label="ZFP fixed accuracy", ms=4)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("bytes")
        ax.set_ylabel(key.replace("_", " ") + (" (m)" if key == "max_abs" else ""))
        ax.grid(True, which="both", alpha=0.3)
    axes[0].axhline(2e-3, color="grey", lw=0.8, ls=":")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{plots}/fidelity-bytes.png", dpi=110)
    plt.close(fig)
    md.append(f"![error against coefficients]({os.path.basename(plots)}/fidelity-coefficients.png)\n")
    md.append(f"![error against bytes]({os.path.basename(plots)}/fidelity-bytes.png)\n")

    # Goals, at the peers' own points: what spherelet needs for the same error.
    best = {}
    floor = {}
    for key in ["relative_l1", "relative_l2"]:
        floor[key] = min(float(r[key]) for r in sp if r["level"] == level)
    best_floor = {k: min(float(r[k]) for r in sp) for k in ["relative_l1", "relative_l2"]}
    md.append("### Goals at equal error\n")
    md.append("For each peer point, the coefficients (or bytes) spherelet needs for the same error, "
              "interpolated log-log along each basis's curve between neighbouring points at most 8x "
              "apart; the best basis is named. A blank means no spherelet curve of this run "
              "reaches that error (or none was measured densely enough there) (the finest, unthresholded "
              f"level-{level} expansion stops at relative l1 {floor['relative_l1']:.3g}, relative l2 "
              f"{floor['relative_l2']:.3g}; the finest of the run at {best_floor['relative_l1']:.3g} "
              f"and {best_floor['relative_l2']:.3g}: the icosahedron's vertices cannot hold "
              "everything in the grid).\n")
    md.append("| peer point | error | peer coefficients | spherelet best basis | spherelet "
              "coefficients | spherelet / peer |")
    md.append("|---|---|---:|---|---:|---:|")
    verdict_coeff = []
    for rows in (pw, hp):
        for r in rows:
            for key in ["relative_l1", "relative_l2"]:
                e = float(r[key])
                cands = [(loglog_at([s for s in sp if s["basis"] == b], "coefficients", key, e), b)
                         for b in bases]
                cands = [c for c in cands if c[0] is not None]
                n = int(r["coefficients"])
                if cands:
                    x, b = min(cands)
                    verdict_coeff.append(x < n)
                    md.append(f"| {r['peer']} {r['setting']} | {key.replace('_', ' ')} {e:.3g} | "
                              f"{n:,} | {b} | {x:,.0f} | {x / n:.2f} |")
                else:
                    verdict_coeff.append(None)
                    md.append(f"| {r['peer']} {r['setting']} | {key.replace('_', ' ')} {e:.3g} | "
                              f"{n:,} | | | |")
    md.append("")
    md.append("ZFP points with relative l2 >= 2e-3; issue 8's tolerances stop at 500 m, the "
              "coarser ones are added to show where the two curves meet.\n")
    md.append("| ZFP point | relative l2 | ZFP bytes | spherelet best basis | spherelet bytes | "
              "spherelet / ZFP |")
    md.append("|---|---:|---:|---|---:|---:|")
    verdict_bytes = []
    for r in zfp:
        e = float(r["relative_l2"])
        if e < 2e-3:
            continue
        cands = [(loglog_at([s for s in sp if s["basis"] == b], "bytes", "relative_l2", e), b)
                 for b in bases]
        cands = [c for c in cands if c[0] is not None]
        n = int(r["bytes"])
        if cands:
            x, b = min(cands)
            verdict_bytes.append(x < n)
            md.append(f"| {r['setting']} | {e:.3g} | {n:,} | {b} | {x:,.0f} | {x / n:.2f} |")
        else:
            verdict_bytes.append(None)
            md.append(f"| {r['setting']} | {e:.3g} | {n:,} | | | |")
    md.append("")
    met_c = all(v is True for v in verdict_coeff)
    met_b = bool(verdict_bytes) and all(v is True for v in verdict_bytes)
    wins_c = sum(v is True for v in verdict_coeff)
    loses_c = sum(v is False for v in verdict_coeff)
    none_c = sum(v is None for v in verdict_coeff)
    md.append(f"**Goal** (fewer coefficients than both the planar wavelets and spherical harmonics "
              f"at equal relative l1 and l2): **{'met' if met_c else 'not met'}**; spherelet needs "
              f"fewer at {wins_c} of {len(verdict_coeff)} peer points, more at {loses_c}, and does "
              f"not reach the error at {none_c}.\n")
    wins_b = sum(v is True for v in verdict_bytes)
    none_b = sum(v is None for v in verdict_bytes)
    md.append(f"**Goal** (fewer bytes than ZFP at equal relative l2 wherever relative l2 >= 2e-3): "
              f"**{'met' if met_b else 'not met'}**; fewer bytes at {wins_b} of "
              f"{len(verdict_bytes)} ZFP points in that range, more at "
              f"{sum(v is False for v in verdict_bytes)}, out of reach at {none_b}.\n")
    SECTION["fidelity"] = dict(met_c=met_c, met_b=met_b, floor=floor, level=level,
                               best_floor=best_floor,
                               loses_c=loses_c, none_c=none_c, none_b=none_b,
                               loses_b=sum(v is False for v in verdict_bytes))


# ---------------------------------------------------------------- serving

def serving(out, md):
    text = open(f"{out}/serve.txt").read()
    md.append("## Serving\n")
    md.append("`bash bench/run-serve-vs-nginx.sh FOREST` on the served earth (ETOPO5, icosahedron "
              "level 10, lifted Butterfly, two levels per patch, gammas in steps of 16 m, refined "
              "to 50 m): spherelet serve "
              "and nginx (one worker each) serving the same 1,000 patch bodies of the deepest "
              "patch level (nginx from static files), `wrk -t1 -c64 -d8s` on loopback, then a "
              "10 x 10 degree region stream at E = 50 m with curl. Its output, verbatim:\n")
    md.append("```\n" + text.strip() + "\n```\n")
    if os.path.exists(f"{out}/build.txt"):
        md.append("The forest was built in the same run by `spherelet build --band 2 "
                  "--tolerance 50 --quantum 16`:\n")
        md.append("```\n" + open(f"{out}/build.txt").read().strip() + "\n```\n")
    rows = []
    for who in ["nginx", "spherelet"]:
        path = f"{out}/wrk-{who}.txt"
        if not os.path.exists(path):
            continue
        wrk = open(path).read()
        lat = dict(re.findall(r"^\s+(50|75|90|99)%\s+(\S+)", wrk, re.M))
        rps = re.search(r"Requests/sec:\s+(\S+)", wrk)
        rows.append(f"| {who} | {float(rps.group(1)):,.0f} | {lat.get('50', '')} | "
                    f"{lat.get('99', '')} |")
    if rows:
        md.append("| server (one worker) | requests/s | p50 | p99 |")
        md.append("|---|---:|---:|---:|")
        md.extend(rows)
        md.append("")
    m = re.search(r"ratio spherelet/nginx: ([\d.]+)", text)
    if m:
        SECTION["serve_ratio"] = float(m.group(1))


# ---------------------------------------------------------------- streaming

PATHS = [("streaming.jsonl", "Mount Everest (28 N, 86.9 E)"),
         ("streaming-trench.jsonl", "the Mariana trench (11.35 N, 142.2 E)"),
         ("streaming-polar.jsonl", "northern Greenland (80 N, 40 W)")]


def stream_table(steps, md):
    md.append("| step | view (W,S,E,N) | E m | spherelet bytes | Cesium bytes (tiles, levels) | "
              "spherelet / Cesium | so far: spherelet / Cesium | max err vs grid m: spherelet / "
              "Cesium | rms: spherelet / Cesium |")
    md.append("|---:|---|---:|---:|---:|---:|---:|---:|---:|")
    for s in steps:
        v = ",".join(f"{c:g}" for c in s["bbox"])
        ratio = f"{s['spherelet_bytes'] / s['cesium_bytes']:.2f}" if s["cesium_bytes"] else "-"
        so_far = s["spherelet_bytes_so_far"] / s["cesium_bytes_so_far"]
        lv = s["cesium_levels"]
        md.append(f"| {s['step']} | {v} | {s['max_error']:.0f} | {s['spherelet_bytes']:,} | "
                  f"{s['cesium_bytes']:,} ({s['cesium_tiles']}, {lv[0]}-{lv[1]}) | {ratio} | "
                  f"{so_far:.2f} | "
                  f"{s['spherelet_max_error_vs_grid']:.0f} / {s['cesium_max_error_vs_grid']:.0f} | "
                  f"{s['spherelet_rms_vs_grid']:.1f} / {s['cesium_rms_vs_grid']:.1f} |")
    tot_s = sum(s["spherelet_bytes"] for s in steps)
    tot_c = sum(s["cesium_bytes"] for s in steps)
    md.append(f"| all | | | {tot_s:,} | {tot_c:,} | {tot_s / tot_c:.2f} | | | |\n")
    return tot_s, tot_c


def maps(out, md):
    """Issue 17's section: bench/run-map-tiles.sh's own Markdown, as it printed it."""
    md.append("## Maps that do not speak wavelets\n")
    md.append("`bash bench/run-map-tiles.sh FOREST` on the served earth: Terrarium tiles synthesised "
              "and encoded without HTTP (CPU per tile along the zoom path to Mount Everest, each "
              "iteration the next tile east, none cached), `ForestService::elevations` on batches of "
              "10,000 points, tiles from spherelet's tile cache against nginx serving the same PNGs, "
              "and the Terrarium pyramid made by GDAL against spherelet's.\n")
    md.append(open(f"{out}/map-tiles.md").read().strip() + "\n")


def streaming(out, plots, md):
    md.append("## Streaming a zoom\n")
    md.append("`bench/report_streaming.py`: zooms from the whole globe to 1 x 1 degree, each view "
              "half the width of the one before; the error bound of a view is its width over 2,048 "
              "pixels. spherelet: one `/v1/region?bbox=..&max_error=E_k&have=E_(k-1)&deep=1` request "
              "per view on the served earth (refined to 50 m), gzip accepted, bytes as received. "
              "Cesium-style: the geographic tiling scheme, 65 x 65 int16 posts per tile (bilinear "
              "from the grid, rounded to metres) gzipped, refined from level 0 while a tile's own "
              "max error against the grid exceeds E, every visited tile fetched once (parents "
              "first, later views reuse the cache). Both surfaces are then compared with the grid "
              "at the same (up to 400) grid samples of the view: spherelet through "
              "`/v1/elevation` at the same E. 'So far': bytes fetched up to and with the step.\n")
    paths = []
    for name, where in PATHS:
        path = f"{out}/{name}"
        if not os.path.exists(path):
            continue
        steps = [json.loads(line) for line in open(path) if line.strip()]
        md.append(f"### Around {where}\n")
        tot_s, tot_c = stream_table(steps, md)
        paths.append((where, steps, tot_s, tot_c))
    where, steps, tot_s, tot_c = paths[0]
    ratio = tot_s / tot_c
    worst = max(x["spherelet_bytes_so_far"] / x["cesium_bytes_so_far"] for _, st, _, _ in paths
                for x in st)
    met = all(ts <= 0.5 * tc for _, _, ts, tc in paths)
    SECTION["stream"] = (ratio, met, tot_s, tot_c)
    SECTION["stream_paths"] = [(w, ts / tc) for w, _, ts, tc in paths]
    SECTION["stream_worst_so_far"] = worst
    SECTION["stream_steps"] = steps
    md.append("**Goal** (at most half the bytes over each zoom): " +
              ", ".join(f"{w}: {ts / tc:.2f}" for w, _, ts, tc in paths) +
              f" of Cesium's, **{'met' if met else 'not met'}**; the bytes so far reach "
              f"{worst:.2f}x Cesium's at worst.\n")
    fig, ax = plt.subplots(figsize=(9, 4))
    x = [s["step"] for s in steps]
    ax.bar([i - 0.2 for i in x], [s["spherelet_bytes"] for s in steps], 0.4, label="spherelet")
    ax.bar([i + 0.2 for i in x], [s["cesium_bytes"] for s in steps], 0.4,
           label="Cesium-style heightmap tiles")
    ax.set_yscale("log")
    ax.set_xlabel(f"zoom step around {where} (0 = globe, last = 1 x 1 degree)")
    ax.set_ylabel("bytes fetched at the step")
    ax.legend()
    fig.tight_layout()
    fig.savefig(f"{plots}/streaming.png", dpi=110)
    plt.close(fig)
    md.append(f"![streaming]({os.path.basename(plots)}/streaming.png)\n")


# ---------------------------------------------------------------- the whole

def main(out, report, plots):
    os.makedirs(plots, exist_ok=True)
    env = read_env(f"{out}/machine.env")
    body = []
    transforms(out, plots, body)
    fidelity(out, plots, body, env)
    serving(out, body)
    SECTION["rep_max"] = read_json(f"{out}/forest-info.json")["representation_error"]["max"]
    streaming(out, plots, body)
    maps(out, body)
    md = ["# spherelet against its peers\n"]
    md.append("Generated by `bash bench/run-all` (issue 8) from one run; every figure below was "
              "measured in that run. Raw results and the exact commands, in order, are in the "
              "run's output folder (`build/report-run/`, `commands.log`); they are repeated at the "
              "end of this page.\n")
    loaded = float(env["load_before"].split()[0]) > 1.0 or float(env["load_after"].split()[0]) > 1.0
    md.append(f"- Machine: {env['cpu']}, {env['cores']} cores, {env['memory_gib']} GiB; "
              f"{env['os']}; {env['compiler']}.")
    md.append(f"- Load average (1, 5, 15 min) before the run {env['load_before']}, after "
              f"{env['load_after']}" + (": **the machine was not idle** (a load above 1 "
                                       "before or after; the run's own serving test loads both "
                                       "cores); absolute times drift, quote the ratios, which "
                                       "compare runs made side by side." if loaded else "."))
    md.append(f"- spherelet commit {env['commit']}, {env['date']}.")
    md.append("- Peers (Debian packages): " + ", ".join(
        f"{k[4:]} {v}" for k, v in env.items() if k.startswith("pkg_")) + ".")
    if env.get("quick") == "1":
        md.append("- **Quick run** (`--quick`): small grid and levels, for development only.")
    md.append("")
    md.append(summary())
    md.extend(body)
    md.append(losses(env))
    md.append("## Commands of this run\n")
    md.append("```\n" + open(f"{out}/commands.log").read().strip() + "\n```\n")
    with open(report, "w") as f:
        f.write("\n".join(md))


def summary():
    lines = ["## Summary\n", "| goal | measured | met? |", "|---|---|---|"]
    if "transform_goal" in SECTION:
        r, met = SECTION["transform_goal"]
        lines.append(f"| lifted Butterfly analysis >= 1.5x PyWavelets bior2.2 samples/s | {r:.2f}x | "
                     f"{'yes' if met else '**no**'} |")
    f = SECTION["fidelity"]
    lines.append(f"| fewer coefficients than planar wavelets and spherical harmonics at equal l1, l2 "
                 f"| more at {f['loses_c']} peer points, out of reach at {f['none_c']} | "
                 f"{'yes' if f['met_c'] else '**no**'} |")
    lines.append(f"| fewer bytes than ZFP at equal relative l2 >= 2e-3 | more at {f['loses_b']} ZFP "
                 f"points, out of reach at {f['none_b']} | {'yes' if f['met_b'] else '**no**'} |")
    if "serve_ratio" in SECTION:
        lines.append(f"| serving patch requests/s against nginx (no numeric goal in issue 8) | "
                     f"{SECTION['serve_ratio']:.2f}x nginx | |")
    r, met, ts, tc = SECTION["stream"]
    others = "; ".join(f"{w}: {q:.2f}" for w, q in SECTION["stream_paths"][1:])
    lines.append(f"| zoom globe -> 1 x 1 degree in at most half Cesium-style tiles' bytes | "
                 f"{r:.2f} at Everest ({ts:,} B against {tc:,} B)" +
                 (f"; {others}" if others else "") + f" | {'yes' if met else '**no**'} |")
    return "\n".join(lines) + "\n"


def losses(env):
    """Where spherelet loses: one paragraph per goal not met, with the measured figures."""
    out = ["## Where spherelet loses, and why\n"]
    any_loss = False
    if "transform_goal" in SECTION and not SECTION["transform_goal"][1]:
        any_loss = True
        out.append(f"- **Transform speed**: lifted Butterfly analysis ran at "
                   f"{SECTION['transform_goal'][0]:.2f}x bior2.2. Each vertex gathers 8 stencil "
                   "sites from index arrays plus the lifting's two read-modify-writes; PyWavelets "
                   "streams contiguous rows (docs/benchmarks.md).")
    f = SECTION["fidelity"]
    if not f["met_c"]:
        any_loss = True
        out.append(
            f"- **Coefficients at equal error**: where spherelet needs more coefficients, or cannot "
            f"reach the peer's error at all, the cause is the sampling, not the basis: the "
            f"expansion starts from the grid bilinearly sampled at the icosahedron's level-"
            f"{f['level']} vertices, so its finest (unthresholded) expansion already differs from "
            f"the grid by relative l1 {f['floor']['relative_l1']:.3g} / l2 "
            f"{f['floor']['relative_l2']:.3g}. The planar wavelets and the spherical harmonics "
            "are computed on the grid (or a finer HEALPix map) itself, so at their finest settings "
            "they reproduce detail the icosahedron never holds; near its floor spherelet's curve "
            "flattens while theirs keeps falling, which is where the ratios above turn against "
            "it. Elsewhere (far from the floor) spherelet needs fewer: the ratio column. One level "
            f"finer moves the floor to relative l1 {f['best_floor']['relative_l1']:.3g} / l2 "
            f"{f['best_floor']['relative_l2']:.3g} (the L11 rows, 42 M vertices, about 6 GB to "
            "compute). What would change it: a level-11 forest for the earth (4x the memory and "
            "build time), or a shape whose finest vertices include the grid's own samples.")
    if not f["met_b"]:
        any_loss = True
        out.append(
            f"- **Bytes against ZFP**: ZFP compresses the grid's own samples, so it reaches any "
            f"error down to its tolerance; spherelet's level-{f['level']} representation cannot go "
            f"below relative l2 {f['floor']['relative_l2']:.3g}, so every ZFP point between 2e-3 "
            "and that floor is out of reach. Where both reach the same error, the ratio is in the "
            "table. spherelet's bytes are the packed whole-metre gammas, not entropy coded beyond "
            "zigzag varints and zero runs. What would change it: a finer level, and an entropy coder "
            "(e.g. zstd or an adaptive arithmetic coder over the varints) in the forest file. "
            "Even everything kept at level 11 (the L11 'all' row) does not reach ZFP's 500 m "
            "point.")
    r, met, ts, tc = SECTION["stream"]
    st = SECTION["stream_steps"]
    first = st[0]
    if not met:
        any_loss = True
        out.append(
            f"- **Streaming**: the Everest zoom cost {ts:,} bytes against {tc:,} ({r:.2f} of "
            f"Cesium's); on the three paths the bytes so far reach "
            f"{SECTION['stream_worst_so_far']:.2f}x Cesium's at worst, at the continental steps. "
            "The globe view took "
            f"{first['spherelet_bytes']:,} bytes against {first['cesium_bytes']:,}. The region "
            "rule sends a patch where its stop bound (against the source: the vertex term at the "
            "vertices a client draws plus the flat triangles' error, error_bound.h, "
            "source_bound.h) exceeds E, 2.7-3.3x the actual truncation error, and with each chosen "
            "patch its closure, the patches of its level whose wavelets reach it (`closure_rings`: "
            "7 for lifted Butterfly, 1 for Linear), ten times the chosen ones at E = 10 km. Linear "
            "at two levels per patch costs a quarter to two fifths of the pyramid's bytes on "
            "these zooms (docs/benchmarks.md, 'Bases and bands on the zoom'), and the contract "
            "fixes lifted Butterfly for the earth. What would change it: stop bounds nearer the "
            "actual error, or a closure that a patch may go without; the two tried, a bound on "
            "what all the neighbours add and a near closure of 4-6 rings with a bound on what the "
            "patches beyond it add (docs/benchmarks.md), cost more than they saved, as the margin "
            "they take from the children's bounds forces a deeper descent. And a patch message "
            "that sends its id, quantum and levels once per run of siblings (a new package, "
            "spherelet.v2).")
    fine = [x for x in st if x["spherelet_max_error_vs_grid"] > x["max_error"]]
    if fine:
        any_loss = True
        out.append(
            f"- **Fine zoom steps**: at {len(fine)} steps (from E = {fine[0]['max_error']:.0f} m "
            "down) spherelet's surface is further from the grid than E (up to "
            f"{max(x['spherelet_max_error_vs_grid'] for x in fine):.0f} m at the view's samples) "
            "while it sends almost nothing: docs/design.md's E bounds the distance to the "
            "forest's own full-resolution representation, and the level-10 representation of "
            "ETOPO5 is "
            f"itself up to {SECTION.get('rep_max', float('nan')):.0f} m from the grid in the "
            "steepest terrain (its 7 km vertex spacing against the grid's 5 arc minutes). The "
            "Cesium pyramid's tiles are chosen against the grid itself and keep refining, so its "
            "bytes at these steps buy fidelity spherelet's forest does not hold. Those steps' low "
            "spherelet byte counts are not a win. What would change it: a level-11 forest for "
            "relief, or publishing and honouring a bound against the source (E plus the "
            "patch's own representation error).")
    if not any_loss:
        out.append("Nowhere in this run.")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    main(*sys.argv[1:4])
