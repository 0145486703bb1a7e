#!/usr/bin/env python3
"""Ports the team's reference film (shared/bench/reference-scene.json) to a dope sheet.

    python3 scripts/port_reference.py ../shared/bench/reference-scene.json \
        | cargo run --release -- fmt - > scenes/reference.dope

The output goes through `inbetween fmt` so that the scene is in the canonical layout that
tests/fmt.rs keeps every scene in.

The JSON is plain geometry in pixels and maps one to one onto the language: cels with their levels,
key drawings and laws, the tube's rest skeleton and its control sequence (smooth), and the camera.
The benchmark also renders the same film with the tube's skeleton binding removed, to measure what
skeleton control costs.
"""
import json
import sys


def num(v):
    s = f"{float(v):.3f}".rstrip("0").rstrip(".")
    return "0" if s == "-0" else s


def pts(points):
    return " ".join(f"({num(x)}, {num(y)})" for x, y in points)


def skeleton(s):
    return f"core {pts(s['core'])}  plus {pts(s['plus'])}  minus {pts(s['minus'])}"


def drawing(name, d, out):
    out.append(f"drawing {name} {{")
    for f in d.get("fills", []):
        out.append(f"  fill {pts(f['points'])} color {f['color']}")
    for s in d.get("strokes", []):
        closed = "closed " if s.get("closed") else ""
        out.append(f"  stroke {closed}{pts(s['points'])} width {num(s['width'])} color {s['color']}")
    out.append("}")
    out.append("")


def main():
    src = json.load(open(sys.argv[1]))
    film = src["film"]
    w, h = film["size"]
    out = [
        "# The reference film for benchmarks, ported from shared/bench/reference-scene.json by",
        "# scripts/port_reference.py: do not edit by hand.",
        "# " + src["about"],
        "",
        f'film "reference" {{ size {w} x {h}  rate {num(film["rate"])}  frames {film["frames"]}'
        f'  background {film["background"]}  verify 0 72 200 }}',
        "",
    ]
    for cel in src["cels"]:
        out.append(f"# cel {cel['name']}: {cel.get('note', '')}")
        if "drawing" in cel:
            drawing(cel["name"], cel["drawing"], out)
        for name, d in cel.get("drawings", {}).items():
            drawing(f"{cel['name']}_{name}", d, out)
        rig = ""
        if "rest_skeleton" in cel:
            name = cel["name"]
            out.append(f"skeleton {name}_rest {{ {skeleton(cel['rest_skeleton'])} }}")
            out.append("")
            out.append(f"control {name}_motion {{")
            law = cel.get("law", "linear")
            for cf in cel.get("control_frames", []):
                out.append(f"  key {cf['frame']} {{ {skeleton(cf['skeleton'])} }} {law}")
            out.append("}")
            out.append("")
            rig = f" skeleton {name}_rest control {name}_motion"
        out.append(f"cel {cel['name']} level {cel['level']}{rig} {{")
        if "keys" in cel:
            for k in cel["keys"]:
                law = f" {k['law']}" if "law" in k else ""
                out.append(f"  key {k['frame']} {cel['name']}_{k['drawing']}{law}")
        else:
            out.append(f"  key 0 {cel['name']}")
        out.append("}")
        out.append("")
    cam = src["camera_variant"]
    out.append(f"# camera: {cam['note']}")
    out.append("camera {")
    for k in cam["keys"]:
        pan, tilt = k["pan_px"]
        out.append(
            f"  key {k['frame']} pan {num(pan)} tilt {num(tilt)} zoom {num(k['zoom'])}"
            f" rotate {num(k['rotate_deg'])} smooth"
        )
    out.append("}")
    print("\n".join(out))


if __name__ == "__main__":
    main()
