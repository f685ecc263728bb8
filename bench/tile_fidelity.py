#!/usr/bin/python3
"""Map tiles against the grid (docs/http.md, "Tiles"): each tile fetched from a running server,
decoded (matplotlib's PNG reader, the terrarium formula written here), and every pixel compared
with the grid's bilinear surface at the pixel's centre (Web Mercator inverse written here).

    tile_fidelity.py URL [--grid etopo5] Z/X/Y ...     (URL: a running spherelet serve)

Prints, per tile, its X-Spherelet-Bound, the largest difference and how many pixels exceed the
bound. Measures; asserts nothing.
"""
import argparse
import io
import math
import sys
import urllib.request

import matplotlib.image as mpimg
import numpy as np

sys.path.insert(0, __import__("os").path.dirname(__file__))
from report_peers import Grid  # noqa: E402


def tile(url, z, x, y):
    with urllib.request.urlopen(f"{url}/v1/tiles/terrarium/{z}/{x}/{y}.png") as r:
        bound = float(r.headers["X-Spherelet-Bound"])
        rgb = np.round(mpimg.imread(io.BytesIO(r.read()))[:, :, :3] * 255)
    return bound, rgb[:, :, 0] * 256 + rgb[:, :, 1] + rgb[:, :, 2] / 256 - 32768


def centres(z, x, y, pixels=256):
    n = 2.0**z
    u = (np.arange(pixels) + 0.5) / pixels
    lon = (x + u) / n * 360 - 180
    lat = np.degrees(np.arctan(np.sinh(math.pi * (1 - 2 * (y + u) / n))))
    return np.meshgrid(lat, lon, indexing="ij")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("url")
    p.add_argument("tiles", nargs="+", help="Z/X/Y")
    p.add_argument("--grid", default="etopo5")
    args = p.parse_args()
    grid = Grid(args.grid)
    print("tile,bound_m,worst_m,pixels_over")
    for t in args.tiles:
        z, x, y = (int(k) for k in t.split("/"))
        bound, values = tile(args.url.rstrip("/"), z, x, y)
        lat, lon = centres(z, x, y)
        d = np.abs(values - grid.sample(lat, lon))
        print(f"{t},{bound:.3f},{d.max():.1f},{int((d > bound).sum())}")


if __name__ == "__main__":
    main()
