//! Trails (the paper's Figure 7(h)): smooth paths joining the successive positions of a skeleton's
//! nodes, and of an unbound cel's stroke ends, across the frames an onion sheet superimposes.

use super::{line, path, rgba8};
use crate::frame::{self, Options, Plane};
use crate::model::{Akima, Sheet};
use glam::DVec2;
use std::collections::BTreeMap;
use tiny_skia::{Paint, Pixmap, Transform};

/// Trails: a blue distinct from the bones.
const TRAIL: (u8, u8, u8, u8) = (43, 108, 176, 200);
/// Trail samples per pixel of chord between successive positions (at least 4 per interval).
const TRAIL_DENSITY: f64 = 0.5;

/// What a trail follows: a skeleton node (cel, piece, node) or a stroke end (cel, stroke, last?).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Track {
    Node(usize, usize, usize),
    StrokeEnd(usize, usize, bool),
}

/// Trails through successive positions of `frames` (each frame with the shift it has on the sheet),
/// of the cels `only` (`None` = all), Akima curves in x and y over the frame number, sampled finely.
/// With `skeletons_only` nothing of an unbound cel is drawn, so neither are its trails. Positions
/// come from unculled frames so stroke indices are stable.
pub(super) fn draw_trails(
    pixmap: &mut Pixmap,
    sheet: &Sheet,
    frames: &[(u32, DVec2)],
    only: Option<&[usize]>,
    skeletons_only: bool,
    paint: &mut Paint,
) {
    let unculled = Options {
        cull: false,
        skeletons: true,
        only,
        occlusion: false,
    };
    let mut tracks: BTreeMap<Track, Vec<(f64, DVec2)>> = BTreeMap::new();
    let mut last_frame = None;
    for &(f, shift) in frames {
        if last_frame.is_some_and(|l| f <= l) {
            continue; // Akima needs strictly increasing frames
        }
        last_frame = Some(f);
        let frame = frame::frame_with(sheet, f, unculled);
        let t = f64::from(f);
        for plane in &frame.planes {
            match &plane.skeleton {
                Some(sk) => {
                    for (pi, piece) in sk.pieces.iter().enumerate() {
                        for (ni, node) in piece.core.iter().enumerate() {
                            tracks
                                .entry(Track::Node(plane.cel, pi, ni))
                                .or_default()
                                .push((t, *node + shift));
                        }
                    }
                }
                None if skeletons_only => {}
                None => add_stroke_ends(&mut tracks, plane, t, shift),
            }
        }
    }
    paint.set_color(rgba8(TRAIL));
    for positions in tracks.values() {
        if let Some(p) = trail_path(positions) {
            pixmap.stroke_path(&p, paint, &line(1.0), Transform::identity(), None);
        }
    }
}

fn add_stroke_ends(tracks: &mut BTreeMap<Track, Vec<(f64, DVec2)>>, plane: &Plane, t: f64, shift: DVec2) {
    for (si, stroke) in plane.strokes.iter().enumerate() {
        let (Some(first), Some(last)) = (stroke.points.first(), stroke.points.last()) else {
            continue;
        };
        tracks
            .entry(Track::StrokeEnd(plane.cel, si, false))
            .or_default()
            .push((t, *first + shift));
        if !stroke.closed && stroke.points.len() > 1 {
            tracks
                .entry(Track::StrokeEnd(plane.cel, si, true))
                .or_default()
                .push((t, *last + shift));
        }
    }
}

/// The smooth path through a track's positions; `None` for fewer than two or a point that never moves.
fn trail_path(positions: &[(f64, DVec2)]) -> Option<tiny_skia::Path> {
    if positions.len() < 2 || positions.iter().any(|(_, p)| !p.is_finite()) {
        return None;
    }
    let first = positions[0].1;
    if positions.iter().all(|(_, p)| p.distance(first) < 0.5) {
        return None;
    }
    let ts: Vec<f64> = positions.iter().map(|(t, _)| *t).collect();
    let xs: Vec<f64> = positions.iter().map(|(_, p)| p.x).collect();
    let ys: Vec<f64> = positions.iter().map(|(_, p)| p.y).collect();
    let (ax, ay) = (Akima::new(&ts, &xs), Akima::new(&ts, &ys));
    let mut points = vec![first];
    for w in positions.windows(2) {
        let ((t0, p0), (t1, p1)) = (w[0], w[1]);
        let n = ((p0.distance(p1) * TRAIL_DENSITY).ceil() as usize).clamp(4, 256);
        for k in 1..=n {
            let t = t0 + (t1 - t0) * k as f64 / n as f64;
            points.push(DVec2::new(ax.eval(t), ay.eval(t)));
        }
    }
    path(&points, false)
}
