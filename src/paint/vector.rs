//! A composed [`Frame`] → the visible parts of its lines, computed geometrically: the paper's "composite
//! line image with hidden lines removed" as polylines, for pen plotters and vector editors.
//!
//! Visibility is plane order, as in `raster`: a plane's strokes are hidden by the paint (fills) of every
//! plane above it, never by its own paint (ink lies over paint on a cel). Each fill is its own non-zero
//! winding shape, as the raster fills it, and what hides a plane's ink is the union of all the fills above.
//!
//! How: each hiding fill is first normalised by itself with i_overlay
//! ([`SimplifyShape::simplify_shape_as`] under [`FillRule::NonZero`]): the result is simple contours,
//! outer boundaries counter-clockwise and holes clockwise, so its winding number is exactly 1 inside
//! and 0 outside. Summed over several normalised fills the winding number counts how many fills cover
//! a point, so non-zero winding over all of them is their union — which non-zero over the raw contours
//! is not (two overlapping fills drawn in opposite directions would cancel where they overlap). Each
//! stroke is then clipped against the normalised contours whose bounding boxes meet its own with
//! [`FloatClip::clip_by_as`], fill rule [`FillRule::NonZero`], clip rule `invert: true` (keep what is
//! outside) and `boundary_included: false` (the boundary does not belong to the hider). Contours whose
//! boxes miss the stroke cannot change a winding number along it, so leaving them out is exact, and
//! keeps the integer grid fine (below).
//!
//! Precision: i_overlay's float API maps coordinates onto an integer grid, `x_int = (x - centre) ·
//! scale` with a power-of-two scale chosen from the bounds of the input (its conservative adapter).
//! With the default `i32` engine the budget is 29 bits, a grid of about `extent / 2^29`: 1.5e-5 px for
//! an 8192 px frame, but already 0.02 px for geometry ten million pixels wide. We use the `i64` engine
//! (61 bits, exact 128-bit predicates inside): a grid of about `extent / 2^61`, ~1e-14 px for an 8192 px
//! frame and still ~1e-6 px at a trillion pixels. The bounds are those of one stroke and the contours
//! near it, so far-away or huge geometry elsewhere does not coarsen anyone else's grid. Every output
//! point, cut or original vertex, is within a few grid steps of the exact answer.
//!
//! Decisions at the edges:
//! - A stroke lying exactly along a fill's edge is **visible**: only the open interior of the union
//!   hides (in the raster half of such a line shows). Along an edge shared by two abutting fills both
//!   sides are painted, so it is inside the union and hidden.
//! - What the raster cannot draw neither shows nor hides: a stroke with fewer than two points or with a
//!   coordinate not finite or beyond `f32` range (the raster's path type) is omitted, as is one with alpha
//!   ≤ 0; a fill with alpha ≤ 0, fewer than three points or such coordinates hides nothing. A
//!   semi-transparent fill hides fully (plane order is the visibility rule).
//! - A stroke whose points are all the same (a dot under round caps) is kept whole or omitted whole, by
//!   the winding number of that point (half-open crossing rule at edges).
//! - Pieces of a stroke come in the stroke's direction, ordered by where they start along it, pieces
//!   that meet end to start joined; a closed stroke is a polyline ending at its first point, and a
//!   visible run through that point is one piece. With no fill above near a stroke its points are
//!   returned unchanged (a closed one with its first point repeated), without calling i_overlay.
//!
//! Pure, deterministic (vectors only, no hashing, no threads: i_overlay's multithreading feature is off)
//! and infallible.

use crate::frame::Frame;
use crate::model::{Fill, Rgba, Stroke};
use glam::DVec2;
use i_overlay::core::fill_rule::FillRule;
use i_overlay::float::clip::FloatClip;
use i_overlay::float::simplify::SimplifyShape;
use i_overlay::string::clip::ClipRule;

/// The visible parts of one stroke of a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct VisibleStroke {
    /// Index into `Frame::planes`.
    pub plane: usize,
    /// Index into that plane's `strokes`.
    pub stroke: usize,
    pub width: f64,
    pub color: Rgba,
    /// The visible runs, each at least two points, in the stroke's direction.
    pub polylines: Vec<Vec<DVec2>>,
}

/// For each plane's strokes, bottom plane first, the parts not hidden by the union of the fills
/// (non-zero winding, as the raster fills them) of every plane above it. A plane's own fills never hide
/// its own strokes (ink lies over paint on a cel). Occluder planes (`Plane::occluder == true`) hide
/// but have no strokes of their own. Fully hidden strokes are omitted. Pure, deterministic, infallible.
pub fn visible_lines(frame: &Frame) -> Vec<VisibleStroke> {
    let planes = &frame.planes;
    let inked = |p: &crate::frame::Plane| !p.occluder && !p.strokes.is_empty();
    let Some(lowest) = planes.iter().position(inked) else {
        return Vec::new();
    };
    // Only planes above some ink can hide anything.
    let hiders: Vec<Vec<Hider>> = planes
        .iter()
        .enumerate()
        .map(|(i, p)| if i > lowest { normalise(&p.fills) } else { Vec::new() })
        .collect();
    let mut out = Vec::new();
    for (index, plane) in planes.iter().enumerate() {
        if plane.occluder {
            continue;
        }
        let above = &hiders[index + 1..];
        for (number, stroke) in plane.strokes.iter().enumerate() {
            if let Some(polylines) = visible_parts(stroke, above) {
                out.push(VisibleStroke {
                    plane: index,
                    stroke: number,
                    width: stroke.width,
                    color: stroke.color,
                    polylines,
                });
            }
        }
    }
    out
}

type Pt = [f64; 2];

/// One simple contour of a normalised fill, with its bounding box.
struct Hider {
    contour: Vec<Pt>,
    min: DVec2,
    max: DVec2,
}

/// Coordinates the raster can draw: finite and within `f32` range.
fn drawable(p: DVec2) -> bool {
    const LIMIT: f64 = f32::MAX as f64;
    p.x.abs() <= LIMIT && p.y.abs() <= LIMIT
}

fn bounds(points: impl IntoIterator<Item = DVec2>) -> (DVec2, DVec2) {
    points.into_iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    )
}

/// Each fill as its own non-zero shape: simple contours with winding 1 inside, 0 outside.
fn normalise(fills: &[Fill]) -> Vec<Hider> {
    let mut out = Vec::new();
    for fill in fills {
        let paints = fill.color.a > 0.0;
        if !paints || fill.points.len() < 3 || !fill.points.iter().all(|p| drawable(*p)) {
            continue;
        }
        let raw: Vec<Pt> = fill.points.iter().map(|p| [p.x, p.y]).collect();
        for shape in raw.simplify_shape_as::<i64>(FillRule::NonZero) {
            for contour in shape {
                if contour.len() < 3 {
                    continue;
                }
                let (min, max) = bounds(contour.iter().map(|p| DVec2::new(p[0], p[1])));
                out.push(Hider { contour, min, max });
            }
        }
    }
    out
}

/// The visible runs of one stroke under the normalised fills of the planes above; `None` when nothing
/// of it shows.
fn visible_parts(stroke: &Stroke, above: &[Vec<Hider>]) -> Option<Vec<Vec<DVec2>>> {
    let inks = stroke.color.a > 0.0;
    if !inks || stroke.points.len() < 2 || !stroke.points.iter().all(|p| drawable(*p)) {
        return None;
    }
    let mut path = stroke.points.clone();
    if stroke.closed {
        path.push(stroke.points[0]);
    }
    let (lo, hi) = bounds(path.iter().copied());
    let near: Vec<&[Pt]> = above
        .iter()
        .flatten()
        .filter(|h| h.min.x <= hi.x && h.max.x >= lo.x && h.min.y <= hi.y && h.max.y >= lo.y)
        .map(|h| h.contour.as_slice())
        .collect();
    if near.is_empty() {
        return Some(vec![path]);
    }
    if lo == hi {
        // A dot: no segment for the clipper to cut.
        return (winding(lo, &near) == 0).then(|| vec![path]);
    }
    let string: Vec<Pt> = path.iter().map(|p| [p.x, p.y]).collect();
    let outside = ClipRule {
        invert: true,
        boundary_included: false,
    };
    let mut pieces: Vec<(f64, Vec<DVec2>)> = string
        .clip_by_as::<i64>(&near, FillRule::NonZero, outside)
        .into_iter()
        .filter(|piece| piece.len() >= 2)
        .map(|piece| {
            let piece: Vec<DVec2> = piece.into_iter().map(|p| DVec2::new(p[0], p[1])).collect();
            (position(&path, piece[0]), piece)
        })
        .collect();
    if pieces.is_empty() {
        return None;
    }
    pieces.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut runs: Vec<Vec<DVec2>> = Vec::with_capacity(pieces.len());
    for (_, piece) in pieces {
        match runs.last_mut() {
            Some(run) if run.last() == piece.first() => run.extend_from_slice(&piece[1..]),
            _ => runs.push(piece),
        }
    }
    // A closed stroke's run through its first point: the last run goes on into the first.
    if stroke.closed && runs.len() > 1 && runs[runs.len() - 1].last() == runs[0].first() {
        let first = runs.remove(0);
        let last = runs.last_mut().expect("more than one run");
        last.extend_from_slice(&first[1..]);
    }
    Some(runs)
}

/// Where `p` lies along the polyline, as segment index plus the fraction along it, taking the nearest
/// segment (the first of equally near ones).
fn position(path: &[DVec2], p: DVec2) -> f64 {
    let mut best = (f64::INFINITY, 0.0);
    for (i, w) in path.windows(2).enumerate() {
        let d = w[1] - w[0];
        let len2 = d.length_squared();
        let t = if len2 > 0.0 {
            ((p - w[0]).dot(d) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let dist = (w[0] + d * t).distance_squared(p);
        if dist < best.0 {
            best = (dist, i as f64 + t);
        }
    }
    best.1
}

/// The winding number of the contours about `p` (half-open crossing rule, so points on an edge count
/// on one side of it).
fn winding(p: DVec2, contours: &[&[Pt]]) -> i32 {
    let mut w = 0;
    for contour in contours {
        for (i, a) in contour.iter().enumerate() {
            let b = contour[(i + 1) % contour.len()];
            let side = (b[0] - a[0]) * (p.y - a[1]) - (p.x - a[0]) * (b[1] - a[1]);
            if a[1] <= p.y {
                if b[1] > p.y && side > 0.0 {
                    w += 1;
                }
            } else if b[1] <= p.y && side < 0.0 {
                w -= 1;
            }
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::Plane;

    const RED: Rgba = Rgba {
        r: 1.0,
        g: 0.0,
        b: 0.0,
        a: 1.0,
    };

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    fn line(points: &[(f64, f64)], closed: bool) -> Stroke {
        Stroke {
            points: points.iter().map(|&(x, y)| v(x, y)).collect(),
            closed,
            width: 2.0,
            color: Rgba::BLACK,
            span: Default::default(),
        }
    }

    fn fill(points: &[(f64, f64)]) -> Fill {
        Fill {
            points: points.iter().map(|&(x, y)| v(x, y)).collect(),
            color: RED,
            span: Default::default(),
        }
    }

    /// Axis-aligned square, counter-clockwise in y-up terms.
    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Fill {
        fill(&[(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
    }

    fn reversed(mut f: Fill) -> Fill {
        f.points.reverse();
        f
    }

    fn plane(fills: Vec<Fill>, strokes: Vec<Stroke>) -> Plane {
        Plane {
            cel: 0,
            fills,
            strokes,
            skeleton: None,
            occluder: false,
        }
    }

    fn frame(planes: Vec<Plane>) -> Frame {
        Frame {
            number: 1,
            width: 8192,
            height: 8192,
            background: None,
            planes,
        }
    }

    /// The x extents of the visible runs of a horizontal stroke, left to right.
    fn runs(out: &[VisibleStroke]) -> Vec<(f64, f64)> {
        assert_eq!(out.len(), 1, "{out:?}");
        let mut r: Vec<(f64, f64)> = out[0]
            .polylines
            .iter()
            .map(|p| {
                let xs = p.iter().map(|q| q.x);
                (
                    xs.clone().fold(f64::INFINITY, f64::min),
                    xs.fold(f64::NEG_INFINITY, f64::max),
                )
            })
            .collect();
        r.sort_by(|a, b| a.0.total_cmp(&b.0));
        r
    }

    fn assert_runs(out: &[VisibleStroke], expected: &[(f64, f64)], tolerance: f64) {
        let got = runs(out);
        assert_eq!(got.len(), expected.len(), "{got:?} vs {expected:?}");
        for (g, e) in got.iter().zip(expected) {
            assert!(
                (g.0 - e.0).abs() < tolerance && (g.1 - e.1).abs() < tolerance,
                "{got:?} vs {expected:?}"
            );
        }
    }

    fn length(polylines: &[Vec<DVec2>]) -> f64 {
        polylines
            .iter()
            .flat_map(|p| p.windows(2))
            .map(|w| w[0].distance(w[1]))
            .sum()
    }

    #[test]
    fn a_line_across_a_square_above_is_cut_exactly_at_its_edges() {
        let f = frame(vec![
            plane(vec![], vec![line(&[(0.0, 5.0), (20.0, 5.0)], false)]),
            plane(vec![square(7.25, 0.0, 12.5, 10.0)], vec![]),
        ]);
        let out = visible_lines(&f);
        assert_runs(&out, &[(0.0, 7.25), (12.5, 20.0)], 1e-6);
        assert_eq!((out[0].plane, out[0].stroke), (0, 0));
        assert_eq!((out[0].width, out[0].color), (2.0, Rgba::BLACK));
        // In the stroke's direction and order, and on the line.
        let p = &out[0].polylines;
        assert!(p[0][0].x < p[0][1].x && p[0][1].x <= p[1][0].x + 1e-9, "{p:?}");
        assert!(p.iter().flatten().all(|q| (q.y - 5.0).abs() < 1e-9));
    }

    #[test]
    fn precision_holds_across_an_8192_px_frame() {
        let (a, b) = (1_234.567_890_123, 7_000.000_000_7);
        let f = frame(vec![
            plane(vec![], vec![line(&[(0.0, 4096.3), (8192.0, 4096.3)], false)]),
            plane(vec![square(a, 10.0, b, 8000.0)], vec![]),
        ]);
        assert_runs(&visible_lines(&f), &[(0.0, a), (b, 8192.0)], 1e-9);
    }

    #[test]
    fn a_line_under_a_square_with_a_hole_shows_through_the_hole() {
        // One contour: the outer square, a bridge, the hole wound the other way, back over the bridge.
        let holed = fill(&[
            (0.0, 0.0),
            (10.0, 0.0),
            (10.0, 10.0),
            (0.0, 10.0),
            (0.0, 0.0),
            (3.0, 3.0),
            (3.0, 7.0),
            (7.0, 7.0),
            (7.0, 3.0),
            (3.0, 3.0),
        ]);
        for hole in [holed.clone(), reversed(holed)] {
            let f = frame(vec![
                plane(vec![], vec![line(&[(-5.0, 5.0), (15.0, 5.0)], false)]),
                plane(vec![hole], vec![]),
            ]);
            assert_runs(&visible_lines(&f), &[(-5.0, 0.0), (3.0, 7.0), (10.0, 15.0)], 1e-6);
        }
    }

    #[test]
    fn a_planes_own_fill_does_not_hide_its_line() {
        let stroke = line(&[(0.0, 5.0), (20.0, 5.0)], false);
        let f = frame(vec![plane(vec![square(5.0, 0.0, 15.0, 10.0)], vec![stroke.clone()])]);
        let out = visible_lines(&f);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].polylines, vec![stroke.points]);
    }

    #[test]
    fn a_closed_outline_is_partly_hidden_closing_segment_included() {
        let outline = line(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)], true);
        let f = frame(vec![
            plane(vec![], vec![outline]),
            plane(vec![square(5.0, -1.0, 11.0, 11.0)], vec![]),
        ]);
        let out = visible_lines(&f);
        assert_eq!(out.len(), 1);
        let p = &out[0].polylines;
        // (5,10)–(0,10)–(0,0)–(5,0): the closing side x = 0 is there, and the run through the first
        // point is one piece.
        assert_eq!(p.len(), 1, "{p:?}");
        let expected = [v(5.0, 10.0), v(0.0, 10.0), v(0.0, 0.0), v(5.0, 0.0)];
        assert_eq!(p[0].len(), 4, "{p:?}");
        assert!(p[0].iter().zip(expected).all(|(a, b)| a.distance(b) < 1e-9), "{p:?}");
        assert!((length(p) - 20.0).abs() < 1e-6, "{p:?}");
        assert!(p.iter().flatten().all(|q| q.x <= 5.0 + 1e-9), "{p:?}");
        let left: f64 = p
            .iter()
            .flat_map(|l| l.windows(2))
            .filter(|w| w[0].x.abs() < 1e-9 && w[1].x.abs() < 1e-9)
            .map(|w| w[0].distance(w[1]))
            .sum();
        assert!((left - 10.0).abs() < 1e-6, "{p:?}");
    }

    #[test]
    fn an_occluder_plane_hides_and_has_no_ink() {
        let mut occluder = plane(
            vec![square(5.0, 0.0, 15.0, 10.0)],
            vec![line(&[(0.0, 1.0), (1.0, 1.0)], false)],
        );
        occluder.occluder = true;
        let f = frame(vec![
            plane(vec![], vec![line(&[(0.0, 5.0), (20.0, 5.0)], false)]),
            occluder,
        ]);
        let out = visible_lines(&f);
        assert!(out.iter().all(|s| s.plane == 0));
        assert_runs(&out, &[(0.0, 5.0), (15.0, 20.0)], 1e-6);
    }

    #[test]
    fn without_fills_above_strokes_come_back_unchanged() {
        let open = line(&[(0.0, 0.0), (3.0, 4.0), (3.0, 4.0), (9.0, 1.0)], false);
        let closed = line(&[(1.0, 1.0), (2.0, 1.0), (2.0, 2.0)], true);
        let f = frame(vec![
            plane(vec![square(0.0, 0.0, 9.0, 9.0)], vec![open.clone(), closed.clone()]),
            plane(vec![square(100.0, 100.0, 110.0, 110.0)], vec![open.clone()]),
        ]);
        let out = visible_lines(&f);
        assert_eq!(out.len(), 3);
        assert_eq!((out[0].plane, out[0].stroke), (0, 0));
        assert_eq!(out[0].polylines, vec![open.points.clone()]);
        assert_eq!((out[1].plane, out[1].stroke), (0, 1));
        let mut ring = closed.points.clone();
        ring.push(ring[0]);
        assert_eq!(out[1].polylines, vec![ring]);
        assert_eq!((out[2].plane, out[2].stroke), (1, 0));
        assert_eq!(out[2].polylines, vec![open.points]);
    }

    #[test]
    fn two_overlapping_fills_above_hide_their_union_whatever_their_directions() {
        for second in [square(8.0, 2.0, 14.0, 8.0), reversed(square(8.0, 2.0, 14.0, 8.0))] {
            let f = frame(vec![
                plane(vec![], vec![line(&[(0.0, 5.0), (20.0, 5.0)], false)]),
                plane(vec![square(4.0, 0.0, 10.0, 10.0), second], vec![]),
            ]);
            assert_runs(&visible_lines(&f), &[(0.0, 4.0), (14.0, 20.0)], 1e-6);
        }
        // The same with the fills on two different planes.
        let f = frame(vec![
            plane(vec![], vec![line(&[(0.0, 5.0), (20.0, 5.0)], false)]),
            plane(vec![square(4.0, 0.0, 10.0, 10.0)], vec![]),
            plane(vec![reversed(square(8.0, 2.0, 14.0, 8.0))], vec![]),
        ]);
        assert_runs(&visible_lines(&f), &[(0.0, 4.0), (14.0, 20.0)], 1e-6);
    }

    #[test]
    fn a_stroke_along_a_fill_edge_stays_visible_but_not_along_a_shared_edge() {
        // Along the square's bottom edge: the boundary does not hide.
        let along = line(&[(-5.0, 0.0), (15.0, 0.0)], false);
        let f = frame(vec![
            plane(vec![], vec![along.clone()]),
            plane(vec![square(0.0, 0.0, 10.0, 10.0)], vec![]),
        ]);
        let out = visible_lines(&f);
        assert!((length(&out[0].polylines) - 20.0).abs() < 1e-6, "{out:?}");
        // Between two abutting squares both sides are painted: hidden there.
        let between = line(&[(5.0, -5.0), (5.0, 15.0)], false);
        let f = frame(vec![
            plane(vec![], vec![between]),
            plane(vec![square(0.0, 0.0, 5.0, 10.0), square(5.0, 0.0, 10.0, 10.0)], vec![]),
        ]);
        let out = visible_lines(&f);
        assert!((length(&out[0].polylines) - 10.0).abs() < 1e-6, "{out:?}");
        assert!(
            out[0]
                .polylines
                .iter()
                .flatten()
                .all(|q| q.y <= 0.0 + 1e-9 || q.y >= 10.0 - 1e-9)
        );
    }

    #[test]
    fn a_stroke_touching_a_fill_at_its_end_is_whole() {
        let f = frame(vec![
            plane(vec![], vec![line(&[(0.0, 5.0), (10.0, 5.0)], false)]),
            plane(vec![square(10.0, 0.0, 20.0, 10.0)], vec![]),
        ]);
        assert_runs(&visible_lines(&f), &[(0.0, 10.0)], 1e-9);
    }

    #[test]
    fn wholly_hidden_strokes_are_omitted() {
        let f = frame(vec![
            plane(
                vec![],
                vec![
                    line(&[(2.0, 2.0), (8.0, 8.0), (2.0, 8.0)], true),
                    line(&[(-5.0, 5.0), (15.0, 5.0)], false),
                ],
            ),
            plane(vec![square(0.0, 0.0, 10.0, 10.0)], vec![]),
        ]);
        let out = visible_lines(&f);
        assert_eq!(out.iter().map(|s| s.stroke).collect::<Vec<_>>(), [1]);
        assert_runs(&out, &[(-5.0, 0.0), (10.0, 15.0)], 1e-6);
    }

    #[test]
    fn a_self_intersecting_fill_hides_by_non_zero_winding() {
        // A pentagram: its centre winds twice, so non-zero fills it (even-odd would not).
        let star: Vec<(f64, f64)> = (0..5)
            .map(|k| {
                let a = std::f64::consts::FRAC_PI_2 + f64::from(k * 2) * std::f64::consts::TAU / 5.0;
                (100.0 * a.cos(), 100.0 * a.sin())
            })
            .collect();
        let f = frame(vec![
            plane(vec![], vec![line(&[(-200.0, 0.0), (200.0, 0.0)], false)]),
            plane(vec![fill(&star)], vec![]),
        ]);
        let runs = runs(&visible_lines(&f));
        assert_eq!(runs.len(), 2, "{runs:?}");
        // The hidden stretch is the star's width along y = 0, with its centre.
        assert!(runs[0].1 < -10.0 && runs[1].0 > 10.0, "{runs:?}");
        assert!((runs[0].1 + runs[1].0).abs() < 1e-9, "{runs:?}");
    }

    #[test]
    fn transparent_fills_do_not_hide_but_translucent_ones_do() {
        let stroke = line(&[(0.0, 5.0), (20.0, 5.0)], false);
        let mut clear = square(5.0, 0.0, 15.0, 10.0);
        clear.color.a = 0.0;
        let f = frame(vec![
            plane(vec![], vec![stroke.clone()]),
            plane(vec![clear.clone()], vec![]),
        ]);
        assert_eq!(visible_lines(&f)[0].polylines, vec![stroke.points.clone()]);
        clear.color.a = 0.25;
        let f = frame(vec![plane(vec![], vec![stroke]), plane(vec![clear], vec![])]);
        assert_runs(&visible_lines(&f), &[(0.0, 5.0), (15.0, 20.0)], 1e-6);
    }

    #[test]
    fn degenerate_input_never_panics() {
        let dot = line(&[(5.0, 5.0), (5.0, 5.0)], false);
        let free_dot = line(&[(50.0, 5.0), (50.0, 5.0)], true);
        let lone = line(&[(1.0, 1.0)], false);
        let empty = line(&[], true);
        let nan = line(&[(f64::NAN, 0.0), (1.0, 1.0)], false);
        let dup = line(&[(0.0, 5.0), (0.0, 5.0), (20.0, 5.0), (20.0, 5.0)], false);
        let f = frame(vec![
            plane(vec![], vec![dot, free_dot, lone, empty, nan, dup]),
            plane(
                vec![
                    square(0.0, 0.0, 10.0, 10.0),
                    fill(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)]),
                    fill(&[(0.0, 0.0), (1.0, 1.0)]),
                    fill(&[(3.0, 3.0), (3.0, 3.0), (3.0, 3.0), (3.0, 3.0)]),
                    fill(&[(0.0, 0.0), (f64::INFINITY, 0.0), (0.0, 1.0)]),
                    fill(&[(0.0, 0.0), (1e300, 0.0), (0.0, 1e300)]),
                    fill(&[]),
                ],
                vec![],
            ),
        ]);
        let out = visible_lines(&f);
        // The dot inside the square is hidden, the one outside kept; the degenerate strokes are gone;
        // the duplicated points change nothing; the fills that cannot be drawn hide nothing.
        assert_eq!(out.iter().map(|s| s.stroke).collect::<Vec<_>>(), [1, 5]);
        assert_eq!(out[0].polylines, vec![vec![v(50.0, 5.0), v(50.0, 5.0), v(50.0, 5.0)]]);
        assert_runs(&out[1..], &[(10.0, 20.0)], 1e-9);
    }

    #[test]
    fn huge_coordinates_keep_their_precision_nearby() {
        // A fill a billion pixels wide with a square hole, and unrelated geometry far away.
        let big = 1e9;
        let holed = fill(&[
            (-big, -big),
            (big, -big),
            (big, big),
            (-big, big),
            (-big, -big),
            (100.0, 100.0),
            (100.0, 200.0),
            (300.5, 200.0),
            (300.5, 100.0),
            (100.0, 100.0),
        ]);
        let far = square(1e30, 1e30, 2e30, 2e30);
        let f = frame(vec![
            plane(vec![], vec![line(&[(0.0, 150.0), (400.0, 150.0)], false)]),
            plane(vec![holed, far], vec![]),
        ]);
        assert_runs(&visible_lines(&f), &[(100.0, 300.5)], 1e-6);
        // A stroke out there too.
        let f = frame(vec![
            plane(vec![], vec![line(&[(1e30, 1.5e30), (3e30, 1.5e30)], false)]),
            plane(vec![square(1e30, 1e30, 2e30, 2e30)], vec![]),
        ]);
        assert_runs(&visible_lines(&f), &[(2e30, 3e30)], 1e18);
    }

    #[test]
    fn same_frame_same_lines() {
        let f = frame(vec![
            plane(
                vec![],
                vec![
                    line(&[(0.0, 5.0), (20.0, 5.0), (3.0, 9.0), (17.0, -3.0)], true),
                    line(&[(1.0, 1.0), (19.0, 9.0)], false),
                ],
            ),
            plane(
                vec![square(4.0, 0.0, 10.0, 10.0), reversed(square(8.0, 2.0, 14.0, 8.0))],
                vec![],
            ),
        ]);
        let first = visible_lines(&f);
        assert!(!first.is_empty());
        for _ in 0..3 {
            assert_eq!(visible_lines(&f), first);
        }
    }
}
