//! SVG frames: the composite as one group per cel in plane order, the surfaces, or the lines pass
//! with hidden lines removed geometrically (`paint::vector`).

use crate::frame::Frame;
use crate::model::{Rgba, Sheet};
use crate::paint::Pass;
use crate::paint::overlay::BONE;
use crate::paint::vector::visible_lines;
use glam::DVec2;

/// `#rrggbbaa` of a colour, channels rounded to 8 bits.
pub(super) fn hex(c: Rgba) -> String {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    format!("#{:02x}{:02x}{:02x}{:02x}", b(c.r), b(c.g), b(c.b), b(c.a))
}

/// A frame as SVG for a pass: the composite (plane order), the surfaces (fills only), or the lines with
/// hidden parts removed geometrically (only the visible segments, for plotters and vector editors).
pub fn frame_svg_pass(sheet: &Sheet, frame: &Frame, pass: Pass) -> String {
    match pass {
        Pass::Composite => frame_svg(sheet, frame),
        Pass::Surfaces => {
            let mut surfaces = frame.clone();
            for p in &mut surfaces.planes {
                p.strokes.clear();
            }
            frame_svg(sheet, &surfaces)
        }
        Pass::Lines => lines_svg(sheet, frame),
    }
}

/// The hidden-line image as SVG: each visible piece of each stroke is a path, grouped by cel.
fn lines_svg(sheet: &Sheet, frame: &Frame) -> String {
    let visible = visible_lines(frame);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\">\n",
        frame.width, frame.height
    );
    if let Some(bg) = frame.background {
        let h = hex(bg);
        out.push_str(&format!(
            "  <rect width=\"100%\" height=\"100%\" fill=\"{}\" fill-opacity=\"{}\"/>\n",
            &h[..7],
            short(f64::from(bg.a))
        ));
    }
    let mut current: Option<usize> = None;
    for v in &visible {
        if current != Some(v.plane) {
            if current.is_some() {
                out.push_str("  </g>\n");
            }
            out.push_str(&format!(
                "  <g id=\"cel-{}\">\n",
                sheet.cels[frame.planes[v.plane].cel].name
            ));
            current = Some(v.plane);
        }
        let h = hex(v.color);
        for line in &v.polylines {
            let d = path_data(line, false);
            out.push_str(&format!(
                "    <path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-opacity=\"{}\" stroke-width=\"{}\" stroke-linecap=\"round\" stroke-linejoin=\"round\"/>\n",
                d,
                &h[..7],
                short(f64::from(v.color.a)),
                short(v.width)
            ));
        }
    }
    if current.is_some() {
        out.push_str("  </g>\n");
    }
    out.push_str("</svg>\n");
    out
}

/// A number at 3 decimals without trailing zeros: SVG coordinates a thousandth of a pixel apart are
/// indistinguishable, and the files stay small.
fn short(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

/// A frame as an SVG document: one group per cel in plane order (lower cels first), paint under ink,
/// skeletons (if composed with them) on top.
pub fn frame_svg(sheet: &Sheet, frame: &Frame) -> String {
    let d = path_data;
    let paint = |c: Rgba| {
        let h = hex(c);
        (
            h[..7].to_string(),
            format!("{}", (f64::from(c.a.clamp(0.0, 1.0)) * 1000.0).round() / 1000.0),
        )
    };
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\">\n",
        frame.width, frame.height
    );
    if let Some(bg) = frame.background {
        let (c, a) = paint(bg);
        out.push_str(&format!(
            "  <rect width=\"100%\" height=\"100%\" fill=\"{c}\" fill-opacity=\"{a}\"/>\n"
        ));
    }
    for plane in &frame.planes {
        let cel = &sheet.cels[plane.cel];
        out.push_str(&format!("  <g id=\"cel-{}\">\n", cel.name));
        for f in &plane.fills {
            let (c, a) = paint(f.color);
            out.push_str(&format!(
                "    <path d=\"{}\" fill=\"{c}\" fill-opacity=\"{a}\" fill-rule=\"nonzero\"/>\n",
                d(&f.points, true)
            ));
        }
        for s in &plane.strokes {
            let (c, a) = paint(s.color);
            out.push_str(&format!(
                "    <path d=\"{}\" fill=\"none\" stroke=\"{c}\" stroke-opacity=\"{a}\" stroke-width=\"{}\" stroke-linecap=\"round\" stroke-linejoin=\"round\"/>\n",
                d(&s.points, s.closed),
                short(s.width)
            ));
        }
        out.push_str("  </g>\n");
    }
    for (plane, sk) in frame.planes.iter().filter_map(|p| p.skeleton.as_ref().map(|s| (p, s))) {
        out.push_str(&format!(
            "  <g id=\"skeleton-{}\" fill=\"none\" stroke=\"{}\">\n",
            sheet.cels[plane.cel].name,
            {
                let [r, g, b] = BONE;
                format!("#{r:02x}{g:02x}{b:02x}")
            }
        ));
        for p in &sk.pieces {
            for b in [&p.plus, &p.minus] {
                out.push_str(&format!(
                    "    <path d=\"{}\" stroke-width=\"1\" stroke-opacity=\"0.55\"/>\n",
                    d(b, false)
                ));
            }
            out.push_str(&format!("    <path d=\"{}\" stroke-width=\"2\"/>\n", d(&p.core, false)));
        }
        out.push_str("  </g>\n");
    }
    out.push_str("</svg>\n");
    out
}

/// SVG path data of a polyline: `M x y L x y …`, with `Z` when closed.
fn path_data(points: &[DVec2], closed: bool) -> String {
    let mut s = String::new();
    for (i, p) in points.iter().enumerate() {
        s.push_str(&format!(
            "{}{} {} ",
            if i == 0 { "M" } else { "L" },
            short(p.x),
            short(p.y)
        ));
    }
    if closed {
        s.push('Z');
    }
    s.trim_end().to_string()
}
