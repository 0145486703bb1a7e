//! Key frames → the in-between drawing of each cel at a frame (before the camera).
//!
//! Per frame, in-betweening is `p = a + (b − a)·s` with `s` the interval's taper over drawings that
//! `geom::correspond` resampled once, and the key's rotation is superimposed: the angle and pivot
//! interpolate with the same weight and the in-between turns about the pivot, so points travel on arcs.
//! A skeleton-bound cel interpolates relative coordinates and maps them through the frame's skeleton.

use crate::geom::rubber::RubberSheet;
use crate::model::{Bound, Cel, Drawing, Fill, Interval, Key, Rel, Skeleton, SmoothRun, Stroke};
use glam::DVec2;

/// Turns points about a pivot, counter-clockwise on screen (y down) for positive degrees.
fn rotate_points<'a>(points: impl Iterator<Item = &'a mut DVec2>, degrees: f64, pivot: DVec2) {
    if degrees == 0.0 {
        return;
    }
    let (sin, cos) = degrees.to_radians().sin_cos();
    for p in points {
        let d = *p - pivot;
        *p = pivot + DVec2::new(cos * d.x + sin * d.y, -sin * d.x + cos * d.y);
    }
}

/// A key's own image: its drawing (mapped through the frame's skeleton when bound), turned.
fn posed(key: &Key, skeleton: Option<&Skeleton>) -> Drawing {
    let mut d = (*key.pose.drawing).clone();
    if let (Some(bound), Some(sk)) = (&key.bound, skeleton) {
        for (p, r) in d.points_mut().zip(bound.rel.iter()) {
            *p = display(sk, *r, *p);
        }
    }
    rotate(&mut d, key.pose.angle, key.pose.pivot);
    d
}

/// Where a point drawn at `p` with relative coordinates `r` shows on a skeleton (outside points stay).
fn display(sk: &Skeleton, r: Rel, p: DVec2) -> DVec2 {
    match r {
        Rel::Inside { piece, l, w } => sk.to_display(piece, l, w),
        Rel::Outside => p,
    }
}

/// The in-between of a bound cel: points inside the same skeleton piece at both keys interpolate their
/// relative `(L, W)` and are mapped through the frame's skeleton; any other point (outside at either key,
/// or in two pieces) interpolates between its two displayed positions.
fn blend_bound(iv: &Interval, (a, b): &(Bound, Bound), s: f64, sk: &Skeleton) -> Drawing {
    let mut d = blend(&iv.from, &iv.to, s);
    let from = iv.from.points().copied().collect::<Vec<_>>();
    let to = iv.to.points().copied().collect::<Vec<_>>();
    for (k, p) in d.points_mut().enumerate() {
        *p = match (a.rel[k], b.rel[k]) {
            (
                Rel::Inside { piece, l: la, w: wa },
                Rel::Inside {
                    piece: pb,
                    l: lb,
                    w: wb,
                },
            ) if piece == pb => sk.to_display(piece, lerp(la, lb, s), lerp(wa, wb, s)),
            (ra, rb) => display(sk, ra, from[k]).lerp(display(sk, rb, to[k]), s),
        };
    }
    d
}

fn rotate(d: &mut Drawing, degrees: f64, pivot: DVec2) {
    rotate_points(d.points_mut(), degrees, pivot);
}

fn lerp(a: f64, b: f64, s: f64) -> f64 {
    a + (b - a) * s
}

/// The weighted sum of two corresponding drawings.
fn blend(from: &Drawing, to: &Drawing, s: f64) -> Drawing {
    Drawing {
        strokes: from
            .strokes
            .iter()
            .zip(&to.strokes)
            .map(|(a, b)| Stroke {
                points: a.points.iter().zip(&b.points).map(|(p, q)| p.lerp(*q, s)).collect(),
                closed: a.closed,
                // An overshooting law can take a width below 0: no ink rather than a negative width.
                width: lerp(a.width, b.width, s).max(0.0),
                color: a.color.lerp(b.color, s),
                span: a.span,
            })
            .collect(),
        fills: from
            .fills
            .iter()
            .zip(&to.fills)
            .map(|(a, b)| Fill {
                points: a.points.iter().zip(&b.points).map(|(p, q)| p.lerp(*q, s)).collect(),
                color: a.color.lerp(b.color, s),
                span: a.span,
            })
            .collect(),
    }
}

/// Points from a smooth run's curves; widths and colours from the interval's keys at weight `u`.
fn smooth_at(run: &SmoothRun, interval: &Interval, frame: f64, u: f64) -> Drawing {
    let mut coords = run.curves.iter().map(|c| c.eval(frame));
    let mut next = || DVec2::new(coords.next().unwrap_or(0.0), coords.next().unwrap_or(0.0));
    let mut d = run.layout.clone();
    for (k, s) in d.strokes.iter_mut().enumerate() {
        for p in &mut s.points {
            *p = next();
        }
        s.width = lerp(interval.from.strokes[k].width, interval.to.strokes[k].width, u).max(0.0);
        s.color = interval.from.strokes[k].color.lerp(interval.to.strokes[k].color, u);
    }
    for (k, f) in d.fills.iter_mut().enumerate() {
        for p in &mut f.points {
            *p = next();
        }
        f.color = interval.from.fills[k].color.lerp(interval.to.fills[k].color, u);
    }
    d
}

/// The cel's drawing at a frame, in scene pixels: a key's own image on its frame, the first key's before
/// it, the last key's after it, an in-between elsewhere. A skeleton-bound cel is shown on `skeleton`
/// (from [`super::skeleton_at`]).
pub fn cel_at(cel: &Cel, frame: f64, skeleton: Option<&Skeleton>) -> Drawing {
    let first = &cel.keys[0];
    let last = &cel.keys[cel.keys.len() - 1];
    if frame <= f64::from(first.frame) {
        return posed(first, skeleton);
    }
    if frame >= f64::from(last.frame) {
        return posed(last, skeleton);
    }
    let i = cel.intervals.partition_point(|iv| f64::from(iv.end) <= frame);
    let iv = &cel.intervals[i];
    if frame == f64::from(iv.start) {
        // On a key, its own drawing: exact, without the points resampling added.
        return posed(&cel.keys[i], skeleton);
    }
    let u = (frame - f64::from(iv.start)) / f64::from(iv.end - iv.start);
    let (s, mut drawing) = match (&iv.smooth, &iv.bound, skeleton) {
        (Some(run), _, _) => (u, smooth_at(run, iv, frame, u)),
        (None, bound, sk) => {
            let s = iv.taper.weight(u);
            // Held or stepped to a key's image: that key's own drawing, exactly.
            if s == 0.0 {
                return posed(&cel.keys[i], skeleton);
            }
            if s == 1.0 {
                return posed(&cel.keys[i + 1], skeleton);
            }
            match (bound, sk) {
                (Some(pair), Some(sk)) => (s, blend_bound(iv, pair, s, sk)),
                _ => (s, blend(&iv.from, &iv.to, s)),
            }
        }
    };
    let angle = lerp(iv.angle.0, iv.angle.1, s);
    let pivot = iv.pivot.0.lerp(iv.pivot.1, s);
    rotate(&mut drawing, angle, pivot);
    drawing
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_is_counter_clockwise_on_screen() {
        let mut p = [DVec2::new(10.0, 0.0)];
        rotate_points(p.iter_mut(), 90.0, DVec2::ZERO);
        // y down: counter-clockwise on screen takes +x to −y (up).
        assert!((p[0] - DVec2::new(0.0, -10.0)).length() < 1e-12);
    }
}
