#!/usr/bin/env python3
"""The peers' side of `benches/peers.rs`: ThorVG and Blend2D drawing the reference film's frames.

    python3 scripts/peers.py thorvg LOTTIE            # ThorVG's software canvas, one thread
    python3 scripts/peers.py blend2d FRAMES           # Blend2D, synchronous (one thread)
    python3 scripts/peers.py thorvg-png LOTTIE DIR K N  # ThorVG + Pillow PNG (level 1): frames K, K+N, …
    python3 scripts/peers.py check INBETWEEN          # the three draw the same pictures (run by .ci/run)

LOTTIE is the film's twin from scripts/reference_lottie.py; FRAMES is a JSON list of every frame as
`inbetween eval` prints it (scripts/reference_lottie.py's frames()). A worker loads everything, says
`ready` on standard output, and then for each line read answers one line of JSON:

- `film`: draws every frame once into one preallocated buffer and answers each frame's time in ns;
- `empty`: draws the background alone, as many times as the film has frames, and answers the times;
- `quit`: exits.

The bench process pins every worker to the same core and asks them in turn, so the rasterisers are
timed interleaved, in the same minute, on the same frames. Only the drawing is timed: ThorVG's
`update`/`draw`/`sync` after `set_frame` (its Lottie paths are keyframes, so the update builds each
path anew, as a player does), Blend2D's clear, fills and strokes and `flush`; the paths are built
before timing, as inbetween's frames are evaluated before its raster is timed.
"""
import json
import sys
import time


def answer(value):
    sys.stdout.write(json.dumps(value) + "\n")
    sys.stdout.flush()


def serve(draw_film, draw_empty, count):
    answer("ready")
    for line in sys.stdin:
        command = line.strip()
        if command == "film":
            answer([draw_film(n) for n in range(count)])
        elif command == "empty":
            answer([draw_empty() for _ in range(count)])
        elif command == "quit":
            return
        else:
            sys.exit(f"peers.py: unknown command {command!r}")


def thorvg_player(lottie):
    """ThorVG's software canvas playing `lottie`, one thread, into one preallocated buffer: the
    engine, the film's size and length, the canvas and a function that draws frame n on it."""
    import thorvg_python as tvg

    with open(lottie) as f:
        head = json.load(f)
    w, h, count = head["w"], head["h"], int(head["op"])
    engine = tvg.Engine(threads=0)
    canvas = tvg.SwCanvas(engine)
    canvas.set_target(w, h)
    animation = tvg.LottieAnimation(engine)
    picture = animation.get_picture()
    if picture.load(lottie) != tvg.Result.SUCCESS:
        sys.exit(f"thorvg cannot load {lottie}")
    canvas.add(picture)

    def draw(n):
        animation.set_frame(float(n))
        canvas.update()
        canvas.draw(True)
        canvas.sync()

    return engine, w, h, count, canvas, draw


def thorvg(lottie, png=None):
    import thorvg_python as tvg

    engine, w, h, count, canvas, draw = thorvg_player(lottie)
    empty = tvg.SwCanvas(engine)
    empty.set_target(w, h)
    ground = tvg.Shape(engine)
    ground.append_rect(0, 0, w, h, 0, 0, True)
    ground.set_fill_color(255, 255, 255, 255)
    empty.add(ground)

    def frame(n):
        start = time.perf_counter_ns()
        draw(n)
        return time.perf_counter_ns() - start

    def background():
        start = time.perf_counter_ns()
        empty.update()
        empty.draw(True)
        empty.sync()
        return time.perf_counter_ns() - start

    if png is None:
        serve(frame, background, count)
        return
    from PIL import Image

    folder, first, step = png
    answer("ready")
    for line in sys.stdin:
        if line.strip() != "film":
            return
        start = time.perf_counter_ns()
        for n in range(int(first), count, int(step)):
            frame(n)
            image = Image.frombuffer("RGBA", (w, h), canvas.buffer_arr, "raw", "RGBA", 0, 1)
            image.convert("RGB").save(f"{folder}/f_{n:04}.png", compress_level=1)
        answer(time.perf_counter_ns() - start)


def rgba(color):
    """`#rrggbbaa` as the colour tuple blend2d-python takes: 0..1 floats, blue first (its binding
    puts the tuple's first component in the blue channel, as the check's picture shows)."""
    c = color.lstrip("#")
    r, g, b, a = (int(c[i : i + 2], 16) / 255 for i in range(0, 8, 2))
    return (b, g, r, a)


def blend2d_film(frames):
    """Every frame as Blend2D paths, built once: per plane its fills, then its strokes."""
    import blend2d as bl

    def path(points, closed):
        p = bl.BLPath()
        p.move_to(*points[0])
        for x, y in points[1:]:
            p.line_to(x, y)
        if closed:
            p.close()
        return p

    film = []
    for f in frames:
        items = []
        for cel in f["cels"]:
            items += [("fill", path(s["points"], True), rgba(s["color"]), 0) for s in cel["fills"]]
            items += [
                ("stroke", path(s["points"], s["closed"]), rgba(s["color"]), s["width"]) for s in cel["strokes"]
            ]
        film.append(items)
    return film


def blend2d_canvas(frames):
    import blend2d as bl

    w, h = frames[0]["film"]["width"], frames[0]["film"]["height"]
    image = bl.BLImage(w, h, bl.BLFormat.PRGB32)
    background = rgba(frames[0]["background"])
    film = blend2d_film(frames)
    ctx = bl.BLContext(image)

    def draw(items):
        ctx.comp_op = bl.BLCompOp.SRC_COPY
        ctx.set_fill_style(background)
        ctx.fill_all()
        ctx.comp_op = bl.BLCompOp.SRC_OVER
        ctx.fill_rule = bl.BLFillRule.NON_ZERO
        ctx.set_stroke_caps(bl.BLStrokeCap.CAP_ROUND)
        ctx.stroke_join = bl.BLStrokeJoin.JOIN_ROUND
        for kind, p, color, width in items:
            if kind == "fill":
                ctx.set_fill_style(color)
                ctx.fill_path(p)
            else:
                ctx.set_stroke_style(color)
                ctx.stroke_width = width
                ctx.stroke_path(p)
        ctx.flush()

    return image, film, draw


def blend2d(frames_file):
    with open(frames_file) as f:
        frames = json.load(f)
    _, film, draw = blend2d_canvas(frames)

    def frame(n):
        start = time.perf_counter_ns()
        draw(film[n])
        return time.perf_counter_ns() - start

    def background():
        start = time.perf_counter_ns()
        draw([])
        return time.perf_counter_ns() - start

    serve(frame, background, len(film))


def check(inbetween):
    """Draws frames of the reference film with ThorVG, Blend2D, Synfig (where installed) and
    `inbetween render` and fails unless the pictures agree but for anti-aliasing: the benchmark
    compares rasterisers drawing the same thing only while this holds (same paths, plane order, fill
    rule, caps, joins, colours)."""
    import glob
    import os
    import shutil
    import subprocess
    import tempfile

    import numpy as np
    from PIL import Image

    here = os.path.dirname(os.path.abspath(__file__))
    sys.path.insert(0, here)
    import reference_lottie
    import reference_sif

    scene = os.path.join(here, "..", "scenes", "reference.dope")
    film = reference_lottie.frames(inbetween, scene)
    failed = False

    def agree(n, name, ours, picture):
        nonlocal failed
        d = np.abs(ours - np.asarray(picture.convert("RGB"), dtype=int)).max(axis=2)
        beyond = int((d > 8).sum())
        ok = d.max() <= 64 and beyond <= d.size // 2000
        failed |= not ok
        print(f"peers check: frame {n}, {name}: {beyond} pixels beyond 8 levels, largest {d.max()}" + ("" if ok else "  FAILED"))

    with tempfile.TemporaryDirectory() as folder:
        lottie = os.path.join(folder, "twin.json")
        with open(lottie, "w") as f:
            json.dump(reference_lottie.lottie(film), f)
        _, w, h, _, canvas, thorvg_draw = thorvg_player(lottie)
        image, pictures, blend2d_draw = blend2d_canvas(film)
        ours = {}
        for n in (0, 118, 239):
            subprocess.run(
                [inbetween, "render", scene, "-q", "--force", "--frames", str(n), "-o", os.path.join(folder, "ours_####.png")],
                check=True,
            )
            ours[n] = np.asarray(Image.open(os.path.join(folder, f"ours_{n:04}.png")).convert("RGB"), dtype=int)
            thorvg_draw(n)
            agree(n, "ThorVG", ours[n], Image.frombuffer("RGBA", (w, h), canvas.buffer_arr, "raw", "RGBA", 0, 1))
            blend2d_draw(pictures[n])
            b2d = os.path.join(folder, "blend2d.png")
            image.writeToFile(b2d)
            agree(n, "Blend2D", ours[n], Image.open(b2d))
        if shutil.which("synfig"):
            n = 118
            twin = os.path.join(folder, "twin.sif")
            with open(twin, "w") as f:
                f.write(reference_sif.sif(film, n, 1))
            out = os.path.join(folder, "synfig")
            os.mkdir(out)
            subprocess.run(["synfig", "-T", "1", twin, "-t", "png", "-o", os.path.join(out, "f.png")], check=True, capture_output=True)
            (made,) = glob.glob(os.path.join(out, "*.png"))
            agree(n, "Synfig", ours[n], Image.open(made))
        else:
            print("peers check: no synfig here, its twin is not checked")
        if failed:
            sys.exit("peers check: the peers do not draw inbetween's pictures")
        print("peers check: the peers draw inbetween's pictures")


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "check":
        check(sys.argv[2])
        return
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    kind, rest = sys.argv[1], sys.argv[2:]
    if kind == "thorvg":
        thorvg(rest[0])
    elif kind == "thorvg-png":
        thorvg(rest[0], png=rest[1:4])
    elif kind == "blend2d":
        blend2d(rest[0])
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
