#!/usr/bin/env python3
"""The page of `twopass report` in headless Chromium, driven over WebDriver (chromedriver).

Renders a first pass, a final image (EXR and the PNG of the same render) and a path-traced
reference of the kitchen at 336x192, writes the page, a 12-frame batch page and a page without
reference, then checks in
the browser: no console error, every canvas decoded (non-zero pixels), the split slider shows
the left image at 100 and the right at 0, the exposure control brightens and darkens, the
page's view transform matches OCIO's PNG within a few code values, the frame strip changes
the frame. Saves screenshots (PNG) into the output folder. Exit 77 (skipped, with the reason)
where chromium or chromedriver is missing. Python 3 standard library only.

  check_page.py --twopass build/twopass --out build/test-output/report
"""
import argparse
import base64
import json
import os
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
import zlib

SKIP = 77
WIDTH, HEIGHT = 336, 192


def fail(message):
    print(f"check_page: FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def run(command, cwd):
    result = subprocess.run(command, cwd=cwd, capture_output=True, text=True)
    if result.returncode != 0:
        fail(f"{' '.join(command)} exited {result.returncode}:\n{result.stderr}")
    return result


def read_png_rgb(path):
    """8-bit RGB, non-interlaced PNG (what twopass writes) -> bytes, row by row."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    at, idat, width = 8, b"", 0
    while at < len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if (depth, colour, interlace) != (8, 2, 0):
                fail(f"{path}: expected 8-bit RGB without interlace")
        elif kind == b"IDAT":
            idat += body
        at += 12 + length
    raw, stride = zlib.decompress(idat), 3 * width
    rows, previous = [], bytearray(stride)
    for y in range(height):
        kind, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - 3] if x >= 3 else 0
            b = previous[x]
            c = previous[x - 3] if x >= 3 else 0
            if kind == 1:
                line[x] = (line[x] + a) & 255
            elif kind == 2:
                line[x] = (line[x] + b) & 255
            elif kind == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        previous = line
    return b"".join(rows)


class WebDriver:
    """The few W3C WebDriver commands this test needs, over chromedriver's HTTP port."""

    def __init__(self, chromedriver, chromium, profile):
        with socket.socket() as probe:
            probe.bind(("127.0.0.1", 0))
            self.port = probe.getsockname()[1]
        self.process = subprocess.Popen([chromedriver, f"--port={self.port}"], stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL)
        self.base = f"http://127.0.0.1:{self.port}"
        for _ in range(100):
            try:
                if self.call("GET", "/status")["value"].get("ready"):
                    break
            except (urllib.error.URLError, ConnectionError):
                pass
            time.sleep(0.1)
        else:
            self.process.kill()
            fail("chromedriver did not start")
        options = {"binary": chromium,
                   "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                            "--no-first-run", "--disable-extensions", f"--user-data-dir={profile}",
                            "--window-size=1280,1500", "--force-device-scale-factor=1"]}
        capabilities = {"browserName": "chrome", "goog:chromeOptions": options,
                        "goog:loggingPrefs": {"browser": "ALL"}}
        self.session = self.call("POST", "/session", {"capabilities": {"alwaysMatch": capabilities}})["value"]["sessionId"]

    def call(self, method, path, body=None):
        data = None if body is None else json.dumps(body).encode()
        request = urllib.request.Request(self.base + path, data=data, method=method,
                                         headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(request, timeout=60) as response:
                return json.loads(response.read())
        except urllib.error.HTTPError as error:
            fail(f"WebDriver {method} {path}: {error.read().decode(errors='replace')[:500]}")

    def command(self, method, path, body=None):
        return self.call(method, f"/session/{self.session}{path}", body)["value"]

    def open(self, url):
        self.command("POST", "/url", {"url": url})

    def script(self, source, *args):
        return self.command("POST", "/execute/sync", {"script": source, "args": list(args)})

    def log(self):
        return self.command("POST", "/se/log", {"type": "browser"})

    def screenshot(self, path):
        with open(path, "wb") as out:
            out.write(base64.b64decode(self.command("GET", "/screenshot")))

    def quit(self):
        try:
            self.call("DELETE", f"/session/{self.session}")
        finally:
            self.process.terminate()
            self.process.wait(timeout=10)


def check_layout(driver, page):
    """Nothing hidden shows (a display rule must not override the hidden attribute)."""
    shown = driver.script("return [...document.querySelectorAll('[hidden]')].filter(e => e.offsetParent !== null)"
                          ".map(e => e.id);")
    if shown:
        fail(f"{page}: hidden elements are shown: {shown}")


# Helpers run in the page: pixel sums and exact copies of what a canvas shows, read from a
# copy made for reading (reading the page's own canvases again and again makes Chromium warn).
READ = """
function pixelsOf(c) {
  const copy = document.createElement('canvas');
  copy.width = c.width; copy.height = c.height;
  const context = copy.getContext('2d', {willReadFrequently: true});
  context.drawImage(c, 0, 0);
  return context.getImageData(0, 0, c.width, c.height).data;
}
"""
CANVAS_SUMS = READ + """
return [...document.querySelectorAll('canvas')].map(c => {
  const d = pixelsOf(c);
  let sum = 0; for (let i = 0; i < d.length; i += 4) sum += d[i] + d[i + 1] + d[i + 2];
  return {id: c.id || (c.closest('figure') ? 'panel:' + c.closest('figure').dataset.panel : 'strip'),
          width: c.width, sum};
});"""
PIXELS_OF = READ + """
const c = arguments[0] === 'viewer' ? document.getElementById('viewer')
  : document.querySelector(`figure[data-panel="${arguments[0]}"] canvas`);
const d = pixelsOf(c);
const rgb = []; for (let i = 0; i < d.length; i += 4) rgb.push(d[i], d[i + 1], d[i + 2]);
return rgb;"""
SET_INPUT = """
const input = document.getElementById(arguments[0]);
input.value = String(arguments[1]);
input.dispatchEvent(new Event('input', {bubbles: true}));
return input.value;"""


def wait_until_ready(driver):
    for _ in range(300):
        state = driver.script("return [document.body.dataset.ready || '', "
                              "document.getElementById('failure').hidden, "
                              "document.getElementById('failure').textContent];")
        if state[0] == "true":
            return
        if not state[1]:
            fail(f"the page reports: {state[2]}")
        time.sleep(0.1)
    fail("the page did not become ready in 30 s")


def check_console(driver, page):
    entries = driver.log()
    for entry in entries:
        print(f"  console {entry.get('level')}: {entry.get('message')}")
    errors = [entry for entry in entries if entry.get("level") in ("SEVERE", "WARNING")]
    if errors:
        fail(f"{page}: {len(errors)} console error(s) or warning(s), e.g. {errors[0].get('message')}")


def check_still_page(driver, page, png):
    driver.open("file://" + page)
    wait_until_ready(driver)
    check_console(driver, page)
    check_layout(driver, page)
    canvases = driver.script(CANVAS_SUMS)
    panels = [c for c in canvases if c["id"].startswith("panel:")]
    if [c["id"] for c in panels] != ["panel:0", "panel:1", "panel:2", "panel:error"]:
        fail(f"expected panels first pass, final, reference, error; got {[c['id'] for c in panels]}")
    for canvas in canvases:
        if canvas["width"] <= 0 or canvas["sum"] <= 0:
            fail(f"canvas {canvas['id']} did not decode (width {canvas['width']}, pixel sum {canvas['sum']})")
    print(f"  {len(canvases)} canvases decoded, all with non-zero pixels")

    # The slider: at 100 the viewer is the left image (first pass), at 0 the right one (final).
    left, right = driver.script(PIXELS_OF, "0"), driver.script(PIXELS_OF, "1")
    driver.script(SET_INPUT, "split", 100)
    if driver.script(PIXELS_OF, "viewer") != left:
        fail("split 100: the viewer does not show the left image")
    driver.script(SET_INPUT, "split", 0)
    if driver.script(PIXELS_OF, "viewer") != right:
        fail("split 0: the viewer does not show the right image")
    driver.script(SET_INPUT, "split", 50)
    half = driver.script(PIXELS_OF, "viewer")
    row = 3 * WIDTH * (HEIGHT // 2)
    if half[row + 3 * 20:row + 3 * 21] != left[row + 3 * 20:row + 3 * 21] or \
            half[row + 3 * 300:row + 3 * 301] != right[row + 3 * 300:row + 3 * 301]:
        fail("split 50: the viewer is not left image on the left, right image on the right")
    print("  slider: 100 shows the left image, 0 the right, 50 both")

    # At exposure 0 the page's LUT gives OCIO's own PNG codes of the final image, nearly.
    expected = read_png_rgb(png)
    differences = [abs(a - b) for a, b in zip(right, expected)]
    worst, mean = max(differences), sum(differences) / len(differences)
    beyond = sum(1 for d in differences if d > 3) / len(differences)
    print(f"  view transform against OCIO's PNG: worst {worst} code values, mean {mean:.3f}, "
          f"{100 * beyond:.3f}% of channels beyond 3")
    # The trilinear 37^3 LUT over half floats is off most where colours are saturated: the
    # worst channel depends on the image (2 codes on the images of December 2026, 6 after pass
    # 1's leaf densities changed them), the mean and the tail do not.
    if worst > 8 or mean > 0.5 or beyond > 0.001:
        fail(f"the page's view differs from OCIO's PNG: worst {worst}, mean {mean:.3f} code values, "
             f"{100 * beyond:.3f}% of channels beyond 3")

    # Exposure acts on the HDR data: brighter at +2 EV, darker at -2 EV, error panel unchanged.
    sums = {}
    for stops in (0, 2, -2):
        driver.script(SET_INPUT, "exposure", stops)
        sums[stops] = {c["id"]: c["sum"] for c in driver.script(CANVAS_SUMS)}
    for panel in ("panel:0", "panel:1", "panel:2", "viewer"):
        if not sums[-2][panel] < sums[0][panel] < sums[2][panel]:
            fail(f"exposure does not change {panel}: sums {sums[-2][panel]}, {sums[0][panel]}, {sums[2][panel]}")
    if not sums[-2]["panel:error"] == sums[0]["panel:error"] == sums[2]["panel:error"]:
        fail("the error panel changes with the exposure")
    print("  exposure: -2 EV darker, +2 EV brighter, the error panel unchanged")
    driver.script(SET_INPUT, "exposure", 0)

    # The numbers of `twopass compare` are those on the page.
    stats = driver.script("return document.querySelector('figure[data-panel=\"1\"] figcaption').textContent;")
    print(f"  final's caption: {stats}")
    check_console(driver, page)  # nothing the controls did logged an error either


def check_batch_page(driver, page):
    driver.open("file://" + page)
    wait_until_ready(driver)
    check_console(driver, page)
    frames = driver.script("return [...document.querySelectorAll('.frame')].map(f => f.textContent);")
    if len(frames) != 12:
        fail(f"expected a strip of 12 frames, got {frames}")
    widths = driver.script("return [document.documentElement.scrollWidth, window.innerWidth];")
    if widths[0] > widths[1]:
        fail(f"the page is {widths[0]} px wide in a {widths[1]} px window (the strip should scroll instead)")
    before = driver.script(PIXELS_OF, "viewer")
    # Frame 2 is another image (the first pass) than frames 1 and 3 (final).
    driver.script("document.querySelectorAll('.frame')[1].click();")
    current = driver.script("return document.querySelector('.frame.current').textContent;")
    if current != frames[1] or driver.script(PIXELS_OF, "viewer") == before:
        fail(f"clicking the second frame did not show it (current: {current})")
    print(f"  strip of {len(frames)} frames scrolls within the window; clicking the second shows it")
    check_console(driver, page)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--twopass", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    chromium, chromedriver = shutil.which("chromium"), shutil.which("chromedriver")
    if not chromium or not chromedriver:
        print("check_page: SKIPPED: chromium or chromedriver is not installed "
              "(Debian packages chromium, chromium-driver; scripts/setup.sh installs them)")
        return SKIP

    out = os.path.abspath(args.out)
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    twopass = os.path.abspath(args.twopass)
    common = ["--resolution", f"{WIDTH}x{HEIGHT}", "--quiet", "--threads", "2"]
    run([twopass, "render", "--method", "firstpass", "--particles", "200000", "-o", "firstpass.exr"] + common, out)
    run([twopass, "render", "--method", "final", "--particles", "200000", "--spp", "4", "-o", "final.exr",
         "-o", "final.png"] + common, out)
    run([twopass, "render", "--method", "path", "--spp", "8", "-o", "reference.exr"] + common, out)
    for frame in range(1, 13):  # more than the window is wide: the strip must scroll, not the page
        shutil.copy(os.path.join(out, "final.exr" if frame != 2 else "firstpass.exr"),
                    os.path.join(out, f"batch.{frame:04d}.exr"))
    run([twopass, "report", "firstpass.exr", "final.exr", "--reference", "reference.exr", "-o", "page.html"], out)
    run([twopass, "report", "batch.####.exr", "--frames", "1-12", "--reference", "reference.exr",
         "-o", "batch.html"], out)
    run([twopass, "report", "firstpass.exr", "final.exr", "-o", "plain.html"], out)
    print(f"check_page: page.html is {os.path.getsize(os.path.join(out, 'page.html')) // 1024} KB "
          f"for a {WIDTH}x{HEIGHT} first pass, final and reference")

    with tempfile.TemporaryDirectory() as profile:
        driver = WebDriver(chromedriver, chromium, profile)
        try:
            check_still_page(driver, os.path.join(out, "page.html"), os.path.join(out, "final.png"))
            driver.screenshot(os.path.join(out, "page.png"))
            check_batch_page(driver, os.path.join(out, "batch.html"))
            driver.screenshot(os.path.join(out, "batch.png"))
            driver.open("file://" + os.path.join(out, "plain.html"))  # no reference: no error panel, no legend
            wait_until_ready(driver)
            check_console(driver, "plain.html")
            check_layout(driver, "plain.html")
            if driver.script("return document.querySelectorAll('figure').length;") != 2:
                fail("plain.html: expected two panels (first pass, final) and no error panel")
            print("  page without a reference: two panels, no error panel or legend")
        finally:
            driver.quit()
    print(f"check_page: passed; screenshots {out}/page.png and batch.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
