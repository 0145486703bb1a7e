#!/usr/bin/env python3
"""The page of `inbetween serve` in a real browser: headless Chromium driven by Selenium.

Checks that the canvas holds exactly the pixels of `render`'s PNG of a frame (getImageData against
the PNG decoded here), that the arrow keys, Home/End, a click on an exposure-sheet row and dragging
the timeline land on the right frame, that the exposure sheet shows each cel's drawings, holds and
plays at the right frames, that an edit to the scene reaches the page without a reload, and that a
broken scene shows the diagnostics `check` prints over the last good frame and a fixed one clears
them, and that a click on a stroke names its cel, drawing and line. Then it measures, on the reference
film at 1920 x 1080, the time from a save to the new frame painted on the page (median and 95th
percentile) and playback at 24 frames/s at half size once the frames are drawn (frames late, counted
by the page); and the preview `inbetween lsp` hosts: the time from a `didChange` to its new frame
painted, and the cursor on a key seeking the page to it.

    python3 scripts/browser_test.py target/release/inbetween [--saves N] [--screenshot docs/serve.png]

Needs Debian's chromium and chromium-driver and Selenium from pip (.ci/run installs them).
"""

import argparse
import base64
import json
import math
import queue
import threading
import os
import shutil
import statistics
import struct
import subprocess
import sys
import tempfile
import time
import urllib.request
import zlib

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

SCENE = """film "t" {
  size 64 x 48
  rate 12
  frames 24
  background #f6f1e7
}
drawing a {
  stroke (8, 8) (40, 30) width 3 color #102030
}
drawing b {
  stroke (20, 8) (56, 40) width 3 color #102030
}
sequence bob length 4 {
  key 0 a
  key 2 b
}
cel c {
  key 0 a ease-in
  key 6 b
  hold 4
  key 14 a
  play bob at 16 times 2
}
"""


def arm_paint_wait(page, version):
    """Sets `window.__painted` to a promise of the time frame 72 of a sheet newer than `version` is painted."""
    page.js(
        f"window.__painted = new Promise(done => {{ const on = e => {{ if (e.detail.sheet > {version} "
        "&& e.detail.frame === 72) { inbetween.removeEventListener('paint', on); done(e.detail.time); } }; "
        "inbetween.addEventListener('paint', on); });"
    )

def decode_png(data):
    """RGBA bytes of an 8-bit, non-interlaced RGB or RGBA PNG (what `render` writes)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    at, idat = 8, b""
    while at < len(data):
        (length,) = struct.unpack(">I", data[at : at + 4])
        kind = data[at + 4 : at + 8]
        body = data[at + 8 : at + 8 + length]
        if kind == b"IHDR":
            width, height, depth, color, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and color in (2, 6) and interlace == 0, (depth, color, interlace)
        elif kind == b"IDAT":
            idat += body
        at += 12 + length
    channels = 3 if color == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, previous, at = [], bytearray(stride), 0
    for _ in range(height):
        kind, line = raw[at], bytearray(raw[at + 1 : at + 1 + stride])
        at += 1 + stride
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = previous[i]
            c = previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        previous = line
    pixels = b"".join(rows)
    if channels == 3:
        rgba = bytearray(width * height * 4)
        rgba[0::4], rgba[1::4], rgba[2::4] = pixels[0::3], pixels[1::3], pixels[2::3]
        rgba[3::4] = b"\xff" * (width * height)
        pixels = bytes(rgba)
    return width, height, pixels


class Lsp:
    """`inbetween lsp` over its stdio: JSON-RPC with Content-Length headers, messages read on a thread."""

    def __init__(self, binary, folder):
        self.process = subprocess.Popen(
            [binary, "lsp"], cwd=folder, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL
        )
        self.messages, self.next_id = queue.Queue(), 1
        threading.Thread(target=self.read, daemon=True).start()
        self.request("initialize", {"capabilities": {"window": {"showDocument": {"support": True}}}})
        self.notify("initialized", {})

    def read(self):
        out = self.process.stdout
        while True:
            length = None
            while True:
                line = out.readline()
                if not line:
                    return
                if line in (b"\r\n", b"\n"):
                    break
                if line.lower().startswith(b"content-length:"):
                    length = int(line.split(b":")[1])
            self.messages.put(json.loads(out.read(length)))

    def send(self, message):
        body = json.dumps(message).encode()
        self.process.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.process.stdin.flush()

    def notify(self, method, params):
        self.send({"jsonrpc": "2.0", "method": method, "params": params})

    def request(self, method, params):
        mine = self.next_id
        self.next_id += 1
        self.send({"jsonrpc": "2.0", "id": mine, "method": method, "params": params})
        while True:
            m = self.messages.get(timeout=30)
            if m.get("id") == mine and "method" not in m:
                assert "error" not in m, m
                return m.get("result")

    def close(self):
        self.request("shutdown", None)
        self.notify("exit", None)
        self.process.wait(10)


class Page:
    def __init__(self, binary, folder, scene_text, name="scene.dope", url=None):
        self.binary, self.folder, self.name = binary, folder, name
        self.scene = os.path.join(folder, name)
        self.write(scene_text)
        self.server = None
        if url is None:
            self.server = subprocess.Popen(
                [binary, "serve", name, "--port", "0", "--quiet"],
                cwd=folder,
                stdout=subprocess.PIPE,
                stderr=subprocess.DEVNULL,
                text=True,
            )
            url = self.server.stdout.readline().strip()
        self.url = url
        assert self.url.startswith("http://127.0.0.1:"), self.url
        options = webdriver.ChromeOptions()
        for flag in (
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--disable-dev-shm-usage",
            "--window-size=1400,900",
            "--autoplay-policy=no-user-gesture-required",
            "--user-data-dir=" + tempfile.mkdtemp(prefix="chromium-"),
        ):
            options.add_argument(flag)
        options.binary_location = shutil.which("chromium") or "/usr/bin/chromium"
        service = Service(shutil.which("chromedriver") or "/usr/bin/chromedriver")
        self.driver = webdriver.Chrome(service=service, options=options)
        self.driver.set_script_timeout(60)
        self.driver.get(self.url)
        self.wait("window.inbetween && inbetween.frames > 0 && inbetween.painted === inbetween.frame")
        self.js("window.__paints = []; inbetween.addEventListener('paint', e => __paints.push(e.detail));")

    def write(self, text):
        with open(self.scene, "w") as f:
            f.write(text)

    def js(self, script, *args):
        return self.driver.execute_script(script, *args)

    def wait(self, condition, timeout=30, what="inbetween.diagnostics"):
        deadline = time.time() + timeout
        while time.time() < deadline:
            if self.js(f"return !!({condition});"):
                return
            time.sleep(0.005)
        said = self.js(f"return JSON.stringify(window.inbetween && {what})")
        raise AssertionError(f"timed out waiting for {condition}; {what}: {said}")

    def seek(self, n):
        ok = self.driver.execute_async_script("inbetween.seek(arguments[0]).then(arguments[1]);", n)
        self.wait(f"inbetween.painted === {n}")
        return ok

    def pixels(self):
        data = self.js(
            """const c = document.getElementById('frame');
            const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
            let s = '';
            for (let i = 0; i < d.length; i += 0x8000) s += String.fromCharCode.apply(null, d.subarray(i, i + 0x8000));
            return [c.width, c.height, btoa(s)];"""
        )
        return data[0], data[1], base64.b64decode(data[2])

    def rendered(self, n):
        out = os.path.join(self.folder, f"rendered_{n}.png")
        subprocess.run(
            [self.binary, "render", self.name, "--frames", str(n), "-o", out, "--quiet"],
            cwd=self.folder,
            check=True,
        )
        with open(out, "rb") as f:
            data = f.read()
        os.remove(out)
        return decode_png(data)

    def assert_frame_is_render(self, n):
        got, want = self.pixels(), self.rendered(n)
        assert got[:2] == want[:2], f"frame {n}: canvas {got[:2]}, render {want[:2]}"
        if got[2] != want[2]:
            differ = sum(1 for i in range(0, len(got[2]), 4) if got[2][i : i + 4] != want[2][i : i + 4])
            raise AssertionError(f"frame {n}: {differ} pixels of the canvas differ from render's PNG")

    def key(self, key):
        ActionChains(self.driver).send_keys(key).perform()

    def close(self):
        self.driver.quit()
        if self.server:
            self.server.terminate()
            self.server.wait(10)


def check_page(binary, folder):
    page = Page(binary, folder, SCENE)
    try:
        assert page.js("return inbetween.frames") == 24
        assert page.js("return [document.getElementById('frame').width, document.getElementById('frame').height]") == [64, 48]
        for n in (0, 8, 15, 23):
            page.seek(n)
            page.assert_frame_is_render(n)
        print("pixels: frames 0, 8, 15, 23 equal render's PNG")

        page.seek(5)
        page.driver.find_element(By.TAG_NAME, "body").click()
        page.key(Keys.ARROW_RIGHT)
        page.wait("inbetween.painted === 6 && inbetween.frame === 6")
        page.key(Keys.ARROW_LEFT)
        page.key(Keys.ARROW_LEFT)
        page.wait("inbetween.painted === 4")
        page.key(Keys.END)
        page.wait("inbetween.painted === 23")
        page.key(Keys.HOME)
        page.wait("inbetween.painted === 0")
        page.assert_frame_is_render(0)
        timeline = page.driver.find_element(By.ID, "timeline")
        width = timeline.size["width"]
        ActionChains(page.driver).click_and_hold(timeline).move_by_offset(width // 2 - 2, 0).release().perform()
        page.wait("inbetween.painted === 23 && inbetween.frame === 23")
        ActionChains(page.driver).click_and_hold(timeline).move_by_offset(-width // 2 + 2, 0).release().perform()
        page.wait("inbetween.painted === 0")
        assert page.js("return Number(document.getElementById('timeline').value)") == 0
        print("seeking: arrow keys, Home, End and dragging the timeline land on their frames")

        cells = page.js(
            """return [...document.querySelectorAll('#xsheet tbody tr')].map(r =>
                [...r.cells].map(c => [c.className, c.textContent, c.dataset.drawing || '']));"""
        )
        assert len(cells) == 24, len(cells)
        header = page.js("return [...document.querySelectorAll('#xsheet thead th')].map(t => t.textContent)")
        assert header == ["frame", "c"], header
        expect = {
            0: ["key", "aease-in", "a"],
            3: ["tween", "\u00b7", "a"],
            6: ["key", "bhold", "b"],
            8: ["hold", "\u2502", "b"],
            10: ["hold", "\u2502linear", "b"],
            14: ["key", "alinear", "a"],
            16: ["key", "\u25b8alinear", "a"],
            18: ["key", "\u25b8blinear", "b"],
            22: ["key", "\u25b8b", "b"],
            23: ["rest", "\u2502", "b"],
        }
        for n, cell in expect.items():
            assert cells[n][1] == cell, f"row {n}: {cells[n][1]}, expected {cell}"
        page.driver.find_elements(By.CSS_SELECTOR, "#xsheet tbody tr")[18].click()
        page.wait("inbetween.painted === 18")
        assert page.js("return document.querySelector('#xsheet tr.current').dataset.frame") == "18"
        page.assert_frame_is_render(18)
        print("exposure sheet: keys with laws, holds, plays and in-betweens at their frames; a row click seeks")

        page.seek(14)
        version = page.js("return inbetween.version")
        first = page.driver.current_window_handle
        page.driver.switch_to.new_window("tab")
        page.driver.get(page.url)
        page.wait("window.inbetween && inbetween.version > 0 && inbetween.painted === 0")
        second = page.driver.current_window_handle
        page.driver.switch_to.window(first)
        page.write(SCENE.replace("key 14 a\n", "key 14 b rotate 20\n"))
        page.wait(f"inbetween.version > {version} && __paints.some(p => p.sheet > {version} && p.frame === 14)")
        page.assert_frame_is_render(14)
        page.driver.switch_to.window(second)
        page.wait(f"inbetween.version > {version} && inbetween.painted === 0")
        page.seek(14)
        page.assert_frame_is_render(14)
        page.driver.close()
        page.driver.switch_to.window(first)
        print("live: an edit repaints the frame in both tabs, as render draws the edited scene")

        before = page.pixels()
        page.write(SCENE.replace("key 6 b\n", "key 6 nosuch\n"))
        page.wait("inbetween.diagnostics !== ''")
        shown = page.driver.find_element(By.ID, "diagnostics")
        assert shown.is_displayed()
        text = page.js("return document.getElementById('diagnostics').textContent")
        check = subprocess.run([binary, "check", "scene.dope"], cwd=folder, capture_output=True, text=True)
        assert check.stderr.startswith(text), f"check printed:\n{check.stderr}\nthe page shows:\n{text}"
        assert "scene.dope:" in text and "key 6 nosuch" in text and "^" in text, text
        assert page.pixels() == before, "the last good frame stays"
        version = page.js("return inbetween.version")
        page.write(SCENE)
        page.wait("inbetween.diagnostics === '' && document.getElementById('diagnostics').hidden")
        page.wait(f"__paints.some(p => p.sheet > {version} && p.frame === 14)")
        page.assert_frame_is_render(14)
        print("diagnostics: shown as check prints them over the last good frame, cleared when fixed")

        page.js("inbetween.play()")
        page.wait("inbetween.playing && inbetween.painted !== 14")
        page.js("inbetween.pause()")
        assert page.js("return inbetween.playing") is False
        page.js("inbetween.zoom(2)")
        assert abs(page.js("return inbetween.scale") - 2) < 0.01
        page.js("inbetween.zoom('fit')")
        print("play, pause and zoom")

        # The onion skin: the canvas shows the server's INBETWEEN display of the frames around.
        page.seek(8)
        page.js("document.getElementById('onion-count').value = 2; document.getElementById('onion-every').value = 2;")
        page.driver.find_element(By.ID, "onion").click()
        with urllib.request.urlopen(page.url + "frame/8.png?onion=2&every=2") as answer:
            want = decode_png(answer.read())
        deadline = time.time() + 30
        while page.pixels() != want:
            assert time.time() < deadline, "the onion view never reached the canvas"
            time.sleep(0.05)
        page.driver.find_element(By.ID, "onion").click()
        deadline = time.time() + 30
        while page.pixels() != page.rendered(8):
            assert time.time() < deadline, "the frame never came back without the onion skin"
            time.sleep(0.05)
        print("onion skin: the INBETWEEN display of frames 4..12 by 2, and back")

        # Click to source: the stroke of `a` at frame 0 runs from (8, 8) to (40, 30).
        page.js("inbetween.zoom(4)")
        page.seek(0)
        canvas = page.driver.find_element(By.ID, "frame")
        box = page.js("const r = document.getElementById('frame').getBoundingClientRect(); return [r.width, r.height];")
        scale = box[0] / 64
        dx, dy = (24 - 32) * scale, (19 - 24) * scale
        ActionChains(page.driver).move_to_element_with_offset(canvas, int(dx), int(dy)).click().perform()
        page.wait("inbetween.picked && inbetween.picked.line === 8")
        picked = page.js("return inbetween.picked")
        assert (picked["cel"], picked["drawing"], picked["kind"]) == ("c", "a", "stroke"), picked
        shown = page.js("return document.getElementById('picked').textContent")
        assert "scene.dope:8:3" in shown, shown
        assert page.driver.execute_async_script("inbetween.pick(60, 4).then(arguments[0]);") is None
        page.js("inbetween.zoom('fit')")
        print(f"click to source: {shown}")
    finally:
        page.close()


def check_sound(binary, folder):
    """A film with sound: the page plays `/sound.wav` with the frames, in step, and the exposure sheet
    has the dialogue's column and the lip-synced cel's phonemes."""
    rate, n = 48000, 48000
    data = b"".join(struct.pack("<h", int(math.sin(i * 0.05) * 12000)) for i in range(n))
    head = b"RIFF" + struct.pack("<I", 36 + len(data)) + b"WAVEfmt " + struct.pack("<IHHIIHH", 16, 1, 1, rate, 2 * rate, 2, 16)
    with open(os.path.join(folder, "line.wav"), "wb") as f:
        f.write(head + b"data" + struct.pack("<I", len(data)) + data)
    with open(os.path.join(folder, "line.dat"), "w") as f:
        f.write("MohoSwitch1\n1 rest\n4 AI\n9 rest\n")
    scene = (
        'film "s" {\n  size 40 x 30\n  rate 12\n  frames 48\n}\n'
        "drawing m_a {\n  stroke (5, 5) (20, 20)\n}\ndrawing m_rest {\n  stroke (5, 5) (20, 5)\n}\n"
        'sound line from "line.wav" at 3\n'
        'cel mouth {\n  lipsync "line.dat" at 2 { AI m_a  rest m_rest }\n}\n'
    )
    page = Page(binary, folder, scene)
    try:
        page.wait("document.querySelectorAll('#xsheet thead th').length > 0")
        header = page.js("return [...document.querySelectorAll('#xsheet thead th')].map(t => t.textContent)")
        assert header == ["frame", "dialogue", "mouth", "mouth"], header
        said = page.js("return document.querySelectorAll('#xsheet tbody tr')[3].cells[1].textContent")
        lip = page.js("return [...document.querySelectorAll('#xsheet tbody tr')].map(r => r.cells[2].textContent)")
        assert said == "line" and lip[2] == "rest" and lip[5] == "AI" and lip[10] == "rest", (said, lip)
        page.seek(6)
        page.js("inbetween.play()")
        page.wait("inbetween.sound.playing && inbetween.sound.time > 0.7", what="inbetween.sound")
        gap = page.js("return Math.abs(inbetween.sound.time - inbetween.frame / inbetween.rate)")
        page.js("inbetween.pause()")
        assert page.js("return inbetween.sound.playing") is False
        # Put back on the frame past two frames' drift; a sound left where it started would be 0.5 s off.
        assert gap < 0.4, f"the sound is {gap:.3f} s from the frame shown"
        print(f"sound: /sound.wav plays with the frames ({gap * 1000:.0f} ms apart); dialogue and phoneme columns")
    finally:
        page.close()


def latency(binary, folder, saves, screenshot):
    """Save to painted, on the reference film at 1080p: each save changes the background's colour, so
    every save is a new frame to draw (no cache hit)."""
    with open(os.path.join(ROOT, "scenes", "reference.dope")) as f:
        text = f.read()
    assert "color #cde6f9" in text
    page = Page(binary, folder, text, name="reference.dope")
    try:
        # At fit the frame stays inside the viewport once the exposure sheet beside it is built (the
        # sheet comes after the first frame and narrows the viewport).
        page.wait("document.querySelectorAll('#xsheet tbody tr').length === inbetween.frames")
        page.wait(
            "(() => { const v = document.getElementById('viewport'), c = document.getElementById('frame').getBoundingClientRect();"
            " return c.width <= v.clientWidth && c.height <= v.clientHeight"
            " && (c.width >= 0.9 * v.clientWidth - 24 || c.height >= 0.9 * v.clientHeight - 24); })()",
            what="[document.getElementById('viewport').clientWidth, document.getElementById('frame').style.width]",
        )
        print("fit: the frame fits the viewport beside the exposure sheet")
        if screenshot:
            page.seek(120)
            page.driver.save_screenshot(screenshot)
            print(f"screenshot: {screenshot}")
        # At 1:1, every frame is the whole 1920 x 1080 one (shown smaller, it is drawn smaller).
        page.js("inbetween.zoom(1)")
        page.seek(72)
        page.js(
            "window.__statuses = []; inbetween.addEventListener('status', e => "
            "__statuses.push({sheet: e.detail.sheet, time: performance.timeOrigin + performance.now()}));"
        )
        times, heard = [], []
        for i in range(saves + 2):
            version = page.js("return inbetween.version")
            colour = "#%02x%02x%02x" % (0xC0 + i % 32, 0xE6 - i % 16, 0xF9)
            edited = text.replace("color #cde6f9", "color " + colour, 1)
            # One script waits for the paint (polling from here would busy the page's thread).
            arm_paint_wait(page, version)
            with open(page.scene, "w") as f:
                f.write(edited)
            saved = time.time() * 1000
            painted = page.driver.execute_async_script("__painted.then(arguments[0]);")
            status = page.js(f"return __statuses.find(s => s.sheet > {version}).time")
            if i >= 2:  # the first two warm the page and the server
                times.append(painted - saved)
                heard.append(status - saved)
            time.sleep(0.15)
        page.assert_frame_is_render(72)
        print(
            f"latency, save to new frame painted (reference film, 1920 x 1080, frame 72): {spread(times)}; "
            f"of which save to the page told: median {statistics.median(heard):.1f} ms"
        )
        playback(page)
    finally:
        page.close()


def spread(times):
    times = sorted(times)
    p95 = times[min(len(times) - 1, int(round(0.95 * (len(times) - 1))))]
    return (
        f"{len(times)} edits, median {statistics.median(times):.1f} ms, p95 {p95:.1f} ms, "
        f"min {times[0]:.1f} ms, max {times[-1]:.1f} ms"
    )


def playback(page):
    """24 frames/s at half size for 10 s once every frame is drawn (the server's cache holds them):
    the frames shown late, as the page counts them."""
    frames = page.js("return inbetween.frames")
    page.driver.execute_async_script("inbetween.zoom(0.5).then(arguments[0]);")
    assert page.js("return inbetween.drawn") == 0.5
    for n in range(frames):
        with urllib.request.urlopen(page.url + f"frame/{n}.png?scale=0.5") as answer:
            answer.read()
    page.seek(0)
    size = page.js("return [document.getElementById('frame').width, document.getElementById('frame').height]")
    assert size == [960, 540], f"at half size the frame is drawn at {size}"
    page.js("window.__shown = 0; inbetween.addEventListener('paint', () => __shown++);")
    late = page.js("return inbetween.late")
    page.js("inbetween.play()")
    # Asked every half second: a headless page left alone by its driver may be given fewer frames.
    for _ in range(20):
        time.sleep(0.5)
        page.js("return inbetween.frame")
    page.js("inbetween.pause()")
    late, shown = page.js("return inbetween.late") - late, page.js("return __shown")
    print(
        f"playback at {page.js('return inbetween.rate')} frames/s, half size (frames drawn at 960 x 540), 10 s: "
        f"{shown} frames shown, {late} late"
    )
    # Every frame is shown in order and none skipped; on a busy machine many may be late, but playback
    # must go on: it used to stop now and then after a few frames, on a frame request a connection
    # never read (tiny_http's pool, patched: vendor/tiny_http/PATCHED.md).
    stuck = page.js("return [inbetween.frame, inbetween.painted, inbetween.playing]")
    assert shown >= 48, f"playback stalled: only {shown} frames shown in 10 s (frame, painted, playing: {stuck})"


def lsp_preview(binary, folder, changes):
    """The preview `inbetween lsp` hosts for the reference film's unsaved text: didChange to its new
    frame painted, and the cursor on a key seeking the page to its frame."""
    with open(os.path.join(ROOT, "scenes", "reference.dope")) as f:
        text = f.read()
    path = os.path.join(folder, "reference.dope")
    with open(path, "w") as f:
        f.write(text)
    uri = "file://" + path
    lsp = Lsp(binary, folder)
    lsp.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "dope", "version": 1, "text": text}})
    url = lsp.request("workspace/executeCommand", {"command": "inbetween.preview", "arguments": [uri]})
    page = Page(binary, folder, text, name="reference.dope", url=url)
    try:
        page.js("inbetween.zoom(1)")
        page.seek(72)
        times = []
        for i in range(changes + 2):
            version = page.js("return inbetween.version")
            colour = "#%02x%02x%02x" % (0xC0 + i % 32, 0xE6 - i % 16, 0xF9)
            edited = text.replace("color #cde6f9", "color " + colour, 1)
            arm_paint_wait(page, version)
            sent = time.time() * 1000
            lsp.notify(
                "textDocument/didChange",
                {"textDocument": {"uri": uri, "version": i + 2}, "contentChanges": [{"text": edited}]},
            )
            painted = page.driver.execute_async_script("__painted.then(arguments[0]);")
            if i >= 2:
                times.append(painted - sent)
            time.sleep(0.15)
        with open(path) as f:
            assert f.read() == text, "the file on disk is not what was previewed"
        print(f"latency, LSP didChange to new frame painted (reference film, 1920 x 1080, frame 72): {spread(times)}")
        lines = edited.split("\n")
        line = next(i for i, l in enumerate(lines) if l.strip().startswith("key 120 "))
        lsp.notify("inbetween/cursor", {"textDocument": {"uri": uri}, "position": {"line": line, "character": 0}})
        page.wait("inbetween.painted === 120 && inbetween.frame === 120")
        print("cursor: on `key 120`, the page shows frame 120")
    finally:
        page.close()
        lsp.close()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("binary", help="the inbetween binary")
    parser.add_argument("--saves", type=int, default=20, help="saves timed for the latency")
    parser.add_argument("--screenshot", help="also save a screenshot of the page on the reference film here")
    args = parser.parse_args()
    binary = os.path.abspath(args.binary)
    screenshot = os.path.abspath(args.screenshot) if args.screenshot else None
    with tempfile.TemporaryDirectory() as folder:
        check_page(binary, folder)
    with tempfile.TemporaryDirectory() as folder:
        check_sound(binary, folder)
    with tempfile.TemporaryDirectory() as folder:
        latency(binary, folder, args.saves, screenshot)
    with tempfile.TemporaryDirectory() as folder:
        lsp_preview(binary, folder, args.saves)
    print("browser test: all passed")


if __name__ == "__main__":
    sys.exit(main())
