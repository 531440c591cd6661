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
        # The adaptive style bakes a DEM on its grid: aer info gives its levels' scales in metres
        # (1.26 cells, an octave a level) and the tiles' overlap, not a hierarchy.
        if j:
            g = j.get("grid_levels", [])
            cell = math.sqrt(ex * ey)
            check(len(g) >= 2 and "levels" not in j and
                  all(abs(l["sigma_m"] - 1.26 * cell * 2 ** k) < 1e-6 * cell for k, l in enumerate(g)) and
                  j["tile_overlap"] > 3 * g[-1]["sigma_m"] / ey,
                  f"grid levels {g}, overlap {j.get('tile_overlap')}")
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

        # 7. aer map: the DEM's own grid and CRS, the pixels aer render draws with the same
        # orthographic camera, nodata transparent; PNG with its world file; --resolution.
        def bands(path):
            ds = gdal.Open(path)
            return ds, ds.ReadAsArray().astype(float)

        for method in ("aer", "hillshade"):
            r = run("map", p("dem.tif"), "--method", method, "-o", p(f"map-{method}.tif"))
            check(r.returncode == 0, f"map {method}: {r.stderr.strip()}")
            if r.returncode != 0:
                continue
            ds, m = bands(p(f"map-{method}.tif"))
            src = gdal.Open(p("dem.tif"))
            check(ds.GetGeoTransform() == src.GetGeoTransform(), f"map geotransform {ds.GetGeoTransform()}")
            check(ds.GetSpatialRef().IsSame(src.GetSpatialRef()) == 1, "map CRS differs from the DEM's")
            check(m.shape == (2, H, W), f"map bands {m.shape}")
            drawn = render(p("dem.tif"), method, f"render-{method}.png")
            if drawn is not None:
                # The outer rows and columns' centres lie on the mesh's edge, where the rasteriser
                # draws some and not others: filled from their neighbours.
                d = np.abs(m[0][1:-1, 1:-1] - drawn[1:-1, 1:-1])
                check(d.max() == 0, f"map {method}: {int(d.max())}/255 off aer render's pixels")
                for edge, inner in ((m[0][0], m[0][1]), (m[0][-1], m[0][-2]), (m[0][:, 0], m[0][:, 1]), (m[0][:, -1], m[0][:, -2])):
                    check(np.abs(edge - inner).mean() < 12, f"map {method}: an outer row or column not filled")
            check((m[1] == 255).all(), f"map {method}: alpha not opaque everywhere")
        again = run("map", p("dem.tif"), "-o", p("map-again.tif"))
        with open(p("map-aer.tif"), "rb") as f1, open(p("map-again.tif"), "rb") as f2:
            check(again.returncode == 0 and f1.read() == f2.read(), "map: the same input gives other bytes")
        # Geographic with nodata: cells not square in metres, nodata transparent.
        r = run("map", p("geo.tif"), "--method", "hillshade", "-o", p("map-geo.tif"))
        check(r.returncode == 0, f"map geo: {r.stderr.strip()}")
        if r.returncode == 0:
            ds, m = bands(p("map-geo.tif"))
            valid = height() * 0 == 0
            valid[5:12, 20:31] = False
            check(((m[1] == 255) == valid).all(), f"map geo: alpha differs from the valid cells at {int(((m[1] == 255) != valid).sum())}")
            lat0 = 46.05 - 0.0003 * H / 2
            ex = R * math.cos(math.radians(lat0)) * math.radians(0.0003)
            ey = R * math.radians(0.0003)
            with open(p("geo-cam.json"), "w") as f:
                json.dump({"eye": [0, 0, 5000], "target": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 40,
                           "projection": "ortho", "ortho_height": H * ey, "ortho_width": W * ex}, f)
            r = run("render", p("geo.tif"), "--method", "hillshade", "--camera", p("geo-cam.json"),
                    "--size", f"{W}x{H}", "-o", p("geo-render.png"))
            if r.returncode == 0:
                drawn = grey(p("geo-render.png"))
                inner = valid.copy()
                inner[0, :] = inner[-1, :] = inner[:, 0] = inner[:, -1] = False
                inner[4:13, 19:32] = False  # round the hole, its edge pixels are filled
                d = np.abs(m[0] - drawn)[inner]
                check(d.max() == 0, f"map geo: {int(d.max())}/255 off aer render's pixels (ortho_width)")
        r = run("map", p("dem.tif"), "--resolution", "20", "-o", p("map-20.tif"))
        if r.returncode == 0:
            ds = gdal.Open(p("map-20.tif"))
            check((ds.RasterXSize, ds.RasterYSize) == (W // 2, H // 2) and ds.GetGeoTransform() == (500000.0, 20.0, 0, 5100000.0, 0, -20.0),
                  f"--resolution 20: {ds.RasterXSize} x {ds.RasterYSize}, {ds.GetGeoTransform()}")
        else:
            failures.append(f"--resolution 20: {r.stderr.strip()}")
        r = run("map", p("dem.tif"), "-o", p("map.png"))
        if r.returncode == 0:
            world = [float(v) for v in open(p("map.pgw")).read().split()]
            check(world == [CELL, 0, 0, -CELL, 500000.0 + CELL / 2, 5100000.0 - CELL / 2], f"world file {world}")
            check(os.path.exists(p("map.prj")), "no .prj beside the PNG")
            ds = gdal.Open(p("map.png"))
            check(ds.RasterCount == 4 and ds.GetGeoTransform() == (500000.0, CELL, 0, 5100000.0, 0, -CELL),
                  f"PNG map as GDAL reads it: {ds.RasterCount} bands, {ds.GetGeoTransform()}")
        else:
            failures.append(f"map png: {r.stderr.strip()}")
        # A south-up DEM's map keeps its grid: its rows are the north-up map's, reversed.
        r = run("map", p("south.tif"), "--method", "hillshade", "-o", p("map-south.tif"))
        r2 = run("map", p("dem.tif"), "--method", "hillshade", "-o", p("map-north.tif"))
        if r.returncode == 0 and r2.returncode == 0:
            ds, south = bands(p("map-south.tif"))
            _, north = bands(p("map-north.tif"))
            check(ds.GetGeoTransform()[5] == CELL and np.abs(south[0][::-1] - north[0])[1:-1, 1:-1].max() <= 1,
                  "south-up map is not the north-up one flipped")
        # Overviews on a map large enough for them.
        yb, xb = np.mgrid[0:600, 0:520].astype(float)
        write(p("big.tif"), 20 * np.sin(xb / 40) * np.cos(yb / 30), 32633, (0, 1, 0, 600, 0, -1))
        r = run("map", p("big.tif"), "--method", "hillshade", "--overviews", "-o", p("big-map.tif"))
        if r.returncode == 0:
            big = gdal.Open(p("big-map.tif"))  # kept: a band outlives no dataset
            check(big.GetRasterBand(1).GetOverviewCount() >= 1, "--overviews: none")
            big = None
        else:
            failures.append(f"map --overviews: {r.stderr.strip()}")
        # Tiles (SPEC §10): every method gives the whole map within 1/255 (the float rounding of
        # another camera and of running sums begun elsewhere) with its default overlap: 2 cells
        # for those whose pixels depend on the cells next to them, the grid bake's support for
        # aer, whose gains and frame come from a first pass over every tile (SPEC §10). Real
        # DEMs too: the lidar crop and the 1" SRTM (geographic, nodata) of the corpus.
        corpus = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "dem")
        cases = [(p(n), m, "16") for n in ("dem.tif", "geo.tif")
                 for m in ("hillshade", "hillshade-multi", "lambert", "aer")]
        cases += [(os.path.join(corpus, "lidar-slovenia-1m.tif"), "aer", "100"),
                  (os.path.join(corpus, "srtm1-wuerzburg.tif"), "aer", "64")]
        for k, (dem_path, method, size) in enumerate(cases):
            whole, tiled = p(f"whole-{k}.tif"), p(f"tiled-{k}.tif")
            r1 = run("map", dem_path, "--method", method, "-o", whole)
            r2 = run("map", dem_path, "--method", method, "--tile", size, "-o", tiled)
            if r1.returncode or r2.returncode:
                failures.append(f"tiles {method} {dem_path}: {r1.stderr.strip()} {r2.stderr.strip()}")
                continue
            a = gdal.Open(whole).ReadAsArray().astype(int)
            b = gdal.Open(tiled).ReadAsArray().astype(int)
            check((a[1] == b[1]).all(), f"tiles {method} {dem_path}: other cells transparent")
            d = np.abs(a[0] - b[0])[a[1] == 255]
            check(d.max() <= 1, f"tiles {method} {dem_path}: {d.max()}/255 off the whole map")
            if method == "aer" and k == 3:
                again = run("map", dem_path, "--tile", size, "-o", p("tiled-again.tif"))
                with open(tiled, "rb") as f1, open(p("tiled-again.tif"), "rb") as f2:
                    check(again.returncode == 0 and f1.read() == f2.read(), "aer tiles: other bytes the second time")
                # Too small an overlap is said, and then the tiles do differ from the whole map.
                short = run("map", dem_path, "--tile", size, "--overlap", "2", "-o", p("tiled-short.tif"))
                c = gdal.Open(p("tiled-short.tif")).ReadAsArray().astype(int) if short.returncode == 0 else a
                check(short.returncode == 0 and "--overlap 2" in short.stderr and
                      np.abs(a[0] - c[0])[a[1] == 255].max() > 1,
                      f"aer tiles with overlap 2: {short.stderr.strip()!r}")
        for args, words in ((("--tile", "16", "--resolution", "20"), "--resolution"), (("--tile", "1"), "tile")):
            r = run("map", p("dem.tif"), *args, "-o", p("bad-tile.tif"))
            check(r.returncode != 0 and words in r.stderr and not os.path.exists(p("bad-tile.tif")),
                  f"map {' '.join(args)}: exit {r.returncode}, {r.stderr.strip()!r}")

        # A DEM's .aer keeps its grid, CRS and --z-scale (format version 8): aer map draws it as it
        # draws the raster, and --check-source reads the raster with the stored --z-scale.
        r = run("bake", p("geo.tif"), "--z-scale", "2", "-o", p("geo.aer"))
        j = info(p("geo.aer"))
        if r.returncode == 0 and j:
            check(j["format_version"] == 8 and j["dem"]["z_scale"] == 2 and j["dem"]["crs_authority"] == "EPSG:4326"
                  and j["dem"]["size"] == [W, H], f"DEM .aer: version {j['format_version']}, dem {j.get('dem')}")
            r1 = run("map", p("geo.aer"), "-o", p("map-aer1.tif"))
            r2 = run("map", p("geo.tif"), "--z-scale", "2", "-o", p("map-aer2.tif"))
            with open(p("map-aer1.tif"), "rb") as f1, open(p("map-aer2.tif"), "rb") as f2:
                check(r1.returncode == 0 and r2.returncode == 0 and f1.read() == f2.read(),
                      f"map of the DEM's .aer is not the raster's: {r1.stderr.strip()} {r2.stderr.strip()}")
            r = run("info", p("geo.aer"), "--check-source", p("geo.tif"))
            check(r.returncode == 0, f"--check-source of a DEM's .aer: {r.stderr.strip()}")
        else:
            failures.append(f"bake of a DEM: {r.stderr.strip()}")

        # 8. Real DEMs of the corpus (tests/data/dem/README.md): what aer info says, and the lidar's
        # maps against gdaldem's own on the same grid.
        data = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "dem")
        for name, authority, kind, share in (("lidar-slovenia-1m.tif", "EPSG:3794", "Float32", 46 / 65536),
                                              ("srtm1-wuerzburg.tif", "EPSG:4326", "Float32", None),
                                              ("srtm1-wuerzburg-int16.tif", "EPSG:4326", "Int16", None)):
            j = info(os.path.join(data, name))
            if not j:
                continue
            d = j["dem"]
            ds = gdal.Open(os.path.join(data, name))
            band = ds.ReadAsArray().astype(float)
            nodata = ds.GetRasterBand(1).GetNoDataValue()
            ds = None
            invalid = ~np.isfinite(band) | (band == nodata)
            check(d["crs_authority"] == authority and d["data_type"] == kind and d["geographic"] == (authority == "EPSG:4326"),
                  f"{name}: {d['crs_authority']}, {d['data_type']}")
            check(abs(d["nodata_share"] - invalid.mean()) < 1e-12, f"{name}: nodata share {d['nodata_share']} vs {invalid.mean()}")
            check(abs(d["height_range"][0] - band[~invalid].min()) < 1e-3 and abs(d["height_range"][1] - band[~invalid].max()) < 1e-3,
                  f"{name}: heights {d['height_range']}")
        # Every command that takes a mesh takes a DEM: eval tags its cells by the height's bands.
        srtm = os.path.join(data, "srtm1-wuerzburg-int16.tif")
        r = run("eval", srtm, "--elevation", "90", "--projection", "ortho", "--distances", "2", "--size", "240x160",
                "--ssaa", "1", "--methods", "lambert,aer,hillshade", "--json")
        if r.returncode == 0:
            j = json.loads(r.stdout)
            check(j["tags"] != "feature" and all(j["scale"][c]["mask_pixels"][0] > 0 for c in ("small", "mid", "large")),
                  f"eval of a DEM: tags {j['tags']}, masks {[j['scale'][c]['mask_pixels'] for c in ('small', 'mid', 'large')]}")
        else:
            failures.append(f"eval of a DEM: {r.stderr.strip()}")
        # compare draws every method, Exaggerated Shading's smoothing included (a flood fill of
        # some 6,400 vertices a vertex): on the 48 x 40 test DEM, not the 240 x 160 one, where it
        # took 2.8 s of this test (11 s under the sanitizers) for the same code after the read.
        for args in (("export", srtm, "-o", p("srtm.glb")), ("compare", p("dem.tif"), "-o", p("dem-cmp.png"), "--distances", "2"),
                     ("debug-export", srtm, "-o", p("srtm-patches.ply"))):
            r = run(*args)
            check(r.returncode == 0 and os.path.getsize(args[-1] if args[0] != "compare" else p("dem-cmp.png")) > 0,
                  f"aer {args[0]} of a DEM: {r.stderr.strip()}")
        lidar = os.path.join(data, "lidar-slovenia-1m.tif")
        for method, flags in (("hillshade", []), ("hillshade-multi", ["-multidirectional"])):
            subprocess.run(["gdaldem", "hillshade", "-q", *flags, lidar, p("lidar-" + method + ".tif")], check=True)
            r = run("map", lidar, "--method", method, "-o", p("lidar-map-" + method + ".tif"))
            if r.returncode != 0:
                failures.append(f"map lidar {method}: {r.stderr.strip()}")
                continue
            anchor = grey(p("lidar-" + method + ".tif"))
            m = gdal.Open(p("lidar-map-" + method + ".tif")).ReadAsArray().astype(float)
            inside = (anchor > 0) & (m[1] == 255)
            inside[0, :] = inside[-1, :] = inside[:, 0] = inside[:, -1] = False
            signed = (m[0] - (anchor - 1) / 254 * 255)[inside]
            # Measured: mean |diff| 1.63 and 1.67/255, signed 0.07: on 1 m lidar the normals differ
            # cell by cell (aer's vertex normal, gdaldem's Horn gradient; Horn against plain central
            # differences differs by 2.2 on the same cells), with no bias and no shift.
            check(np.abs(signed).mean() <= 2.0 and abs(signed.mean()) <= 0.5,
                  f"lidar {method} map: mean |diff| {np.abs(signed).mean():.2f}, mean {signed.mean():.2f} of 255 against gdaldem")

        # 9. Not DEMs: a clear message, exit 1, nothing written.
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
        subprocess.run([aer, "gen", "relief-sphere", "-o", p("sphere.ply")], check=True, capture_output=True)
        subprocess.run([aer, "bake", p("sphere.ply"), "-o", p("sphere.aer")], check=True, capture_output=True)
        for args, words in (((p("dem.tif"), "-o", p("m.jpg")), "GeoTIFF"), ((p("photo.png"), "-o", p("m2.tif")), "3 bands"),
                            ((p("sphere.ply"), "-o", p("m3.tif")), "not a DEM"),
                            ((p("sphere.aer"), "-o", p("m4.tif")), "not baked from a DEM")):
            r = run("map", *args)
            check(r.returncode == 1 and words in r.stderr and not os.path.exists(args[-1]),
                  f"map {os.path.basename(args[0])} -o {os.path.basename(args[-1])}: exit {r.returncode}, {r.stderr.strip()!r}")
        r = run("info", p("dem.tif"), "--z-scale", "0")
        check(r.returncode == 1 and "--z-scale" in r.stderr, f"--z-scale 0: exit {r.returncode}, {r.stderr.strip()!r}")

    for f in failures:
        print("FAIL:", f)
    print("dem_test: " + (f"{len(failures)} failed" if failures else "all checks passed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
