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

    # (model, name, size, orbit options of aer render, methods)
    views = [
        ("sphere", "home", (320, 240), [], ["aer", "lambert"]),
        ("sphere", "close", (256, 256), ["--distance", 1.35, "--azimuth", 70], ["aer"]),
        ("sphere", "ortho", (256, 256), ["--projection", "ortho", "--elevation", 60], ["aer"]),
        ("sphere", "far", (256, 256), ["--distance", 12], ["aer"]),
        ("terrain", "home", (256, 256), [], ["aer", "lambert"]),
        ("terrain", "grazing", (300, 200), ["--elevation", 12, "--azimuth", 120], ["aer"]),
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
