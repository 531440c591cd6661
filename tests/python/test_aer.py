"""The Python module `aer` (issue 17), with pytest: arrays in and out, the same images and files as
the command line, errors as exceptions, the GIL released while baking and rendering.
Run by CTest (tests/CMakeLists.txt) with PYTHONPATH=<build>/python and AER_BINARY=<build>/aer."""
import json
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import aer

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from pngread import read_png  # noqa: E402

AER = os.environ.get("AER_BINARY", "aer")


def run(*args):
    subprocess.run([AER, *map(str, args)], check=True, capture_output=True)


@pytest.fixture(scope="module")
def sphere(tmp_path_factory):
    path = tmp_path_factory.mktemp("aer") / "sphere.ply"
    run("gen", "relief-sphere", "--faces", 4000, "-o", path)
    return path


def grid(n):
    """An n x n height field as numpy arrays: vertices (n+1)^2 x 3 float64, faces 2 n^2 x 3 int64."""
    xs, ys = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    zs = 0.05 * np.sin(12 * xs) * np.cos(9 * ys)
    vertices = np.stack([xs.ravel(), ys.ravel(), zs.ravel()], axis=1)
    i = np.arange(n * n)
    a = (i // n) * (n + 1) + i % n
    faces = np.concatenate([np.stack([a, a + 1, a + n + 2], 1), np.stack([a, a + n + 2, a + n + 1], 1)])
    return vertices, faces


def test_arrays_round_trip_without_copies(sphere):
    vertices, faces = grid(20)
    bake = aer.bake(vertices, faces)
    assert bake.vertices.dtype == np.float32 and bake.faces.dtype == np.uint32
    np.testing.assert_array_equal(bake.vertices, vertices.astype(np.float32))
    np.testing.assert_array_equal(bake.faces, faces)
    assert bake.stats["faces"] == len(faces) and bake.stats["vertices"] == len(vertices)
    # Views of the bake's own storage: read-only, kept alive by the array.
    view = bake.vertices
    assert not view.flags.writeable and view.base is not None
    with pytest.raises(ValueError):
        view[0, 0] = 1.0
    del bake
    assert view.shape == (len(vertices), 3) and float(view[1, 0]) == pytest.approx(0.05)
    mesh = aer.load(str(sphere))
    assert mesh.vertices.shape[1] == 3 and mesh.features is not None and len(mesh.features) == len(mesh.faces)
    assert aer.Mesh(mesh.vertices, mesh.faces).faces.tolist() == mesh.faces.tolist()
    levels = aer.bake(mesh).shading
    assert all(level.dtype == np.uint8 and len(level) == len(mesh.vertices) for level in levels)
    paper = aer.bake(mesh, style="paper")
    assert paper.style == "paper" and all(len(level) == len(mesh.faces) for level in paper.shading)


def test_files_and_images_equal_the_command_line(sphere, tmp_path):
    run("bake", sphere, "-o", tmp_path / "cli.aer")
    bake = aer.bake(aer.load(str(sphere)))
    bake.save(str(tmp_path / "py.aer"))
    assert (tmp_path / "py.aer").read_bytes() == (tmp_path / "cli.aer").read_bytes()
    opened = aer.open(str(tmp_path / "cli.aer"))
    assert opened.stats == bake.stats

    run("render", tmp_path / "cli.aer", "-o", tmp_path / "cam.png", "--size", "160x120", "--azimuth", 70,
        "--elevation", 20, "--distance", 2.2, "--save-camera", tmp_path / "cam.json")
    for method in ("aer", "lambert", "radiance-scaling"):
        run("render", tmp_path / "cli.aer", "-o", tmp_path / f"{method}.png", "--size", "160x120",
            "--camera", tmp_path / "cam.json", "--method", method)
        cli = read_png(tmp_path / f"{method}.png")[:, :, :3]
        image = aer.render(opened, camera=str(tmp_path / "cam.json"), size=(160, 120), method=method)
        assert image.shape == (120, 160, 3) and image.dtype == np.uint8
        assert np.array_equal(image, cli), method
    # The same camera as a dict, and the default orbit of a mesh baked on the fly.
    camera = json.loads((tmp_path / "cam.json").read_text())
    assert np.array_equal(aer.render(opened, camera=camera, size=(160, 120)), read_png(tmp_path / "aer.png")[:, :, :3])
    run("render", sphere, "-o", tmp_path / "default.png", "--size", "96x64")
    mesh = aer.load(str(sphere))
    image = aer.render(mesh, size=(96, 64))
    assert np.array_equal(image, read_png(tmp_path / "default.png")[:, :, :3])
    aer.save_image(str(tmp_path / "saved.png"), image)  # the CLI's PNG writer: the same file
    assert (tmp_path / "saved.png").read_bytes() == (tmp_path / "default.png").read_bytes()
    # The blend of that frame, as aer render --json reports it.
    out = subprocess.run([AER, "render", str(tmp_path / "cli.aer"), "-o", str(tmp_path / "j.png"), "--size", "160x120",
                          "--camera", str(tmp_path / "cam.json"), "--json"], check=True, capture_output=True, text=True)
    blend = json.loads(out.stdout)["blend"]
    weights = aer.weights(opened, camera=camera, size=(160, 120))
    assert weights["levels"] == pytest.approx(blend["levels"]) and weights["view"] == pytest.approx(blend["view"])
    # SPEC §9 (the adaptive style): independent gains on a whole view light, not shares.
    assert weights["gains"] and weights["view"] == 1.0
    assert all(0.0 <= g <= 1.0 for g in weights["level_weights"]) and max(weights["level_weights"]) > 0.0
    # The sphere seen from 30 degrees does not face the camera on the whole: exposure 1, B on
    # both sides; a gently rolling height field from straight above does: exposed down toward a
    # hillshade's ground (mean n . v near 1: exposure near 0.72), its lightening bounded below white.
    assert weights["exposure"] == 1.0 and weights["bright_share"] == 0.0 and weights["bound"] == 1.0
    vertices, faces = grid(40)
    vertices[:, 2] *= 0.2
    top = aer.weights(aer.bake(aer.Mesh(vertices, faces)), size=(160, 120), elevation=90.0, projection="ortho")
    assert 0.72 <= top["exposure"] < 0.76 and top["bright_share"] == 1.0


def test_bad_arguments_raise_value_error_and_bad_data_aer_error(sphere, tmp_path):
    vertices, faces = grid(4)
    cases = [
        (lambda: aer.bake(vertices[:, :2], faces), "vertices must be an (n, 3) array"),
        (lambda: aer.bake(vertices, faces[:, :2]), "faces must be an (m, 3) array"),
        (lambda: aer.bake(vertices, faces.astype(float)), "faces must be an integer array"),
        (lambda: aer.bake(vertices, faces + 100), "out of range (25 vertices)"),
        (lambda: aer.bake(vertices, faces, zenith=95), "zenith_deg must be in (0, 90)"),
        (lambda: aer.bake(vertices, faces, style="cartoon"), "cartoon"),
        (lambda: aer.bake(vertices, faces, up="w"), "up axis \"w\""),
        (lambda: aer.render((vertices, faces), method="phong"), "unknown method \"phong\""),
        (lambda: aer.render((vertices, faces), size=(0, 10)), "size must be (width, height)"),
        (lambda: aer.render((vertices, faces), camera={"eye": [0, 0, 1]}), "camera"),
        (lambda: aer.weights(aer.bake(vertices, faces), weight="cubic"), "weight \"cubic\""),
    ]
    for call, words in cases:
        with pytest.raises(ValueError) as info:
            call()
        assert words in str(info.value)
    with pytest.raises(TypeError, match="unexpected keyword argument 'zenit'"):
        aer.bake(vertices, faces, zenit=70)
    with pytest.raises(aer.Error, match="no such file"):
        aer.load(str(tmp_path / "missing.ply"))
    (tmp_path / "junk.aer").write_bytes(b"not a bake at all")
    with pytest.raises(aer.Error, match="not an aer file"):
        aer.open(str(tmp_path / "junk.aer"))
    bad = vertices.copy()
    bad[3, 2] = np.nan
    with pytest.raises(aer.Error, match="non-finite coordinate"):
        aer.bake(bad, faces)
    assert issubclass(aer.Error, RuntimeError)


def test_the_gil_is_released_while_baking_and_rendering(tmp_path):
    run("gen", "terrain", "--faces", 300000, "-o", tmp_path / "t.ply")
    mesh = aer.load(str(tmp_path / "t.ply"))

    def ticks_during(call):
        """How often a second Python thread got to run while call() ran, and for how long it ran."""
        ticks, stop = [0], threading.Event()

        def count():
            while not stop.is_set():
                ticks[0] += 1
                time.sleep(0.001)

        thread = threading.Thread(target=count)
        thread.start()
        start = time.monotonic()
        result = call()
        seconds = time.monotonic() - start
        stop.set()
        thread.join()
        return result, ticks[0], seconds

    bake, ticks, seconds = ticks_during(lambda: aer.bake(mesh))
    # Held, the GIL would let the counter run only around the call: a handful of ticks. Released,
    # it ticks all along (about once per 1.1 ms; a third of that on a loaded machine).
    assert seconds > 0.1 and ticks >= 0.3 * seconds / 0.0011, (ticks, seconds)
    image, ticks, seconds = ticks_during(lambda: aer.render(bake, size=(1024, 1024), ssaa=2))
    assert image.shape == (1024, 1024, 3)
    assert seconds > 0.1 and ticks >= 0.3 * seconds / 0.0011, (ticks, seconds)


def test_the_readme_example_runs(tmp_path, monkeypatch):
    """The README's Python example, as it is written there, in a scratch directory."""
    readme = open(os.path.join(os.path.dirname(__file__), "..", "..", "README.md")).read()
    start = readme.index("## Using aer from Python")
    code = readme[readme.index("```python\n", start) + 10:]
    code = code[:code.index("```")]
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    assert read_png(tmp_path / "distances.png").shape == (320, 960, 4)
    assert aer.open(str(tmp_path / "wave.aer")).stats["faces"] == 80000


def test_export_for_the_web(tmp_path, sphere):
    bake = aer.bake(aer.load(str(sphere)))
    (tmp_path / "py").mkdir()
    bake.export(str(tmp_path / "py" / "sphere.glb"))
    run("export", sphere, "-o", tmp_path / "cli.glb")
    # The same file as the command line writes (which names the mesh after its input, Bake.export
    # after its output: "sphere" both).
    glb = (tmp_path / "py" / "sphere.glb").read_bytes()
    assert glb[:4] == b"glTF"
    assert glb == (tmp_path / "cli.glb").read_bytes()
    assert aer.load(str(tmp_path / "py" / "sphere.glb")).faces.shape == bake.faces.shape
    bake.export(str(tmp_path / "plain.glb"), compress=False)
    assert len((tmp_path / "plain.glb").read_bytes()) > 2 * len(glb)
    bake.export(str(tmp_path / "view.html"))
    assert b'<script id="aer-model"' in (tmp_path / "view.html").read_bytes()
    with pytest.raises(ValueError, match="export writes .glb"):
        bake.export(str(tmp_path / "model.obj"))
    with pytest.raises(aer.Error, match="--style adaptive"):
        aer.bake(aer.load(str(sphere)), style="paper").export(str(tmp_path / "paper.glb"))


def test_paths_may_be_path_objects(tmp_path, sphere):
    """Every path argument takes a str or an os.PathLike (pathlib.Path), as open() does."""
    mesh = aer.load(sphere)  # a pathlib.Path from the fixture
    assert mesh.faces.shape == aer.load(str(sphere)).faces.shape
    bake = aer.bake(mesh)
    bake.save(tmp_path / "s.aer")
    assert aer.open(tmp_path / "s.aer").faces.shape == bake.faces.shape
    bake.export(tmp_path / "s.glb")
    assert (tmp_path / "s.glb").read_bytes()[:4] == b"glTF"
    run("render", tmp_path / "s.aer", "-o", tmp_path / "c.png", "--size", "32x32",
        "--save-camera", tmp_path / "cam.json")
    image = aer.render(bake, camera=tmp_path / "cam.json", size=(32, 32))
    assert np.array_equal(image, aer.render(bake, camera=str(tmp_path / "cam.json"), size=(32, 32)))
    aer.save_image(tmp_path / "i.png", image)
    assert (tmp_path / "i.png").exists()
    with pytest.raises(TypeError):
        aer.load(3)


def test_a_dem_raster_loads_as_its_height_field(tmp_path):
    # SPEC §10 through GDAL: a 4 x 3 GeoTIFF (10 m cells, one nodata cell) is 11 vertices and
    # the squares of four valid cells, x east and y north from the centre, heights times z_scale.
    gdal = pytest.importorskip("osgeo.gdal")
    z = np.arange(12, dtype=np.float32).reshape(3, 4) * 2.0
    z[0, 3] = -9999.0
    ds = gdal.GetDriverByName("GTiff").Create(str(tmp_path / "dem.tif"), 4, 3, 1, gdal.GDT_Float32)
    ds.SetGeoTransform((1000.0, 10.0, 0, 2000.0, 0, -10.0))
    ds.GetRasterBand(1).SetNoDataValue(-9999.0)
    ds.GetRasterBand(1).WriteArray(z)
    ds = None
    mesh = aer.load(tmp_path / "dem.tif", z_scale=2.0)
    v = np.asarray(mesh.vertices)
    assert v.shape == (11, 3)
    assert np.asarray(mesh.faces).shape == (2 * 5, 3)  # 6 squares, one has the nodata corner
    assert v[:, 0].min() == -15.0 and v[:, 0].max() == 15.0
    assert v[:, 1].min() == -10.0 and v[:, 1].max() == 10.0
    assert v[0].tolist() == [-15.0, 10.0, 0.0]  # north-west cell first
    assert v[:, 2].max() == 2.0 * 22.0
    with pytest.raises(aer.Error, match="z-scale"):
        aer.load(tmp_path / "dem.tif", z_scale=0.0)


def test_map_gives_what_aer_map_writes(tmp_path):
    # SPEC §10: aer.map draws and writes the same map as the command line, byte for byte.
    dem = os.path.join(os.path.dirname(__file__), "..", "data", "dem", "srtm1-wuerzburg-int16.tif")
    out = aer.map(dem, tmp_path / "py.tif", method="hillshade")
    assert out["grey"].shape == (160, 240) and out["alpha"].dtype == np.uint8
    assert 0.05 < (out["alpha"] == 0).mean() < 0.15  # the nodata cells, transparent
    assert out["geotransform"][1] == pytest.approx(0.000278) and "WGS 84" in out["crs_wkt"]
    subprocess.run([os.environ.get("AER_BINARY", "aer"), "map", dem, "--method", "hillshade",
                    "-o", str(tmp_path / "cli.tif")], check=True, capture_output=True)
    assert (tmp_path / "py.tif").read_bytes() == (tmp_path / "cli.tif").read_bytes()
    with pytest.raises(aer.Error, match="not a DEM"):
        aer.map(os.path.join(os.path.dirname(__file__), "..", "data", "odd", "ascii_odd_spacing.stl"))
    # An output that cannot be written is refused before the DEM is read, not after the map is
    # drawn: here the DEM does not even exist, and the error is the output's.
    for draw in (aer.map, aer.map_tiles):
        with pytest.raises(aer.Error, match="nodir does not exist"):
            draw(tmp_path / "gone.tif", tmp_path / "nodir" / "m.tif")
    with pytest.raises(aer.Error, match="is a directory"):
        aer.check_writable_path(tmp_path)
    aer.check_writable_path(tmp_path / "fine.tif")
    assert not (tmp_path / "fine.tif").exists()


def test_map_tiles_on_a_dask_cluster_gives_the_bytes_of_one_process(tmp_path):
    # SPEC §10: tiles are independent; a LocalCluster of two worker processes draws the map
    # aer.map_tiles draws in this process byte for byte, and aer map --tile on the command line
    # its pixels (the command writes the file strip by strip: its blocks lie in another order).
    from distributed import Client, LocalCluster

    dem = os.path.join(os.path.dirname(__file__), "..", "data", "dem", "lidar-slovenia-1m.tif")
    one = aer.map_tiles(dem, tmp_path / "one.tif", tile=64)
    assert one["tiles"] == 16 and one["grey"].shape == (256, 256)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        two = aer.map_tiles(dem, tmp_path / "two.tif", client=client, tile=64)
        ran_on = client.run(os.getpid)
    assert len(ran_on) == 2 and os.getpid() not in ran_on.values()
    assert (one["grey"] == two["grey"]).all()
    assert (tmp_path / "one.tif").read_bytes() == (tmp_path / "two.tif").read_bytes()
    subprocess.run([os.environ.get("AER_BINARY", "aer"), "map", dem, "--tile", "64", "-o",
                    str(tmp_path / "cli.tif")], check=True, capture_output=True)
    from osgeo import gdal
    a, b = gdal.Open(str(tmp_path / "one.tif")), gdal.Open(str(tmp_path / "cli.tif"))
    assert (a.ReadAsArray() == b.ReadAsArray()).all()
    assert a.GetGeoTransform() == b.GetGeoTransform() and a.GetProjection() == b.GetProjection()


def test_a_models_own_colours_render_as_the_command_line_draws_them(tmp_path):
    # SPEC §11: a coloured model (Khronos VertexColorTest: a texture times vertex colours) renders
    # with its colours as aer render does, and colour=False gives the grey of --no-colour.
    model = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "appearance",
                         "VertexColorTest.glb")
    run("bake", model, "-o", tmp_path / "vc.aer", "--up", "y")
    bake = aer.open(str(tmp_path / "vc.aer"))
    for flags, colour in (([], True), (["--no-colour"], False)):
        out = tmp_path / f"colour-{colour}.png"
        run("render", tmp_path / "vc.aer", "-o", out, "--size", "128x96", *flags)
        image = aer.render(bake, size=(128, 96), colour=colour)
        assert np.array_equal(image, read_png(out)[:, :, :3]), flags
    spread = lambda im: (im.max(axis=2).astype(int) - im.min(axis=2)).max()  # noqa: E731
    coloured = read_png(tmp_path / "colour-True.png")[:, :, :3]
    grey = read_png(tmp_path / "colour-False.png")[:, :, :3]
    assert spread(coloured) > 100 and spread(grey) <= 2
