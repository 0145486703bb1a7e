//! Stroke correspondence: key drawings resampled so in-betweening is a weighted sum, computed once per
//! key pair by `resolve`.
//!
//! Stroke k of one key drawing maps to stroke k of the next, fill k to fill k. Polylines with equal
//! vertex counts pair vertex i with vertex i: the drawer's own point-to-point correspondence, as in
//! Lottie, Flash and Toon Boom. Polylines with different vertex counts are all resampled at the union
//! of their normalised arc-length vertex positions (closed outlines include the closing edge). Either
//! way each keeps all of its own vertices — and therefore its exact shape on its own key frame — and
//! all get the same number of points. Skeleton binding densifies a corresponded pair with
//! [`densify_pair`], which splits edge i of both alike, so the pairing survives it.

use crate::model::{Akima, Drawing, Fill, SmoothRun, Stroke};
use glam::DVec2;

/// Why two key drawings cannot be in-betweened.
#[derive(Debug, Clone, PartialEq)]
pub enum Mismatch {
    /// Stroke counts of the earlier and later drawing.
    Strokes(usize, usize),
    /// Fill counts of the earlier and later drawing.
    Fills(usize, usize),
    /// Stroke index that is closed in one drawing and open in the other.
    Closed(usize),
}

/// Positions of vertices at which two parameters count as the same.
const SAME_PARAM: f64 = 1e-9;

/// Normalised arc-length position of each vertex (and of the closing vertex, for a closed outline).
/// A polyline of zero length is parameterised by vertex index, so it still resamples deterministically.
fn arc_params(points: &[DVec2], closed: bool) -> Vec<f64> {
    let n = points.len();
    let count = if closed { n + 1 } else { n };
    let mut params = Vec::with_capacity(count);
    let mut total = 0.0;
    params.push(0.0);
    for i in 1..count {
        total += points[i % n].distance(points[i - 1]);
        params.push(total);
    }
    if total > 0.0 {
        for p in &mut params {
            *p /= total;
        }
    } else {
        let last = (count - 1).max(1) as f64;
        for (i, p) in params.iter_mut().enumerate() {
            *p = i as f64 / last;
        }
    }
    params
}

/// The sorted union of parameter lists, positions closer than [`SAME_PARAM`] merged.
fn union(lists: &[Vec<f64>]) -> Vec<f64> {
    let mut all: Vec<f64> = lists.iter().flatten().copied().collect();
    all.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = Vec::with_capacity(all.len());
    for p in all {
        if out.last().is_none_or(|last| p - last > SAME_PARAM) {
            out.push(p);
        }
    }
    out
}

/// Samples a polyline (with its vertex parameters) at the given parameters. For a closed outline the
/// last parameter (1, the closing vertex) is dropped: the path closes back to the first point.
fn resample(points: &[DVec2], closed: bool, own: &[f64], at: &[f64]) -> Vec<DVec2> {
    let n = points.len();
    let vertex = |i: usize| points[i % n];
    let take = if closed { at.len() - 1 } else { at.len() };
    let mut out = Vec::with_capacity(take);
    let mut seg = 0;
    for &t in &at[..take] {
        while seg + 2 < own.len() && own[seg + 1] < t {
            seg += 1;
        }
        let (t0, t1) = (own[seg], own[seg + 1]);
        let p = if (t - t0).abs() <= SAME_PARAM {
            vertex(seg)
        } else if (t - t1).abs() <= SAME_PARAM {
            vertex(seg + 1)
        } else {
            let f = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
            vertex(seg).lerp(vertex(seg + 1), f)
        };
        out.push(p);
    }
    out
}

/// Corresponding outlines of several drawings with one point count: as drawn where they already share
/// one (paired by index), else resampled to one shared set of arc-length parameters.
fn resample_all(outlines: &[(&[DVec2], bool)]) -> Vec<Vec<DVec2>> {
    if outlines.windows(2).all(|w| w[0].0.len() == w[1].0.len()) {
        return outlines.iter().map(|(p, _)| p.to_vec()).collect();
    }
    let params: Vec<Vec<f64>> = outlines.iter().map(|(p, c)| arc_params(p, *c)).collect();
    let at = union(&params);
    outlines
        .iter()
        .zip(&params)
        .map(|((p, c), own)| resample(p, *c, own, &at))
        .collect()
}

fn check(drawings: &[&Drawing]) -> Result<(), Mismatch> {
    for pair in drawings.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if a.strokes.len() != b.strokes.len() {
            return Err(Mismatch::Strokes(a.strokes.len(), b.strokes.len()));
        }
        if a.fills.len() != b.fills.len() {
            return Err(Mismatch::Fills(a.fills.len(), b.fills.len()));
        }
        if let Some(k) = a.strokes.iter().zip(&b.strokes).position(|(x, y)| x.closed != y.closed) {
            return Err(Mismatch::Closed(k));
        }
    }
    Ok(())
}

/// Resamples corresponding drawings so that every stroke and fill has the same point count in all of them.
fn correspond_all(drawings: &[&Drawing]) -> Result<Vec<Drawing>, Mismatch> {
    check(drawings)?;
    let mut out: Vec<Drawing> = drawings.iter().map(|_| Drawing::default()).collect();
    for k in 0..drawings[0].strokes.len() {
        let outlines: Vec<(&[DVec2], bool)> = drawings
            .iter()
            .map(|d| (d.strokes[k].points.as_slice(), d.strokes[k].closed))
            .collect();
        for (i, points) in resample_all(&outlines).into_iter().enumerate() {
            out[i].strokes.push(Stroke {
                points,
                ..drawings[i].strokes[k].clone()
            });
        }
    }
    for k in 0..drawings[0].fills.len() {
        let outlines: Vec<(&[DVec2], bool)> = drawings.iter().map(|d| (d.fills[k].points.as_slice(), true)).collect();
        for (i, points) in resample_all(&outlines).into_iter().enumerate() {
            out[i].fills.push(Fill {
                points,
                ..drawings[i].fills[k].clone()
            });
        }
    }
    Ok(out)
}

/// Corresponds two key drawings: both resampled so stroke k (and fill k) have equal point counts.
pub fn correspond(a: &Drawing, b: &Drawing) -> Result<(Drawing, Drawing), Mismatch> {
    let mut both = correspond_all(&[a, b])?;
    let to = both.pop().expect("two drawings in");
    let from = both.pop().expect("two drawings in");
    Ok((from, to))
}

/// How many equal pieces the edge from `a` to `b` needs so that none is longer than `step`.
fn pieces(a: DVec2, b: DVec2, step: f64) -> usize {
    (a.distance(b) / step).ceil() as usize
}

/// An outline with edge `i` (the closing edge of a closed one too) split evenly into `parts(i)` pieces.
fn split(points: &[DVec2], closed: bool, parts: impl Fn(usize) -> usize) -> Vec<DVec2> {
    let n = points.len();
    let mut out = Vec::with_capacity(n);
    let edges = if closed { n } else { n.saturating_sub(1) };
    for i in 0..n {
        out.push(points[i]);
        if i < edges {
            let (a, b) = (points[i], points[(i + 1) % n]);
            let parts = parts(i);
            for k in 1..parts {
                out.push(a.lerp(b, k as f64 / parts as f64));
            }
        }
    }
    out
}

/// A drawing with each outline replaced by `outline(points, closed, k)` (k: the outline's index in
/// [`Drawing::points`] order, strokes first).
fn map_outlines(d: &Drawing, outline: impl Fn(&[DVec2], bool, usize) -> Vec<DVec2>) -> Drawing {
    let strokes = d.strokes.len();
    Drawing {
        strokes: d
            .strokes
            .iter()
            .enumerate()
            .map(|(k, s)| Stroke {
                points: outline(&s.points, s.closed, k),
                ..s.clone()
            })
            .collect(),
        fills: d
            .fills
            .iter()
            .enumerate()
            .map(|(k, f)| Fill {
                points: outline(&f.points, true, strokes + k),
                ..f.clone()
            })
            .collect(),
    }
}

/// The same drawing with every segment longer than `step` split evenly into segments of at most `step`
/// (the closing edge of closed outlines too). The shape is unchanged; only points are added.
pub fn densify(d: &Drawing, step: f64) -> Drawing {
    map_outlines(d, |points, closed, _| {
        let n = points.len();
        split(points, closed, |i| pieces(points[i], points[(i + 1) % n], step))
    })
}

/// [`densify`] for a corresponded pair (equal point counts, as [`correspond`] gives): edge i of both is
/// split into the same number of pieces, enough for both steps, so point k of one still pairs with
/// point k of the other, and each keeps its shape.
pub fn densify_pair(a: &Drawing, b: &Drawing, step_a: f64, step_b: f64) -> (Drawing, Drawing) {
    fn outline(d: &Drawing, k: usize) -> &[DVec2] {
        match d.strokes.get(k) {
            Some(s) => &s.points,
            None => &d.fills[k - d.strokes.len()].points,
        }
    }
    let parts = |k: usize, i: usize| {
        let (pa, pb) = (outline(a, k), outline(b, k));
        let n = pa.len();
        pieces(pa[i], pa[(i + 1) % n], step_a).max(pieces(pb[i], pb[(i + 1) % n], step_b))
    };
    let dense = |d: &Drawing| map_outlines(d, |points, closed, k| split(points, closed, |i| parts(k, i)));
    (dense(a), dense(b))
}

/// The summed length of every stroke and fill outline of a drawing.
pub fn total_length(d: &Drawing) -> f64 {
    let outline = |points: &[DVec2], closed: bool| {
        let open: f64 = points.windows(2).map(|w| w[0].distance(w[1])).sum();
        let close = if closed && points.len() > 1 {
            points[points.len() - 1].distance(points[0])
        } else {
            0.0
        };
        open + close
    };
    d.strokes.iter().map(|s| outline(&s.points, s.closed)).sum::<f64>()
        + d.fills.iter().map(|f| outline(&f.points, true)).sum::<f64>()
}

/// Every point coordinate of a drawing in one list: x then y per point, in [`Drawing::points`] order.
pub fn flatten(d: &Drawing) -> Vec<f64> {
    d.points().flat_map(|p| [p.x, p.y]).collect()
}

/// Akima curves through three or more corresponding key drawings at the given frames.
pub fn smooth_run(drawings: &[&Drawing], frames: &[f64]) -> Option<SmoothRun> {
    let resampled = correspond_all(drawings).ok()?;
    let coords: Vec<Vec<f64>> = resampled.iter().map(flatten).collect();
    let curves = (0..coords[0].len())
        .map(|c| Akima::new(frames, &coords.iter().map(|k| k[c]).collect::<Vec<_>>()))
        .collect();
    Some(SmoothRun {
        curves,
        layout: resampled.into_iter().next().expect("three or more drawings"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Rgba;

    fn stroke(points: &[(f64, f64)], closed: bool) -> Stroke {
        Stroke {
            points: points.iter().map(|&(x, y)| DVec2::new(x, y)).collect(),
            closed,
            width: 2.0,
            color: Rgba::BLACK,
            span: Default::default(),
        }
    }

    #[test]
    fn resampling_keeps_both_keys_vertices() {
        let a = Drawing {
            strokes: vec![stroke(&[(0.0, 0.0), (10.0, 0.0)], false)],
            fills: vec![],
        };
        let b = Drawing {
            strokes: vec![stroke(&[(0.0, 0.0), (5.0, 5.0), (10.0, 0.0), (20.0, 0.0)], false)],
            fills: vec![],
        };
        let (ra, rb) = correspond(&a, &b).unwrap();
        assert_eq!(ra.strokes[0].points.len(), rb.strokes[0].points.len());
        for v in &b.strokes[0].points {
            assert!(rb.strokes[0].points.contains(v), "lost vertex {v}");
        }
        for v in &a.strokes[0].points {
            assert!(ra.strokes[0].points.contains(v), "lost vertex {v}");
        }
        // Every added point of `a` lies on its only segment.
        assert!(
            ra.strokes[0]
                .points
                .iter()
                .all(|p| p.y == 0.0 && (0.0..=10.0).contains(&p.x))
        );
    }

    #[test]
    fn closed_outlines_resample_around_the_closing_edge() {
        let square = stroke(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)], true);
        let tri = stroke(&[(0.0, 0.0), (10.0, 0.0), (5.0, 8.0)], true);
        let (a, b) = correspond(
            &Drawing {
                strokes: vec![square.clone()],
                fills: vec![],
            },
            &Drawing {
                strokes: vec![tri.clone()],
                fills: vec![],
            },
        )
        .unwrap();
        assert_eq!(a.strokes[0].points.len(), b.strokes[0].points.len());
        assert_eq!(a.strokes[0].points[0], square.points[0]);
        for v in &square.points {
            assert!(a.strokes[0].points.contains(v));
        }
        for v in &tri.points {
            assert!(b.strokes[0].points.contains(v));
        }
    }

    #[test]
    fn mismatches_are_reported() {
        let one = Drawing {
            strokes: vec![stroke(&[(0.0, 0.0), (1.0, 0.0)], false)],
            fills: vec![],
        };
        let two = Drawing {
            strokes: vec![one.strokes[0].clone(), one.strokes[0].clone()],
            fills: vec![],
        };
        assert_eq!(correspond(&one, &two).unwrap_err(), Mismatch::Strokes(1, 2));
        let closed = Drawing {
            strokes: vec![stroke(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)], true)],
            fills: vec![],
        };
        assert_eq!(correspond(&one, &closed).unwrap_err(), Mismatch::Closed(0));
    }

    #[test]
    fn zero_length_strokes_resample_by_index() {
        let dot = stroke(&[(3.0, 3.0), (3.0, 3.0)], false);
        let line = stroke(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)], false);
        let (a, b) = correspond(
            &Drawing {
                strokes: vec![dot],
                fills: vec![],
            },
            &Drawing {
                strokes: vec![line],
                fills: vec![],
            },
        )
        .unwrap();
        assert_eq!(a.strokes[0].points.len(), b.strokes[0].points.len());
        assert!(a.strokes[0].points.iter().all(|p| *p == DVec2::new(3.0, 3.0)));
    }

    /// Equal point counts pair by index (the example), different ones by arc length; a smooth
    /// run whose drawings all have stroke k's count keeps that count.
    #[test]
    fn equal_counts_pair_by_index_and_others_by_arc_length() {
        let one = |points: &[(f64, f64)]| Drawing {
            strokes: vec![stroke(points, false)],
            fills: vec![],
        };
        let a = one(&[(0.0, 0.0), (10.0, 0.0), (20.0, 0.0)]);
        let b = one(&[(0.0, 10.0), (2.0, 10.0), (20.0, 10.0)]);
        let (ra, rb) = correspond(&a, &b).unwrap();
        assert_eq!((&ra, &rb), (&a, &b), "paired as drawn");
        let middle: Vec<DVec2> = ra.strokes[0]
            .points
            .iter()
            .zip(&rb.strokes[0].points)
            .map(|(p, q)| p.lerp(*q, 0.5))
            .collect();
        assert_eq!(
            middle,
            [DVec2::new(0.0, 5.0), DVec2::new(6.0, 5.0), DVec2::new(20.0, 5.0)]
        );
        let c = one(&[(0.0, 10.0), (2.0, 10.0), (5.0, 10.0), (20.0, 10.0)]);
        let (ra, rc) = correspond(&a, &c).unwrap();
        assert_eq!(
            ra.strokes[0].points.len(),
            5,
            "the union of 0, ½, 1 and 0, 0.1, 0.25, 1"
        );
        assert_eq!(rc.strokes[0].points[2], DVec2::new(5.0, 10.0));
        let run = smooth_run(&[&a, &b, &a], &[0.0, 10.0, 20.0]).unwrap();
        assert_eq!(run.layout.strokes[0].points.len(), 3);
        assert_eq!(run.curves.len(), 6);
        assert_eq!(
            run.curves[2].eval(10.0),
            2.0,
            "point 1 of the middle key is its own point 1"
        );
    }

    /// Densifying a corresponded pair splits edge i of both into as many pieces, enough for either
    /// step: vertex i of one stays at the same index as vertex i of the other.
    #[test]
    fn a_pair_densifies_alike_and_keeps_its_pairing() {
        let a = Drawing {
            strokes: vec![stroke(&[(0.0, 0.0), (10.0, 0.0), (20.0, 0.0)], false)],
            fills: vec![],
        };
        let b = Drawing {
            strokes: vec![stroke(&[(0.0, 10.0), (2.0, 10.0), (20.0, 10.0)], false)],
            fills: vec![],
        };
        let (da, db) = densify_pair(&a, &b, 5.0, 6.0);
        let (pa, pb) = (&da.strokes[0].points, &db.strokes[0].points);
        assert_eq!(pa.len(), pb.len());
        // Edge 0: 2 pieces for a (10 / 5), 1 for b; edge 1: 2 for a, 3 for b (18 / 6).
        assert_eq!(pa.len(), 6);
        assert_eq!((pa[2], pb[2]), (DVec2::new(10.0, 0.0), DVec2::new(2.0, 10.0)));
        assert!(pa.windows(2).all(|w| w[0].distance(w[1]) <= 5.0 + 1e-12));
        assert!(pb.windows(2).all(|w| w[0].distance(w[1]) <= 6.0 + 1e-12));
    }

    #[test]
    fn densify_splits_long_segments_only() {
        let d = Drawing {
            strokes: vec![stroke(&[(0.0, 0.0), (10.0, 0.0), (10.0, 1.0)], false)],
            fills: vec![],
        };
        let dense = densify(&d, 2.5);
        assert_eq!(dense.strokes[0].points.len(), 6);
        assert_eq!(dense.strokes[0].points[2], DVec2::new(5.0, 0.0));
        let square = Drawing {
            strokes: vec![stroke(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)], true)],
            fills: vec![],
        };
        assert_eq!(densify(&square, 2.0).strokes[0].points.len(), 8, "the closing edge too");
    }
}
