"""The etopo60 raster's bilinear surface at points, read with scipy (an independent reference for
the map tests: nothing of spherelet's). Reads JSON [[lat, lon], ...] on stdin, writes the values.

    /usr/bin/python3 etopo60.py < points.json
"""
import json
import math
import sys

from scipy.io import netcdf_file

f = netcdf_file("/usr/share/ferret-vis/data/etopo60.cdf", "r", mmap=False)
lon0 = float(f.variables["ETOPO60X"][0])
lat0 = float(f.variables["ETOPO60Y"][0])
rose = f.variables["ROSE"][:].astype(float)
rows, cols = rose.shape


def bilinear(lat, lon):
    y = min(max(lat - lat0, 0.0), rows - 1.0)
    x = (lon - lon0) % 360.0
    r = min(int(math.floor(y)), rows - 2)
    c = int(math.floor(x)) % cols
    fy, fx = y - r, x - math.floor(x)
    c1 = (c + 1) % cols
    return (1 - fy) * ((1 - fx) * rose[r, c] + fx * rose[r, c1]) + fy * (
        (1 - fx) * rose[r + 1, c] + fx * rose[r + 1, c1])


json.dump([bilinear(lat, lon) for lat, lon in json.load(sys.stdin)], sys.stdout)
