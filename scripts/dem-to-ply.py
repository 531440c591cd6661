#!/usr/bin/python3
"""A DEM raster (any single-band raster GDAL reads) as a height-field mesh, binary PLY.

SPEC §10's rules, for `aer eval` and `aer render` on real DEMs until aer reads rasters itself:
a vertex per valid cell centre, two triangles per cell square of four valid corners, split along
the diagonal of smaller height difference; x, y in metres (a projected CRS as it is, a geographic
one on the local tangent plane at the DEM's centre, R = 6371008.8 m), north toward +y, z in metres
times --z-scale; nodata and NaN cells left out. Needs Debian's python3-gdal.

  scripts/dem-to-ply.py dem.tif dem.ply [--z-scale 1] [--crop X0,Y0,W,H]
"""
import argparse
import math
import os
import struct
import sys
import tempfile

import numpy as np
from osgeo import gdal, osr

R = 6371008.8


def fail(what):
    print(f"dem-to-ply: {what}", file=sys.stderr)
    sys.exit(1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dem")
    ap.add_argument("ply")
    ap.add_argument("--z-scale", type=float, default=1.0)
    ap.add_argument("--crop", help="X0,Y0,W,H in cells")
    a = ap.parse_args()
    gdal.UseExceptions()
    try:
        ds = gdal.Open(a.dem)
    except RuntimeError as e:
        fail(f"{a.dem}: {e}")
    if ds.RasterCount != 1:
        fail(f"{a.dem}: {ds.RasterCount} bands, a DEM has one")
    band = ds.GetRasterBand(1)
    x0, y0, w, h = 0, 0, ds.RasterXSize, ds.RasterYSize
    if a.crop:
        x0, y0, w, h = (int(v) for v in a.crop.split(","))
    z = band.ReadAsArray(x0, y0, w, h).astype(np.float64)
    nodata = band.GetNoDataValue()
    valid = np.isfinite(z)
    if nodata is not None:
        valid &= z != nodata
    if not valid.any():
        fail(f"{a.dem}: every cell is nodata")
    gt = ds.GetGeoTransform()
    if gt[2] != 0 or gt[4] != 0:
        fail(f"{a.dem}: a rotated geotransform")
    cols = np.arange(w) + x0 + 0.5
    rows = np.arange(h) + y0 + 0.5
    gx = gt[0] + cols * gt[1]
    gy = gt[3] + rows * gt[5]
    srs = ds.GetSpatialRef()
    if srs is not None and srs.IsGeographic():
        lon0, lat0 = gx.mean(), gy.mean()
        px = R * math.cos(math.radians(lat0)) * np.radians(gx - lon0)
        py = R * np.radians(gy - lat0)
    else:
        px, py = gx - gx.mean(), gy - gy.mean()
    X, Y = np.meshgrid(px, py)
    index = -np.ones((h, w), dtype=np.int64)
    index[valid] = np.arange(valid.sum())
    zs = z * a.z_scale
    zs = zs - zs[valid].mean()
    verts = np.stack([X[valid], Y[valid], zs[valid]], axis=1).astype("<f4")
    # Cells (r, c) .. (r + 1, c + 1): a = (r, c) north-west, b = (r, c + 1), c = (r + 1, c),
    # d = (r + 1, c + 1); y falls with r, so counter-clockwise from above is a, c, d / a, d, b.
    A, B, C, D = index[:-1, :-1], index[:-1, 1:], index[1:, :-1], index[1:, 1:]
    ok = (A >= 0) & (B >= 0) & (C >= 0) & (D >= 0)
    zA, zB, zC, zD = zs[:-1, :-1], zs[:-1, 1:], zs[1:, :-1], zs[1:, 1:]
    ad = np.abs(zA - zD) <= np.abs(zB - zC)
    f1 = np.where(ad[..., None], np.stack([A, C, D], -1), np.stack([A, C, B], -1))[ok]
    f2 = np.where(ad[..., None], np.stack([A, D, B], -1), np.stack([B, C, D], -1))[ok]
    faces = np.concatenate([f1, f2]).astype("<u4")
    header = (f"ply\nformat binary_little_endian 1.0\ncomment from {os.path.basename(a.dem)}\n"
              f"element vertex {len(verts)}\nproperty float x\nproperty float y\nproperty float z\n"
              f"element face {len(faces)}\nproperty list uchar uint vertex_indices\nend_header\n")
    rec = np.zeros(len(faces), dtype=[("n", "u1"), ("i", "<u4", 3)])
    rec["n"] = 3
    rec["i"] = faces
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(a.ply)) or ".")
    with os.fdopen(fd, "wb") as out:
        out.write(header.encode())
        out.write(verts.tobytes())
        out.write(rec.tobytes())
    os.replace(tmp, a.ply)
    cell = abs(px[1] - px[0]) if w > 1 else 0.0
    print(f"{a.ply}: {len(verts)} vertices, {len(faces)} faces, cell {cell:.3f} m, "
          f"{100.0 * (1 - valid.mean()):.1f}% nodata")


if __name__ == "__main__":
    main()
