#!/usr/bin/env python3
"""Writes the Synfig twin of a film (a .sif document) for the peer benchmark.

    python3 scripts/reference_sif.py FRAMES.json OUT.sif [FIRST COUNT]

FRAMES.json is every frame as `inbetween eval` prints it (scripts/reference_lottie.py writes it). As
for the Lottie twin, the film's skeleton-bent tube and moving camera have no Synfig equivalent, so the
twin holds inbetween's own frames: a group of layers a frame (its fills as `region` layers, non-zero
winding, then its strokes as `outline` layers with round tips and joins, plane after plane, bottom
first as Synfig stacks them), shown only at its own frame (the group's `amount` is 1 there and 0
elsewhere, constant between waypoints), over a rectangle of the background's colour. FIRST and COUNT
take a stretch of the film (default all of it).
"""
import json
import sys
from xml.sax.saxutils import escape

# Synfig's units: the view box is 8 units wide, y up.
UNIT = 240.0


def colour(hexa):
    c = hexa.lstrip("#")
    r, g, b, a = (int(c[i : i + 2], 16) / 255 for i in range(0, 8, 2))
    return f"<color><r>{r:.6f}</r><g>{g:.6f}</g><b>{b:.6f}</b><a>{a:.6f}</a></color>"


def vector(x, y, w, h):
    return f"<vector><x>{(x - w / 2) / UNIT:.6f}</x><y>{(h / 2 - y) / UNIT:.6f}</y></vector>"


def bline(points, closed, w, h):
    zero = "<vector><x>0</x><y>0</y></vector>"
    entries = "".join(
        "<entry><composite type=\"bline_point\">"
        f"<point>{vector(x, y, w, h)}</point><width><real value=\"1\"/></width>"
        "<origin><real value=\"0.5\"/></origin><split><bool value=\"false\"/></split>"
        f"<t1>{zero}</t1><t2>{zero}</t2><split_radius><bool value=\"true\"/></split_radius>"
        "<split_angle><bool value=\"false\"/></split_angle></composite></entry>"
        for x, y in points
    )
    loop = "true" if closed else "false"
    return f'<param name="bline"><bline type="bline_point" loop="{loop}">{entries}</bline></param>'


def region(fill, w, h):
    return (
        '<layer type="region" active="true" version="0.1">'
        f'<param name="color">{colour(fill["color"])}</param>'
        '<param name="winding_style"><integer value="0"/></param>'
        '<param name="antialias"><bool value="true"/></param>'
        f"{bline(fill['points'], True, w, h)}</layer>"
    )


def outline(stroke, w, h):
    return (
        '<layer type="outline" active="true" version="0.2">'
        f'<param name="color">{colour(stroke["color"])}</param>'
        f'<param name="width"><real value="{stroke["width"] / UNIT:.6f}"/></param>'
        '<param name="sharp_cusps"><bool value="false"/></param>'
        '<param name="round_tip[0]"><bool value="true"/></param>'
        '<param name="round_tip[1]"><bool value="true"/></param>'
        '<param name="homogeneous_width"><bool value="true"/></param>'
        '<param name="antialias"><bool value="true"/></param>'
        f"{bline(stroke['points'], stroke['closed'], w, h)}</layer>"
    )


def shown_at(n):
    """A group's amount: 1 at frame n, 0 at every other frame."""
    keys = [(n, 1)]
    if n > 0:
        keys.insert(0, (n - 1, 0))
    keys.append((n + 1, 0))
    waypoints = "".join(
        f'<waypoint time="{t}f" before="constant" after="constant"><real value="{v}"/></waypoint>' for t, v in keys
    )
    return f'<param name="amount"><animated type="real">{waypoints}</animated></param>'


def sif(film, first, count):
    head = film[0]["film"]
    w, h = head["width"], head["height"]
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<canvas version="1.2" width="{w}" height="{h}" xres="2834.645669" yres="2834.645669" '
        f'gamma-r="1" gamma-g="1" gamma-b="1" view-box="{-w / 2 / UNIT:.6f} {h / 2 / UNIT:.6f} '
        f'{w / 2 / UNIT:.6f} {-h / 2 / UNIT:.6f}" antialias="1" fps="{head["rate"]}" '
        f'begin-time="{first}f" end-time="{first + count - 1}f" bgcolor="1 1 1 0">',
        f"<name>{escape(head['title'])}</name>",
        '<layer type="rectangle" active="true" version="0.2">'
        f'<param name="color">{colour(film[0]["background"])}</param>'
        f'<param name="point1">{vector(0, 0, w, h)}</param><param name="point2">{vector(w, h, w, h)}</param></layer>',
    ]
    for n in range(first, first + count):
        frame = film[n]
        layers = []
        for cel in frame["cels"]:
            layers += [region(f, w, h) for f in cel["fills"]]
            layers += [outline(s, w, h) for s in cel["strokes"]]
        out.append(
            f'<layer type="group" active="true" version="0.3" desc="frame {n}">{shown_at(n)}'
            f'<param name="canvas"><canvas>{"".join(layers)}</canvas></param></layer>'
        )
    out.append("</canvas>")
    return "\n".join(out)


def main():
    if len(sys.argv) not in (3, 5):
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        film = json.load(f)
    first, count = (int(sys.argv[3]), int(sys.argv[4])) if len(sys.argv) == 5 else (0, len(film))
    with open(sys.argv[2], "w") as f:
        f.write(sif(film, first, count))


if __name__ == "__main__":
    main()
