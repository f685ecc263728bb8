#!/usr/bin/python3
"""The peer of the transform benchmark: PyWavelets' C core on the ETOPO5 grid.

Times pywt.wavedec2 (analysis) and pywt.waverec2 (synthesis) of the whole 2161 x 4320 ETOPO5 grid
with bior2.2 (the planar cousin of lifted Linear) and prints one JSON object with samples per
second, median of several runs. Debian's python3-pywt and python3-netcdf4 load only under
/usr/bin/python3.

    /usr/bin/python3 bench/pywt_peer.py [--wavelet bior2.2] [--runs 7]
"""
import argparse
import json
import statistics
import time

import netCDF4
import numpy as np
import pywt

ETOPO5 = "/usr/share/ferret-vis/data/etopo5.cdf"


def timed(fn, runs):
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wavelet", default="bior2.2")
    ap.add_argument("--mode", default="periodization")
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args()
    with netCDF4.Dataset(ETOPO5) as ds:
        grid = np.asarray(ds.variables["ROSE"][:], dtype=np.float64)
    level = pywt.dwtn_max_level(grid.shape, args.wavelet)
    coeffs = pywt.wavedec2(grid, args.wavelet, mode=args.mode, level=level)
    analysis = timed(lambda: pywt.wavedec2(grid, args.wavelet, mode=args.mode, level=level), args.runs)
    synthesis = timed(lambda: pywt.waverec2(coeffs, args.wavelet, mode=args.mode), args.runs)
    print(json.dumps({
        "peer": f"pywt {pywt.__version__} wavedec2/waverec2 {args.wavelet} {args.mode} level {level}",
        "samples": int(grid.size),
        "analysis_seconds": analysis,
        "synthesis_seconds": synthesis,
        "analysis_samples_per_second": grid.size / analysis,
        "synthesis_samples_per_second": grid.size / synthesis,
    }))


if __name__ == "__main__":
    main()
