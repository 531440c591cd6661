"""DEM rasters end to end against the terrain users' anchor (issue 26, SPEC §10).

A height field made in code is written as a GeoTIFF (UTM, 10 m cells), turned into a mesh by
scripts/dem-to-ply.py, drawn by `aer render --method hillshade` and `hillshade-multi` straight down,
orthographic, one pixel per cell centre, and compared with `gdaldem hillshade` and its
`-multidirectional` form on the same raster. gdaldem writes 1 + 254 v; aer writes 255 v. Also
checked: a geographic DEM with nodata loses exactly its nodata cells, and a raster that is not a
DEM fails with a message. Run: python3 dem_test.py AER SCRIPT.
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
from osgeo import gdal, osr

gdal.UseExceptions()
W, H, CELL = 48, 40, 10.0


def height():
    y, x = np.mgrid[0:H, 0:W].astype(float)
    return 30 * np.sin(x / 7.0) * np.cos(y / 9.0) + 0.8 * x + 5 * np.exp(-((x - 30) ** 2 + (y - 12) ** 2) / 30.0)


def write(path, z, epsg, transform, nodata=None):
    ds = gdal.GetDriverByName("GTiff").Create(path, z.shape[1], z.shape[0], 1, gdal.GDT_Float32)
    ds.SetGeoTransform(transform)
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(epsg)
    ds.SetProjection(srs.ExportToWkt())
    band = ds.GetRasterBand(1)
    if nodata is not None:
        band.SetNoDataValue(nodata)
    band.WriteArray(z)
    ds = None


def grey(path):
    a = gdal.Open(path).ReadAsArray().astype(float)
    return a[0] if a.ndim == 3 else a


def main(aer, script):
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        p = lambda name: os.path.join(tmp, name)
        write(p("dem.tif"), height(), 32633, (500000.0, CELL, 0, 5100000.0, 0, -CELL))
        subprocess.run([sys.executable, script, p("dem.tif"), p("dem.ply")], check=True, capture_output=True)
        # The mesh is centred on the cells' centres: a view W x H cells wide puts a pixel centre
        # on every vertex.
        with open(p("cam.json"), "w") as f:
            json.dump({"eye": [0, 0, 1000], "target": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 40,
                       "projection": "ortho", "ortho_height": H * CELL}, f)
        for method, flags in (("hillshade", []), ("hillshade-multi", ["-multidirectional"])):
            subprocess.run(["gdaldem", "hillshade", "-q", *flags, p("dem.tif"), p(method + ".tif")], check=True)
            subprocess.run([aer, "render", p("dem.ply"), "--method", method, "--camera", p("cam.json"),
                            "--size", f"{W}x{H}", "--ssaa", "1", "-o", p(method + ".png")],
                           check=True, capture_output=True)
            anchor, image = grey(p(method + ".tif")), grey(p(method + ".png"))
            inside = anchor > 0  # gdaldem leaves its edge cells at 0 (nodata)
            inside[0, :] = inside[-1, :] = inside[:, 0] = inside[:, -1] = False
            diff = np.abs(image - (anchor - 1) / 254 * 255)[inside]
            # Measured: mean 0.43, largest 2.8 (one light) and 3.7 (four) of 255; the normals differ
            # (aer's vertex normal, gdaldem's Horn gradient), not the formula.
            if not (inside.sum() > 0.8 * W * H and diff.mean() <= 1.0 and diff.max() <= 6.0):
                failures.append(f"{method}: mean |diff| {diff.mean():.2f}, max {diff.max():.2f} of 255 "
                                f"over {inside.sum()} cells")
        # Geographic degrees with a nodata block: every valid cell is a vertex, no nodata one is.
        z = height()
        z[5:12, 20:31] = -9999.0
        write(p("geo.tif"), z, 4326, (14.5, 0.0003, 0, 46.05, 0, -0.0003), nodata=-9999.0)
        subprocess.run([sys.executable, script, p("geo.tif"), p("geo.ply")], check=True, capture_output=True)
        with open(p("geo.ply"), "rb") as f:
            header = f.read(400).split(b"end_header")[0].decode()
        vertices = int(header.split("element vertex ")[1].split()[0])
        if vertices != W * H - 7 * 11:
            failures.append(f"geographic DEM with nodata: {vertices} vertices, expected {W * H - 77}")
        info = subprocess.run([aer, "info", p("geo.ply")], capture_output=True, text=True)
        if info.returncode != 0:
            failures.append(f"aer info on the geographic DEM: {info.stderr}")
        # Three bands are an image, not a DEM.
        rgb = gdal.GetDriverByName("GTiff").Create(p("rgb.tif"), 8, 8, 3, gdal.GDT_Byte)
        rgb = None
        bad = subprocess.run([sys.executable, script, p("rgb.tif"), p("rgb.ply")], capture_output=True, text=True)
        if bad.returncode != 1 or "3 bands" not in bad.stderr or os.path.exists(p("rgb.ply")):
            failures.append(f"three-band raster: exit {bad.returncode}, {bad.stderr.strip()}")
    for f in failures:
        print("FAIL:", f)
    print("dem_test: " + (f"{len(failures)} failed" if failures else "all checks passed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
