#!/usr/bin/env python3
"""Writes the Lottie twin of a film: the same frames, path for path, for the peer benchmark.

    python3 scripts/reference_lottie.py target/release/inbetween scenes/reference.dope out.json [frames.json]

With a fourth argument it also writes every frame's geometry there (a JSON list of `eval`'s answers).

The reference film (`scenes/reference.dope`, ported from the team's shared/bench/reference-scene.json
by scripts/port_reference.py) has a tube bent by a rubber-sheet skeleton and a moving camera, which
Lottie has no words for. So the twin is built from what inbetween itself draws: every frame's geometry
from `inbetween eval` (the fills' and strokes' points in frame pixels after the camera, in plane
order), one Lottie shape per fill or stroke whose path is a held keyframe at every frame. A Lottie
player then draws exactly our paths: fills (non-zero winding) then strokes per plane, round caps and
joins, each plane over the one below, on a full-frame rectangle of the background's colour.

The frames' geometry is also what the Blend2D side of `benches/peers.rs` draws (scripts/peers.py
reads it with `frames()` below), so all three rasterisers are given the same paths.
"""
import json
import subprocess
import sys


def frames(inbetween, scene):
    """Every frame of the film as `inbetween eval` prints it (the JSON schema is in README.md)."""
    first = json.loads(subprocess.check_output([inbetween, "eval", scene, "--frame", "0"]))
    out = [first]
    for n in range(1, first["film"]["frames"]):
        out.append(json.loads(subprocess.check_output([inbetween, "eval", scene, "--frame", str(n)])))
    return out


def rgba(color):
    """`#rrggbbaa` as Lottie's 0..1 components and opacity percent."""
    c = color.lstrip("#")
    r, g, b, a = (int(c[i : i + 2], 16) / 255 for i in range(0, 8, 2))
    return [r, g, b, 1], a * 100


def path(points, closed):
    """A polygon as a Lottie bezier: vertices with zero tangents."""
    zero = [[0, 0]] * len(points)
    return {"c": closed, "v": [list(p) for p in points], "i": zero, "o": zero}


def shape(kind, items, style):
    """One Lottie group: a path keyframed per frame (held) and its fill or stroke."""
    keys = [{"t": t, "s": [path(points, closed)], "h": 1} for t, (points, closed) in enumerate(items)]
    # A path that never moves is static: one value, as a Lottie exporter writes it.
    if all(k["s"] == keys[0]["s"] for k in keys):
        geometry = {"a": 0, "k": keys[0]["s"][0]}
    else:
        geometry = {"a": 1, "k": keys}
    color, opacity = rgba(style["color"])
    paint = {"ty": kind, "c": {"a": 0, "k": color}, "o": {"a": 0, "k": opacity}}
    if kind == "fl":
        paint["r"] = 1  # non-zero winding
    else:
        widths = style["widths"]
        if all(w == widths[0] for w in widths):
            paint["w"] = {"a": 0, "k": widths[0]}
        else:
            paint["w"] = {"a": 1, "k": [{"t": t, "s": [w], "h": 1} for t, w in enumerate(widths)]}
        paint["lc"] = 2  # round caps
        paint["lj"] = 2  # round joins
    transform = {
        "ty": "tr",
        "p": {"a": 0, "k": [0, 0]},
        "a": {"a": 0, "k": [0, 0]},
        "s": {"a": 0, "k": [100, 100]},
        "r": {"a": 0, "k": 0},
        "o": {"a": 0, "k": 100},
    }
    return {"ty": "gr", "it": [{"ty": "sh", "ks": geometry}, paint, transform]}


def layer(index, name, shapes, frames):
    return {
        "ddd": 0,
        "ind": index,
        "ty": 4,
        "nm": name,
        "sr": 1,
        "ks": {
            "o": {"a": 0, "k": 100},
            "r": {"a": 0, "k": 0},
            "p": {"a": 0, "k": [0, 0, 0]},
            "a": {"a": 0, "k": [0, 0, 0]},
            "s": {"a": 0, "k": [100, 100, 100]},
        },
        "ao": 0,
        # Lottie draws a layer's first shape on top: the strokes come first, then the fills.
        "shapes": shapes[::-1],
        "ip": 0,
        "op": frames,
        "st": 0,
        "bm": 0,
    }


def lottie(film):
    head = film[0]
    size = (head["film"]["width"], head["film"]["height"])
    count = head["film"]["frames"]
    layers = []
    for c, cel in enumerate(head["cels"]):
        shapes = []
        for kind, key in (("fl", "fills"), ("st", "strokes")):
            for i, first in enumerate(cel[key]):
                items = [(f["cels"][c][key][i]["points"], kind == "fl" or f["cels"][c][key][i]["closed"]) for f in film]
                style = {"color": first["color"], "widths": [f["cels"][c][key][i].get("width", 0) for f in film]}
                if any(f["cels"][c][key][i]["color"] != first["color"] for f in film):
                    sys.exit(f"{cel['name']}: a {key[:-1]} changes colour, which this twin does not carry")
                shapes.append(shape(kind, items, style))
        layers.append(layer(c + 2, cel["name"], shapes, count))
    w, h = size
    ground = [[0, 0], [w, 0], [w, h], [0, h]]
    background = shape("fl", [(ground, True)] * count, {"color": head["background"], "widths": [0]})
    # The background's colour is the bottom layer; Lottie lists its layers top first.
    layers.insert(0, layer(1, "background colour", [background], count))
    return {
        "v": "5.7.0",
        "fr": head["film"]["rate"],
        "ip": 0,
        "op": count,
        "w": w,
        "h": h,
        "nm": head["film"]["title"],
        "ddd": 0,
        "assets": [],
        "layers": layers[::-1],
    }


def main():
    if len(sys.argv) not in (4, 5):
        sys.exit(__doc__)
    inbetween, scene, out = sys.argv[1:4]
    film = frames(inbetween, scene)
    with open(out, "w") as f:
        json.dump(lottie(film), f, separators=(",", ":"))
    if len(sys.argv) == 5:
        with open(sys.argv[4], "w") as f:
            json.dump(film, f, separators=(",", ":"))


if __name__ == "__main__":
    main()
