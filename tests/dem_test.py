"""DEM rasters read by aer itself (SPEC §10, src/io/dem_read.cpp), against GDAL's own tools.

Rasters are made in the test with GDAL (Debian's python3-gdal): a height field as a UTM GeoTIFF
(10 m cells) drawn by `aer render --method hillshade` and `hillshade-multi` straight down,
orthographic, one pixel per cell centre, against `gdaldem hillshade` and its `-multidirectional`
form on the same file (gdaldem writes 1 + 254 v; aer writes 255 v); planes whose image is the
hillshade formula exactly; a geographic DEM with nodata, an integer one, one in US feet, a
south-up one, one under a name GDAL alone recognises; and rasters that are not DEMs, each refused
with a message and nothing written. Run: python3 dem_test.py AER.
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np
from osgeo import gdal, osr

gdal.UseExceptions()
W, H, CELL = 48, 40, 10.0
R = 6371008.8


def height():
    y, x = np.mgrid[0:H, 0:W].astype(float)
    return 30 * np.sin(x / 7.0) * np.cos(y / 9.0) + 0.8 * x + 5 * np.exp(-((x - 30) ** 2 + (y - 12) ** 2) / 30.0)


def write(path, z, epsg, transform, nodata=None, dtype=gdal.GDT_Float32, driver="GTiff"):
    ds = gdal.GetDriverByName(driver).Create(path, z.shape[1], z.shape[0], 1, dtype)
    ds.SetGeoTransform(transform)
    if epsg:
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


def main(aer):
    failures = []

    def check(ok, what):
        if not ok:
            failures.append(what)

    def run(*args):
        return subprocess.run([aer, *args], capture_output=True, text=True)

    def info(path, *extra):
        r = run("info", path, "--json", *extra)
        if r.returncode != 0:
            failures.append(f"aer info {os.path.basename(path)}: {r.stderr.strip()}")
            return None
        return json.loads(r.stdout)

    with tempfile.TemporaryDirectory() as tmp:
        p = lambda name: os.path.join(tmp, name)

        def render(dem, method, name, w=W, h=H, cell=CELL, extra=()):
            # The mesh is centred on the cells' centres: a view w x h cells wide puts a pixel
            # centre on every vertex.
            with open(p("cam.json"), "w") as f:
                json.dump({"eye": [0, 0, 5000], "target": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 40,
                           "projection": "ortho", "ortho_height": h * cell}, f)
            r = run("render", dem, "--method", method, "--camera", p("cam.json"), "--size", f"{w}x{h}",
                    "--ssaa", "1", "-o", p(name), *extra)
            if r.returncode != 0:
                failures.append(f"render {os.path.basename(dem)} {method}: {r.stderr.strip()}")
                return None
            return grey(p(name))

        # 1. gdaldem's hillshades on the same GeoTIFF.
        write(p("dem.tif"), height(), 32633, (500000.0, CELL, 0, 5100000.0, 0, -CELL))
        for method, flags in (("hillshade", []), ("hillshade-multi", ["-multidirectional"])):
            subprocess.run(["gdaldem", "hillshade", "-q", *flags, p("dem.tif"), p(method + ".tif")], check=True)
            image = render(p("dem.tif"), method, method + ".png")
            if image is None:
                continue
            anchor = grey(p(method + ".tif"))
            inside = anchor > 0  # gdaldem leaves its edge cells at 0 (nodata)
            inside[0, :] = inside[-1, :] = inside[:, 0] = inside[:, -1] = False
            diff = np.abs(image - (anchor - 1) / 254 * 255)[inside]
            # Measured: mean 0.43, largest 2.8 (one light) and 3.7 (four) of 255; the normals differ
            # (aer's vertex normal, gdaldem's Horn gradient), not the formula.
            check(inside.sum() > 0.8 * W * H and diff.mean() <= 1.0 and diff.max() <= 6.0,
                  f"{method}: mean |diff| {diff.mean():.2f}, max {diff.max():.2f} of 255 over {inside.sum()} cells")

        # 2. Planes: the hillshade formula exactly (azimuth 315, altitude 45: light (-0.5, 0.5,
        # 0.7071)), and aer's own image of a flat plane is flat.
        y, x = np.mgrid[0:H, 0:W].astype(float)
        for name, a, b in (("flat", 0.0, 0.0), ("slope", 0.3, -0.2)):
            # Heights rise by a per metre east and b per metre north (rows run south).
            z = 100.0 + a * CELL * x - b * CELL * y
            write(p(name + ".tif"), z, 32633, (500000.0, CELL, 0, 5100000.0, 0, -CELL))
            n = np.array([-a, -b, 1.0]) / math.sqrt(a * a + b * b + 1)
            expected = 255 * max(0.0, float(n @ np.array([-0.5, 0.5, math.sqrt(0.5)])))
            image = render(p(name + ".tif"), "hillshade", name + ".png")
            if image is not None:
                err = np.abs(image[1:-1, 1:-1] - expected).max()
                check(err <= 1.0, f"{name} plane: hillshade off the formula ({expected:.1f}) by {err:.1f}/255")
        image = render(p("flat.tif"), "aer", "flat-aer.png")
        if image is not None:
            check(np.ptp(image[1:-1, 1:-1]) <= 1.0, f"flat plane: aer's image spans {np.ptp(image):.0f}/255")

        # 3. Geographic degrees with a nodata block: every valid cell is a vertex, no nodata one is;
        # the cells in metres on the tangent plane at the centre.
        z = height()
        z[5:12, 20:31] = -9999.0
        write(p("geo.tif"), z, 4326, (14.5, 0.0003, 0, 46.05, 0, -0.0003), nodata=-9999.0)
        j = info(p("geo.tif"))
        if j:
            d = j["dem"]
            lat0 = 46.05 - 0.0003 * H / 2
            check(j["mesh"]["vertices"] == W * H - 77, f"geographic DEM: {j['mesh']['vertices']} vertices, expected {W * H - 77}")
            check(j["mesh"]["faces"] == 2 * ((W - 1) * (H - 1) - 8 * 12), f"geographic DEM: {j['mesh']['faces']} faces")
            check(d["geographic"] and d["crs_authority"] == "EPSG:4326", f"geographic DEM: {d['crs_authority']}")
            check(abs(d["nodata_share"] - 77 / (W * H)) < 1e-12, f"nodata share {d['nodata_share']}")
            ex = R * math.cos(math.radians(lat0)) * math.radians(0.0003)
            ey = R * math.radians(0.0003)
            check(abs(d["cell_m"][0] - ex) < 1e-6 * ex and abs(d["cell_m"][1] - ey) < 1e-6 * ey,
                  f"geographic cells {d['cell_m']} m, expected {ex:.4f} x {ey:.4f}")
            box = j["mesh"]["bounding_box"]
            check(abs(box["max"][0] - ex * (W - 1) / 2) < 1e-3 and abs(box["min"][1] + ey * (H - 1) / 2) < 1e-3,
                  f"geographic extent {box}")
            check(abs(box["max"][2] - float(z[z > -9999].max())) < 1e-3, f"heights {box}: z as stored")
        j = info(p("geo.tif"), "--z-scale", "3")
        if j:
            check(abs(j["mesh"]["bounding_box"]["max"][2] - 3 * float(z[z > -9999].max())) < 1e-2,
                  "--z-scale 3 does not triple the heights")

        # 4. An integer DEM (Int16, nodata -32768), and a projected CRS in US survey feet.
        zi = np.round(height() * 10).astype(np.int16)
        zi[0, 0] = -32768
        write(p("int.tif"), zi, 32633, (500000.0, CELL, 0, 5100000.0, 0, -CELL), nodata=-32768, dtype=gdal.GDT_Int16)
        j = info(p("int.tif"))
        if j:
            check(j["dem"]["data_type"] == "Int16" and j["mesh"]["vertices"] == W * H - 1,
                  f"Int16 DEM: {j['dem']['data_type']}, {j['mesh']['vertices']} vertices")
        write(p("feet.tif"), height(), 2227, (6000000.0, 10.0, 0, 2000000.0, 0, -10.0))
        j = info(p("feet.tif"))
        if j:
            check(abs(j["dem"]["cell_m"][0] - 10 * 1200 / 3937) < 1e-6, f"US feet: cell {j['dem']['cell_m']} m")

        # 5. A south-up raster (rows running north) is the same terrain: the same image.
        north_up = render(p("dem.tif"), "hillshade", "north.png")
        write(p("south.tif"), height()[::-1], 32633, (500000.0, CELL, 0, 5100000.0 - H * CELL, 0, CELL))
        south_up = render(p("south.tif"), "hillshade", "south.png")
        if north_up is not None and south_up is not None:
            check(np.abs(north_up - south_up).max() <= 1.0, f"south-up raster: {np.abs(north_up - south_up).max()}/255 off")

        # 6. Recognised by GDAL, not by its name.
        shutil.copy(p("dem.tif"), p("dem.dat"))
        j = info(p("dem.dat"))
        if j:
            check(j.get("dem", {}).get("driver") == "GTiff", "a GeoTIFF named .dat is not read as a DEM")

        # 7. Not DEMs: a clear message, exit 1, nothing written.
        rgb = gdal.GetDriverByName("GTiff").Create(p("rgb.tif"), 8, 8, 3, gdal.GDT_Byte)
        rgb = None
        mem = gdal.GetDriverByName("MEM").Create("", 16, 16, 3, gdal.GDT_Byte)
        for k in range(3):
            mem.GetRasterBand(k + 1).WriteArray((np.arange(256).reshape(16, 16) * (k + 1) % 256).astype(np.uint8))
        gdal.GetDriverByName("PNG").CreateCopy(p("photo.png"), mem)
        write(p("nodata.tif"), np.full((8, 8), -9999.0), 32633, (0, 1, 0, 8, 0, -1), nodata=-9999.0)
        write(p("pixel.tif"), np.zeros((1, 1)), 32633, (0, 1, 0, 1, 0, -1))
        with open(p("dem.tif"), "rb") as f:
            data = f.read()
        with open(p("cut.tif"), "wb") as f:
            f.write(data[: len(data) // 3])
        with open(p("garbage.tif"), "wb") as f:
            f.write(b"II*\x00" + b"\x07" * 100)
        asc = "ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 5 6\n7 8 9\n"
        with open(p("grid.asc"), "w") as f:
            f.write(asc)
        with open(p("grid.prj"), "w") as f:
            f.write("not a coordinate system")
        rot = gdal.GetDriverByName("GTiff").Create(p("rotated.tif"), 8, 8, 1, gdal.GDT_Float32)
        rot.SetGeoTransform((0, 1, 0.2, 8, 0.1, -1))
        rot = None
        for name, words in (("rgb.tif", "3 bands"), ("photo.png", "3 bands"), ("nodata.tif", "every cell is nodata"),
                            ("pixel.tif", "1 x 1 cells"), ("cut.tif", "cannot read"), ("garbage.tif", "cannot read"),
                            ("grid.asc", "CRS cannot be read"), ("rotated.tif", "rotated")):
            out = p(name + ".png")
            r = run("render", p(name), "-o", out)
            check(r.returncode == 1 and r.stderr.startswith("aer: ") and words in r.stderr and not os.path.exists(out),
                  f"{name}: exit {r.returncode}, {r.stderr.strip()!r}, output {'written' if os.path.exists(out) else 'absent'}")
        r = run("info", p("dem.tif"), "--z-scale", "0")
        check(r.returncode == 1 and "--z-scale" in r.stderr, f"--z-scale 0: exit {r.returncode}, {r.stderr.strip()!r}")

    for f in failures:
        print("FAIL:", f)
    print("dem_test: " + (f"{len(failures)} failed" if failures else "all checks passed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
