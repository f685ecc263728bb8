#!/usr/bin/python3
"""Streaming a zoom (issue 8): the bytes each step of a zoom from the whole globe down to a 1 x 1
degree region costs with spherelet's progressive region requests, against a Cesium-style
heightmap pyramid, for the same views and error bounds.

    report_streaming.py URL [--grid etopo5] [--lat 28 --lon 86.9]   (URL: a running spherelet serve)

Views: the globe, then boxes around (lat, lon) halving in width (360, 180, 90, ... degrees, twice
as wide as high) down to 1 x 1 degree. The error bound of a view is its width in metres over
2,048 (one pixel of a 2,048-pixel-wide view): 19.5 km for the globe, 54 m for 1 degree.

spherelet: GET /v1/region?bbox=view&max_error=E_k&have=E_(k-1) (and deep=1 when /v1/info lists
deep patches: a forest refined below its base level), gzip accepted, bytes as received
(the gzip stream of length-delimited Patch messages). Its error is measured at up to 400 of the
grid's samples inside the view, with /v1/elevation at the same E (the value a client holding
region(E) synthesises there, docs/design.md, "The error bound").

Cesium-style pyramid: the geographic tiling scheme (2 x 1 tiles of 180 degrees at level 0, four
children each), 65 x 65 int16 posts per tile (bilinear samples of the grid, rounded to metres,
plus Cesium's child-mask and water-mask bytes), each tile gzipped (level 6). A tile's own error
is the max over the grid samples inside it of |bilinear(posts) - grid|. For a view, tiles are
refined from level 0 while their error exceeds E (to level 10 at most); every tile the traversal
visits is fetched, parents first as Cesium loads them, once: tiles fetched at an earlier step are
cached. The Cesium surface is measured at the same sample points as spherelet's.

Prints one JSON line per step, with both sides' bytes so far (what a client has fetched once it
shows the view).
"""
import argparse
import gzip
import json
import math
import sys
import urllib.request

import numpy as np

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from report_peers import Grid  # noqa: E402

METRES_PER_DEGREE = 6371008.8 * math.pi / 180
LMAX = 10


def views(lat, lon):
    out = [(-180.0, -90.0, 180.0, 90.0)]
    width = 180.0
    while True:
        w = max(width, 1.0)
        h = 1.0 if w == 1.0 else w / 2
        west = min(max(lon - w / 2, -180.0), 180.0 - w)
        south = min(max(lat - h / 2, -90.0), 90.0 - h)
        out.append((west, south, west + w, south + h))
        if w == 1.0:
            return out
        width /= 2


class Pyramid:
    def __init__(self, grid):
        self.grid = grid
        # Columns reordered to longitudes in [-180, 180), so a tile's samples are one slice.
        lon = np.mod(grid.lon + 180.0, 360.0) - 180.0
        order = np.argsort(lon)
        self.lon = lon[order]
        self.values = grid.values[:, order]
        self.lat = grid.lat
        self.cache = {}

    def extent(self, tile):
        level, x, y = tile
        s = 180.0 / 2**level
        return (-180.0 + x * s, 90.0 - (y + 1) * s, -180.0 + (x + 1) * s, 90.0 - y * s)

    def posts(self, tile):
        w, s, e, n = self.extent(tile)
        lat = np.linspace(n, s, 65)[:, None] * np.ones((1, 65))
        lon = np.ones((65, 1)) * np.linspace(w, e, 65)[None, :]
        return np.clip(np.rint(self.grid.sample(lat, lon)), -32768, 32767).astype(np.int16)

    def interpolate(self, tile, posts, lat, lon):
        w, s, e, n = self.extent(tile)
        d = (n - s) / 64
        u = np.clip((n - lat) / d, 0, 64)
        v = np.clip((lon - w) / d, 0, 64)
        a = np.minimum(np.floor(u).astype(np.int64), 63)
        b = np.minimum(np.floor(v).astype(np.int64), 63)
        fu, fv = u - a, v - b
        p = posts.astype(np.float64)
        top = p[a, b] * (1 - fv) + p[a, b + 1] * fv
        bottom = p[a + 1, b] * (1 - fv) + p[a + 1, b + 1] * fv
        return top * (1 - fu) + bottom * fu

    def info(self, tile):
        """(gzipped bytes, own error, posts) of a tile, computed once."""
        if tile not in self.cache:
            posts = self.posts(tile)
            body = posts.tobytes() + bytes([15, 0])  # child mask: all four; water mask: none
            w, s, e, n = self.extent(tile)
            rows = np.nonzero((self.lat >= s) & (self.lat <= n))[0]
            cols = np.nonzero((self.lon >= w) & (self.lon <= e))[0]
            lat = self.lat[rows][:, None] * np.ones((1, cols.size))
            lon = np.ones((rows.size, 1)) * self.lon[cols][None, :]
            g = self.interpolate(tile, posts, lat, lon)
            err = float(np.abs(g - self.values[np.ix_(rows, cols)]).max()) if g.size else 0.0
            self.cache[tile] = (len(gzip.compress(body, 6)), err, posts)
        return self.cache[tile]

    def select(self, view, bound):
        """Tiles the traversal visits and the leaves it renders, for one view."""
        vw, vs, ve, vn = view

        def meets(tile):
            w, s, e, n = self.extent(tile)
            return w < ve and e > vw and s < vn and n > vs

        stack = [t for t in [(0, 0, 0), (0, 1, 0)] if meets(t)]
        visited, leaves = [], []
        while stack:
            tile = stack.pop()
            visited.append(tile)
            level, x, y = tile
            if self.info(tile)[1] <= bound or level == LMAX:
                leaves.append(tile)
                continue
            for dx in (0, 1):
                for dy in (0, 1):
                    child = (level + 1, 2 * x + dx, 2 * y + dy)
                    if meets(child):
                        stack.append(child)
        return visited, leaves

    def surface_at(self, leaves, lat, lon):
        out = np.full(lat.shape, np.nan)
        for tile in leaves:
            w, s, e, n = self.extent(tile)
            inside = (lat >= s) & (lat <= n) & (lon >= w) & (lon <= e) & np.isnan(out)
            if inside.any():
                out[inside] = self.interpolate(tile, self.info(tile)[2], lat[inside], lon[inside])
        return out


def view_samples(grid, view, most=400):
    w, s, e, n = view
    lon = np.mod(grid.lon + 180.0, 360.0) - 180.0
    rows = np.nonzero((grid.lat >= s) & (grid.lat <= n))[0]
    cols = np.nonzero((lon >= w) & (lon <= e))[0]
    stride = max(1, int(math.ceil(math.sqrt(rows.size * cols.size / most))))
    rows, cols = rows[::stride], cols[::stride]
    lat = grid.lat[rows][:, None] * np.ones((1, cols.size))
    lo = np.ones((rows.size, 1)) * lon[cols][None, :]
    return lat.ravel(), lo.ravel(), grid.values[np.ix_(rows, cols)].ravel()


def fetch(url, gzip_ok=True):
    req = urllib.request.Request(url, headers={"Accept-Encoding": "gzip"} if gzip_ok else {})
    with urllib.request.urlopen(req, timeout=600) as r:
        return r.read()


def spherelet_values(base, lat, lon, bound):
    out = np.empty(lat.shape)
    for i, (a, b) in enumerate(zip(lat, lon)):
        body = fetch(f"{base}/v1/elevation?lat={a:.6f}&lon={b:.6f}&max_error={bound:g}", False)
        out[i] = json.loads(body)["value"]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("url")
    ap.add_argument("--grid", default="etopo5")
    ap.add_argument("--lat", type=float, default=28.0)
    ap.add_argument("--lon", type=float, default=86.9)
    args = ap.parse_args()
    grid = Grid(args.grid)
    pyramid = Pyramid(grid)
    fetched = set()
    have = None
    sp_total = ce_total = 0
    info = json.loads(fetch(f"{args.url}/v1/info", False))
    deep = "&deep=1" if int(info.get("deep_patches", 0) or 0) > 0 else ""
    for k, view in enumerate(views(args.lat, args.lon)):
        bound = (view[2] - view[0]) * METRES_PER_DEGREE / 2048
        bbox = ",".join(f"{c:g}" for c in view)
        url = f"{args.url}/v1/region?bbox={bbox}&max_error={bound:g}{deep}"
        if have is not None:
            url += f"&have={have:g}"
        sp_bytes = len(fetch(url))
        have = bound
        visited, leaves = pyramid.select(view, bound)
        new = [t for t in visited if t not in fetched]
        fetched.update(new)
        ce_bytes = sum(pyramid.info(t)[0] for t in new)
        sp_total += sp_bytes
        ce_total += ce_bytes
        lat, lon, truth = view_samples(grid, view)
        sp = spherelet_values(args.url, lat, lon, bound)
        ce = pyramid.surface_at(leaves, lat, lon)
        print(json.dumps({
            "step": k, "bbox": view, "max_error": bound,
            "spherelet_bytes": sp_bytes, "cesium_bytes": ce_bytes,
            "spherelet_bytes_so_far": sp_total, "cesium_bytes_so_far": ce_total,
            "cesium_tiles": len(new), "cesium_levels": [min(t[0] for t in leaves),
                                                        max(t[0] for t in leaves)],
            "samples": int(truth.size),
            "spherelet_max_error_vs_grid": float(np.abs(sp - truth).max()),
            "cesium_max_error_vs_grid": float(np.abs(ce - truth).max()),
            "spherelet_rms_vs_grid": float(np.sqrt(np.mean((sp - truth) ** 2))),
            "cesium_rms_vs_grid": float(np.sqrt(np.mean((ce - truth) ** 2))),
        }), flush=True)


if __name__ == "__main__":
    main()
