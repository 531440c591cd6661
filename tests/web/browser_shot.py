#!/usr/bin/env python3
"""Opens a page in headless Chromium and saves a screenshot once its title says it is ready.

    browser_shot.py PAGE.html OUT.png --size WxH [--fragment TEXT] [--timeout S] [--flag F]

Chromium is driven through the DevTools protocol over a pipe (--remote-debugging-pipe: JSON
messages ending in NUL on file descriptors 3 and 4), so that nothing but the Python standard
library and Debian's chromium is needed. WebGL2 comes from SwiftShader through ANGLE. The page's
contract (web/src/app.js): document.title becomes "aer: ready" once the first frame is on screen,
or "aer: error: <why>". Prints one JSON line: title, seconds to ready, and the browser's version.
Exits 1 with "browser_shot: <why>" when the page fails or times out.
"""
import argparse
import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time


class Browser:
    def __init__(self, width, height, profile, flags=()):
        exe = shutil.which("chromium") or shutil.which("chromium-browser")
        if not exe:
            raise RuntimeError("chromium not found (Debian package chromium; make deps)")
        to_browser_r, self.to_browser = os.pipe()
        self.from_browser, from_browser_w = os.pipe()
        # The browser reads commands on fd 3 and writes replies on fd 4.
        def child_fds():
            os.dup2(to_browser_r, 3)
            os.dup2(from_browser_w, 4)
        args = [
            exe, "--headless", "--remote-debugging-pipe", "--no-sandbox", "--no-first-run",
            "--no-default-browser-check", "--disable-extensions", "--hide-scrollbars",
            "--mute-audio", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
            "--ignore-gpu-blocklist", "--disable-background-timer-throttling",
            "--disable-renderer-backgrounding", "--force-color-profile=srgb",
            f"--window-size={width},{height}", f"--user-data-dir={profile}", *flags,
            "about:blank",
        ]
        self.process = subprocess.Popen(args, preexec_fn=child_fds, pass_fds=(3, 4),
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self.next_id = 0
        self.buffer = b""

    def call(self, method, params=None, session=None, timeout=60.0):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.to_browser, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            while b"\0" in self.buffer:
                raw, self.buffer = self.buffer.split(b"\0", 1)
                reply = json.loads(raw)
                if reply.get("id") == self.next_id:
                    if "error" in reply:
                        raise RuntimeError(f"{method}: {reply['error'].get('message')}")
                    return reply.get("result", {})
            if time.monotonic() > deadline:
                raise RuntimeError(f"{method}: no reply in {timeout:.0f} s")
            chunk = os.read(self.from_browser, 1 << 20)
            if not chunk:
                raise RuntimeError("the browser exited")
            self.buffer += chunk

    def open(self, url, width, height, timeout=60.0):
        """Opens url in a new tab of width x height CSS pixels at a device pixel ratio of 1 and
        waits for the page's title to say ready or error: a Page (its .title, and .seconds from
        navigation to that title). Raises RuntimeError on a timeout."""
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        page = Page(self, target, width, height)
        try:
            page.session = self.call("Target.attachToTarget",
                                     {"targetId": target, "flatten": True})["sessionId"]
            page.call("Emulation.setDeviceMetricsOverride",
                      {"width": width, "height": height, "deviceScaleFactor": 1,
                       "mobile": False})
            start = time.monotonic()
            page.call("Page.navigate", {"url": url})
            while True:
                page.title = page.evaluate("document.title")
                if page.title.startswith("aer: ready") or page.title.startswith("aer: error"):
                    break
                if time.monotonic() - start > timeout:
                    raise RuntimeError(f"the page is not ready after {timeout:.0f} s "
                                       f"(title \"{page.title}\")")
                time.sleep(0.05)
            page.seconds = time.monotonic() - start
            return page
        except Exception:
            page.close()
            raise

    def shoot(self, url, width, height, timeout=60.0):
        """open(), then (title, seconds to ready, PNG bytes of the view or None on an error
        title); the tab is closed."""
        page = self.open(url, width, height, timeout)
        try:
            ready = page.title.startswith("aer: ready")
            return page.title, page.seconds, page.screenshot() if ready else None
        finally:
            page.close()

    def close(self):
        try:
            self.call("Browser.close", timeout=10)
        except Exception:
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()


class Page:
    """One tab of a Browser: DevTools calls in its session, input events, screenshots."""

    def __init__(self, browser, target, width, height):
        self.browser, self.target, self.width, self.height = browser, target, width, height
        self.session, self.title, self.seconds = None, "", 0.0

    def call(self, method, params=None):
        return self.browser.call(method, params, self.session)

    def evaluate(self, expression):
        result = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                                "awaitPromise": True})
        return result["result"].get("value")

    def screenshot(self):
        shot = self.call("Page.captureScreenshot",
                         {"format": "png", "clip": {"x": 0, "y": 0, "width": self.width,
                                                    "height": self.height, "scale": 1}})
        return base64.b64decode(shot["data"])

    def mouse(self, kind, x, y, button="none", modifiers=0, buttons=0):
        self.call("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y, "button": button,
                                               "buttons": buttons, "modifiers": modifiers,
                                               "clickCount": 1 if kind != "mouseMoved" else 0})

    def drag(self, x0, y0, x1, y1, steps=8, modifiers=0):
        self.mouse("mouseMoved", x0, y0)
        self.mouse("mousePressed", x0, y0, "left", modifiers, 1)
        for i in range(1, steps + 1):
            self.mouse("mouseMoved", x0 + (x1 - x0) * i / steps, y0 + (y1 - y0) * i / steps,
                       "left", modifiers, 1)
        self.mouse("mouseReleased", x1, y1, "left", modifiers, 0)

    def wheel(self, x, y, delta_y):
        self.call("Input.dispatchMouseEvent", {"type": "mouseWheel", "x": x, "y": y,
                                               "deltaX": 0, "deltaY": delta_y})

    def touch(self, kind, points):
        """kind: touchStart, touchMove, touchEnd; points: [(x, y), ...], one per finger."""
        self.call("Input.dispatchTouchEvent", {
            "type": kind, "touchPoints": [{"x": x, "y": y, "id": i} for i, (x, y) in enumerate(points)]})

    def key(self, text):
        for kind in ("keyDown", "keyUp"):
            self.call("Input.dispatchKeyEvent", {"type": kind, "key": text, "text": text,
                                                 "code": "Key" + text.upper()})

    def close(self):
        self.browser.call("Target.closeTarget", {"targetId": self.target})


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("page")
    parser.add_argument("output")
    parser.add_argument("--size", required=True)
    parser.add_argument("--fragment", default="")
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--flag", action="append", default=[], help="another Chromium switch")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.split("x"))
    url = "file://" + os.path.abspath(args.page) + ("#" + args.fragment if args.fragment else "")
    with tempfile.TemporaryDirectory(prefix="aer-chromium-") as profile:
        browser = Browser(width, height, profile, args.flag)
        try:
            version = browser.call("Browser.getVersion").get("product", "")
            title, seconds, png = browser.shoot(url, width, height, args.timeout)
            if png is None:
                raise RuntimeError(f"the page says \"{title}\"")
            with open(args.output, "wb") as f:
                f.write(png)
            print(json.dumps({"title": title, "ready_seconds": round(seconds, 3),
                              "browser": version}))
        finally:
            browser.close()

if __name__ == "__main__":
    try:
        main()
    except RuntimeError as e:
        print(f"browser_shot: {e}", file=sys.stderr)
        sys.exit(1)
