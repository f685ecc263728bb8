#!/usr/bin/python3
"""The peers of bench/REPORT.md (issue 8), measured on the same grid as spherelet.

Debian's python3-pywt, python3-zfpy, python3-healpy and python3-netcdf4 load only under
/usr/bin/python3. Each subcommand prints CSV (fidelity) or one JSON object (timings):

    report_peers.py healpy-time [--nside 512]         map2alm/alm2map seconds and samples/s
    report_peers.py zfp [--grid etopo5]               ZFP fixed-accuracy, tolerances 1..500 m
    report_peers.py healpy [--grid etopo5]            spherical-harmonic truncation, lmax 60..3071
    report_peers.py pywt [--grid etopo5]              bior4.4 periodization keeping the N largest

Errors are measured at the grid's own samples, weighted by cos(latitude) (the area a lon/lat
sample stands for), exactly as bench/fidelity.cpp measures spherelet: relative l1 = sum w|f-g| /
sum w|f|, relative l2 = sqrt(sum w (f-g)^2 / sum w f^2), max = max |f-g|.
"""
import argparse
import json
import statistics
import sys
import time

import netCDF4
import numpy as np

DATA = "/usr/share/ferret-vis/data/%s.cdf"


class Grid:
    """A global lon/lat grid, rows south to north as the ferret files hold them."""

    def __init__(self, name):
        with netCDF4.Dataset(DATA % name) as ds:
            var = ds.variables["ROSE"]
            y, x = (np.asarray(ds.variables[d][:], dtype=np.float64) for d in var.dimensions)
            self.values = np.asarray(var[:], dtype=np.float64)
        h, w = self.values.shape
        # The files store float32 coordinates (0.08333411 for 1/12): rebuild them exactly.
        self.dlon = 360.0 / w
        self.lon0 = round(x[0] / self.dlon * 2) / 2 * self.dlon
        self.dlat = (y[-1] - y[0]) / (h - 1)
        self.lat0 = y[0]
        self.lat = self.lat0 + self.dlat * np.arange(h)
        self.lon = self.lon0 + self.dlon * np.arange(w)
        self.weights = np.maximum(0.0, np.cos(np.radians(self.lat)))[:, None] * np.ones((1, w))

    def sample(self, lat, lon):
        """Bilinear values at points (degrees): wraps in longitude, clamps beyond the outer rows."""
        h, w = self.values.shape
        r = np.clip((np.asarray(lat) - self.lat0) / self.dlat, 0, h - 1)
        c = np.mod((np.asarray(lon) - self.lon0) / self.dlon, w)
        r0 = np.minimum(np.floor(r).astype(np.int64), h - 2)
        c0 = np.floor(c).astype(np.int64) % w
        c1 = (c0 + 1) % w
        fr, fc = r - r0, c - np.floor(c)
        v = self.values
        top = v[r0, c0] * (1 - fc) + v[r0, c1] * fc
        bottom = v[r0 + 1, c0] * (1 - fc) + v[r0 + 1, c1] * fc
        return top * (1 - fr) + bottom * fr

    def errors(self, g):
        f, w = self.values, self.weights
        d = np.abs(g - f)
        return {
            "relative_l1": float(np.sum(w * d) / np.sum(w * np.abs(f))),
            "relative_l2": float(np.sqrt(np.sum(w * d * d) / np.sum(w * f * f))),
            "max_abs": float(d.max()),
            "rms": float(np.sqrt(np.sum(w * d * d) / np.sum(w))),
        }


def csv_row(peer, setting, coefficients, nbytes, e):
    print(f"{peer},{setting},{coefficients},{nbytes},{e['relative_l1']:.6g},{e['relative_l2']:.6g},"
          f"{e['max_abs']:.6g},{e['rms']:.6g}", flush=True)


CSV_HEADER = "peer,setting,coefficients,bytes,relative_l1,relative_l2,max_abs,rms"


def run_zfp(args):
    import zfpy
    grid = Grid(args.grid)
    print(CSV_HEADER)
    # Issue 8's range is 1..500 m; the coarser tolerances show where ZFP meets spherelet's curve.
    for tol in [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000]:
        packed = zfpy.compress_numpy(grid.values, tolerance=float(tol))
        back = zfpy.decompress_numpy(packed)
        # ZFP stores no coefficient count a user would trade against: bytes only.
        csv_row("zfp", f"tolerance {tol} m", "", len(packed), grid.errors(back))


def healpix_of_grid(grid, nside):
    import healpy as hp
    theta, phi = hp.pix2ang(nside, np.arange(hp.nside2npix(nside)))
    return grid.sample(90.0 - np.degrees(theta), np.degrees(phi))


def run_healpy(args):
    import healpy as hp
    grid = Grid(args.grid)
    nside, top = args.nside, 3 * args.nside - 1
    m = healpix_of_grid(grid, nside)
    alm = hp.map2alm(m, lmax=top, iter=args.iter)
    theta = np.radians(90.0 - grid.lat)[:, None] * np.ones((1, grid.lon.size))
    phi = np.radians(np.mod(grid.lon, 360.0))[None, :] * np.ones((grid.lat.size, 1))
    print(CSV_HEADER)
    for lmax in [60, 120, 240, 480, 960, 1535, 2047, 3071]:
        if lmax > top:
            continue
        # Truncation as a band-limit: the a_lm with l <= lmax, in healpy's layout for lmax.
        ell, em = hp.Alm.getlm(lmax)
        trunc = alm[hp.Alm.getidx(top, ell, em)]
        back = hp.alm2map(trunc, nside, lmax=lmax)
        # The synthesis on HEALPix pixels, brought back to the grid's samples by healpy's own
        # bilinear interpolation: that resampling is part of the peer's error, as the icosahedron's
        # interpolation is part of spherelet's.
        g = hp.get_interp_val(back, theta.ravel(), phi.ravel()).reshape(grid.values.shape)
        # (lmax + 1)^2 real numbers: a_l0 real, a_lm complex for m > 0.
        csv_row("healpy", f"lmax {lmax} nside {nside}", (lmax + 1) ** 2, "", grid.errors(g))


def run_pywt(args):
    import pywt
    grid = Grid(args.grid)
    level = pywt.dwtn_max_level(grid.values.shape, "bior4.4")
    coeffs = pywt.wavedec2(grid.values, "bior4.4", mode="periodization", level=level)
    arr, slices = pywt.coeffs_to_array(coeffs)
    mags = np.abs(arr).ravel()
    order = np.argsort(mags)[::-1]
    print(CSV_HEADER)
    for n in [1000, 3000, 10000, 30000, 100000, 300000, 1000000, 3000000]:
        if n > mags.size:
            continue
        kept = np.zeros_like(arr).ravel()
        kept[order[:n]] = arr.ravel()[order[:n]]
        back = pywt.waverec2(pywt.array_to_coeffs(kept.reshape(arr.shape), slices,
                                                  output_format="wavedec2"),
                             "bior4.4", mode="periodization")
        back = back[: grid.values.shape[0], : grid.values.shape[1]]
        csv_row("pywt", f"bior4.4 N={n}", n, "", grid.errors(back))


def timed(fn, runs):
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def run_healpy_time(args):
    import healpy as hp
    nside = args.nside
    lmax = 3 * nside - 1
    rng = np.random.default_rng(1)
    m = rng.standard_normal(hp.nside2npix(nside))
    alm = hp.map2alm(m, lmax=lmax, iter=0)
    a = timed(lambda: hp.map2alm(m, lmax=lmax, iter=0), args.runs)
    s = timed(lambda: hp.alm2map(alm, nside, lmax=lmax), args.runs)
    print(json.dumps({
        "peer": f"healpy {hp.__version__} map2alm(iter=0)/alm2map nside {nside} lmax {lmax}",
        "samples": int(m.size),
        "analysis_seconds": a,
        "synthesis_seconds": s,
        "analysis_samples_per_second": m.size / a,
        "synthesis_samples_per_second": m.size / s,
    }))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="what", required=True)
    for name in ["zfp", "healpy", "pywt"]:
        p = sub.add_parser(name)
        p.add_argument("--grid", default="etopo5")
        if name == "healpy":
            p.add_argument("--nside", type=int, default=1024)
            p.add_argument("--iter", type=int, default=1)
    p = sub.add_parser("healpy-time")
    p.add_argument("--nside", type=int, default=512)
    p.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    {"zfp": run_zfp, "healpy": run_healpy, "pywt": run_pywt,
     "healpy-time": run_healpy_time}[args.what](args)


if __name__ == "__main__":
    sys.exit(main())
