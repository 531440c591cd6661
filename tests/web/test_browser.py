#!/usr/bin/env python3
"""The web viewer in a real browser (issue 16): pages of `aer export -o view.html` opened in
headless Chromium (SwiftShader's WebGL2) and compared with `aer render --camera` of the same
camera and size (Mesa's OpenGL): mean absolute difference <= 2/255 and 99% of the object's pixels
within 8/255. Two rasterisers differ at edges; nothing else may.

    test_browser.py AER_BINARY WORK_DIR

Also checks the page's contract: document.title "aer: error: <why>" for a bad fragment and
without WebGL2, and a page with no fragment (panel, window size) reaching "aer: ready".
Run by CTest (tests/CMakeLists.txt, browser)."""
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.parse

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.dirname(HERE))
from browser_shot import Browser  # noqa: E402
from pngread import read_png  # noqa: E402

BACKGROUND = 20  # round(0.08 * 255): aer render's and the page's background


def run(aer, *args):
    result = subprocess.run([aer, *map(str, args)], capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"test_browser: aer {' '.join(map(str, args))}: {result.stderr.strip()}")
    return result.stdout


def fragment(camera_path, width, height, method):
    camera = json.dumps(json.load(open(camera_path)), separators=(",", ":"))
    text = f"camera={urllib.parse.quote(camera, safe='')}&size={width}x{height}"
    return text + (f"&method={method}" if method != "aer" else "")


def compare(reference, shot):
    a = read_png(reference)[:, :, :3].astype(np.int32)
    b = read_png(shot)[:, :, :3].astype(np.int32)
    assert a.shape == b.shape, f"{a.shape} vs {b.shape}"
    diff = np.abs(a - b)
    obj = (np.abs(a - BACKGROUND).max(axis=2) > 0) | (np.abs(b - BACKGROUND).max(axis=2) > 0)
    within = float((diff.max(axis=2)[obj] <= 8).mean()) if obj.any() else 0.0
    return float(diff.mean()), within, int(obj.sum())


def horizontal_angle(a, b, up):
    """Signed angle in degrees from a to b about up (counter-clockwise seen from up's tip)."""
    a, b, up = (np.asarray(v, float) for v in (a, b, up))
    a = a - a.dot(up) * up
    b = b - b.dot(up) * up
    return float(np.degrees(np.arctan2(np.cross(a, b).dot(up), a.dot(b))))


def interaction(browser, page_url, p):
    """Orbit, pan, zoom, reset and the method switch, through real input events; each must move
    the camera as camera_controller.hpp says (left drag: 0.3 degrees per pixel, the model turning
    with the cursor; shift+drag: pan; a wheel step: distance x 0.9; R: home)."""
    failures = []
    page = browser.open(page_url + "#size=320x240", 320, 240)
    try:
        def frames():
            return page.evaluate("window.aerViewer.frames")

        def after(action):
            before = frames()
            action()
            for _ in range(200):
                if frames() > before:
                    return page.evaluate("window.aerViewer.pose()")
                time.sleep(0.02)
            raise RuntimeError("the page drew no new frame after an input event")

        def distance(pose):
            return float(np.linalg.norm(np.subtract(pose["eye"], pose["target"])))

        home = page.evaluate("window.aerViewer.pose()")
        open(p("interaction-home.png"), "wb").write(page.screenshot())
        up = home["up"]
        turned = after(lambda: page.drag(100, 120, 200, 120))
        angle = horizontal_angle(np.subtract(home["eye"], home["target"]),
                                 np.subtract(turned["eye"], turned["target"]), up)
        if abs(angle + 30.0) > 0.5 or abs(distance(turned) - distance(home)) > 1e-4 * distance(home):
            failures.append(f"orbit: a 100 px drag turned the eye {angle:.2f} degrees, not -30")
        panned = after(lambda: page.drag(160, 120, 160, 60, modifiers=8))  # shift
        moved = np.subtract(panned["target"], turned["target"])
        if np.linalg.norm(moved) < 1e-3 or abs(distance(panned) - distance(turned)) > 1e-4:
            failures.append(f"pan: target moved by {moved}, distance {distance(panned)}")
        zoomed = after(lambda: page.wheel(160, 120, -100))
        if abs(distance(zoomed) / distance(panned) - 0.9) > 1e-4:
            failures.append(f"zoom: one wheel step scaled the distance by "
                            f"{distance(zoomed) / distance(panned):.4f}, not 0.9")
        reset = after(lambda: page.key("r"))
        if reset != home:
            failures.append(f"reset: {reset} is not the home pose {home}")
        open(p("interaction-reset.png"), "wb").write(page.screenshot())
        if not np.array_equal(read_png(p("interaction-home.png")),
                              read_png(p("interaction-reset.png"))):
            failures.append("reset: the image differs from the first one")
        # Two fingers moving apart from 40 to 80 px: the distance halves (pinch zoom).
        page.call("Emulation.setTouchEmulationEnabled", {"enabled": True, "maxTouchPoints": 2})

        def pinch_out():
            page.touch("touchStart", [(140, 120), (180, 120)])
            for spread in range(25, 41, 5):
                page.touch("touchMove", [(160 - spread, 120), (160 + spread, 120)])
            page.touch("touchEnd", [])
        pinched = after(pinch_out)
        pinch_ratio = distance(pinched) / distance(reset)
        if abs(pinch_ratio - 0.5) > 0.01:
            failures.append(f"pinch: fingers 40 -> 80 px apart scaled the distance by "
                            f"{pinch_ratio:.3f}, not 0.5")
        page.call("Emulation.setTouchEmulationEnabled", {"enabled": False})
        after(lambda: page.key("r"))
        after(lambda: page.evaluate(
            "(() => { const s = document.getElementById('aer-method'); s.value = 'lambert';"
            " s.dispatchEvent(new Event('change')); return 1; })()"))
        open(p("interaction-lambert.png"), "wb").write(page.screenshot())
        mean, _, _ = compare(p("interaction-home.png"), p("interaction-lambert.png"))
        if mean < 1.0:
            failures.append(f"method switch: Lambert differs from aer by only {mean:.2f}/255")
        print(f"{'interaction':24s} orbit {angle:.2f} deg, pan, zoom x"
              f"{distance(zoomed) / distance(panned):.3f}, reset, pinch x{pinch_ratio:.3f}, "
              f"method switch "
              f"({mean:.1f}/255 from aer)  {'ok' if not failures else 'FAIL'}")
    finally:
        page.close()
    return failures


def main():
    aer, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    p = lambda name: os.path.join(work, name)  # noqa: E731
    run(aer, "gen", "relief-sphere", "--faces", 20000, "-o", p("sphere.ply"))
    run(aer, "gen", "terrain", "--faces", 20000, "-o", p("terrain.ply"))
    run(aer, "bake", p("sphere.ply"), "-o", p("sphere.aer"))
    run(aer, "bake", p("terrain.ply"), "-o", p("terrain.aer"))
    # Both encodings: meshopt-compressed and quantised, and plain floats.
    run(aer, "export", p("sphere.aer"), "-o", p("sphere.html"))
    run(aer, "export", p("terrain.aer"), "-o", p("terrain.html"), "--no-compress")
    # SPEC §11: a model's own colours: a texture times vertex colours (Khronos VertexColorTest,
    # tests/data/appearance), a texture with factors (TextureCoordinateTest), vertex colours
    # alone (BoxVertexColors).
    appearance = os.path.join(os.path.dirname(os.path.dirname(HERE)), "tests", "data", "appearance")
    for name in ("VertexColorTest", "TextureCoordinateTest", "BoxVertexColors"):
        run(aer, "bake", os.path.join(appearance, name + ".glb"), "-o", p(name + ".aer"),
            "--up", "y")
    run(aer, "export", p("VertexColorTest.aer"), "-o", p("VertexColorTest.html"))
    run(aer, "export", p("TextureCoordinateTest.aer"), "-o", p("TextureCoordinateTest.html"),
        "--no-compress")
    run(aer, "export", p("BoxVertexColors.aer"), "-o", p("BoxVertexColors.html"))

    # (model, name, size, orbit options of aer render, methods)
    views = [
        ("sphere", "home", (320, 240), [], ["aer", "lambert"]),
        ("sphere", "close", (256, 256), ["--distance", 1.35, "--azimuth", 70], ["aer"]),
        ("sphere", "ortho", (256, 256), ["--projection", "ortho", "--elevation", 60], ["aer"]),
        ("sphere", "far", (256, 256), ["--distance", 12], ["aer"]),
        ("terrain", "home", (256, 256), [], ["aer", "lambert"]),
        ("terrain", "top", (256, 256), ["--elevation", 90, "--projection", "ortho"],
         ["aer", "hillshade", "hillshade-multi"]),
        ("terrain", "grazing", (300, 200), ["--elevation", 12, "--azimuth", 120], ["aer"]),
        ("VertexColorTest", "front", (256, 256), ["--elevation", 10, "--azimuth", 15],
         ["aer", "lambert"]),
        ("TextureCoordinateTest", "front", (256, 256), ["--elevation", 20, "--azimuth", -20],
         ["aer", "lambert"]),
        ("BoxVertexColors", "corner", (256, 256), ["--elevation", 35, "--azimuth", 40], ["aer"]),
    ]
    failures = []
    with tempfile.TemporaryDirectory(prefix="aer-chromium-") as profile:
        browser = Browser(800, 600, profile)
        try:
            for model, name, (w, h), orbit, methods in views:
                camera = p(f"{model}-{name}.json")
                run(aer, "render", p(f"{model}.aer"), "-o", p(f"{model}-{name}-orbit.png"),
                    "--size", f"{w}x{h}", "--save-camera", camera, *orbit)
                for method in methods:
                    tag = f"{model}-{name}-{method}"
                    run(aer, "render", p(f"{model}.aer"), "-o", p(f"{tag}-aer.png"),
                        "--camera", camera, "--size", f"{w}x{h}", "--method", method)
                    url = ("file://" + p(f"{model}.html") + "#" +
                           fragment(camera, w, h, method))
                    title, seconds, png = browser.shoot(url, w, h)
                    if png is None:
                        failures.append(f"{tag}: {title}")
                        continue
                    open(p(f"{tag}-browser.png"), "wb").write(png)
                    mean, within, pixels = compare(p(f"{tag}-aer.png"), p(f"{tag}-browser.png"))
                    ok = mean <= 2.0 and within >= 0.99 and pixels > 0.02 * w * h
                    print(f"{tag:24s} {w}x{h}  mean |diff| {mean:5.2f}/255  within 8/255 "
                          f"{100 * within:6.2f}% of {pixels} object pixels  ready {seconds:.1f} s"
                          f"  {'ok' if ok else 'FAIL'}")
                    if not ok:
                        failures.append(f"{tag}: mean {mean:.2f}, within 8: {100 * within:.2f}%")

            failures += interaction(browser, "file://" + p("sphere.html"), p)

            # The contract's errors, and the page as a user opens it.
            sphere_page = "file://" + p("sphere.html")
            title, _, _ = browser.shoot(sphere_page + "#size=12x", 64, 64)
            if title != 'aer: error: size "12x" is not WIDTHxHEIGHT':
                failures.append(f"bad size: title {title!r}")
            title, _, _ = browser.shoot(sphere_page + "#camera=%7B%22eye%22%3A1%7D", 64, 64)
            if not title.startswith('aer: error: camera "eye" must be'):
                failures.append(f"bad camera: title {title!r}")
            title, seconds, png = browser.shoot(sphere_page, 800, 600)
            if png is None:
                failures.append(f"no fragment: title {title!r}")
            else:
                open(p("sphere-page.png"), "wb").write(png)
                print(f"{'sphere page, no fragment':24s} 800x600  ready {seconds:.1f} s")
        finally:
            browser.close()
    with tempfile.TemporaryDirectory(prefix="aer-chromium-") as profile:
        browser = Browser(64, 64, profile, ["--disable-webgl"])
        try:
            title, _, _ = browser.shoot("file://" + p("sphere.html") + "#size=64x64", 64, 64)
            if title != "aer: error: this browser has no WebGL2":
                failures.append(f"no WebGL: title {title!r}")
        finally:
            browser.close()
    if failures:
        print("test_browser: " + "\n  ".join(["failed:"] + failures), file=sys.stderr)
        sys.exit(1)
    print("test_browser: all views match")


if __name__ == "__main__":
    main()
