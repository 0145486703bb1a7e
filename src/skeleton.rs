//! Skeleton control: the paper's rubber-sheet coordinates. Absolute points ↔ relative `(L, W)` over a
//! skeleton, and control sequences → the skeleton of each frame.
//!
//! A skeleton is one or more pieces; a piece is a core polyline `C0..Cn` (the L axis, W = 0) with a
//! positive boundary `B+0..B+n` (W = +1) and a negative one `B-0..B-n` (W = −1). Each core edge and its
//! boundary edge on one side make a quad. In a quad (the paper's Figure 5(b)) with `P1 = Ci`,
//! `P2 = Ci+1`, `P3 = Bi`, `P4 = Bi+1`:
//!
//! ```text
//! P5 = P1 + l·(P2 − P1),   P6 = P3 + l·(P4 − P3),   P = P5 + w·(P6 − P5)
//! ```
//!
//! Eliminating `w` (P − P5 is parallel to P6 − P5) with `q = P − P1`, `b = P2 − P1`, `c = P3 − P1`,
//! `d = (P4 − P3) − (P2 − P1)` and `×` the 2-D cross product gives the quadratic
//!
//! ```text
//! (b × d)·l² + (b × c − q × d)·l − q × c = 0
//! ```
//!
//! (the printed paper's linear coefficient has a sign error; `tests::round_trips_*` prove this one).
//! When the core and boundary edges are parallel `b × d = 0` and the equation is linear. The roots use
//! the cancellation-free form `t = −(B + sign(B)·√Δ)/2`, `l ∈ {t/A, C/t}`; the root in `[0, 1]` is kept.
//! `w` is the projection of `P − P5` on `P6 − P5` over its squared length: stable where the paper's
//! x-ratio is 0/0 (a vertical P5P6, the most common case).
//!
//! `L` counts quads along a piece's core: `L = i + l` in quad `i`, so relative coordinates are continuous
//! across the edges between quads and can be in-betweened like absolute ones. Points in no quad are
//! outside the skeleton and stay where they are. Where quads overlap (the inner side of a bent
//! skeleton) a point belongs to the quad where it is nearest the core (smallest `|w|`), the first such
//! quad in order (piece, core edge, positive side first) on a tie — a deterministic rule.

use crate::taper::{Akima, Taper};
use glam::DVec2;
use std::sync::Arc;

/// One unbroken piece of a skeleton: core and boundaries with equal node counts (at least 2).
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    pub core: Vec<DVec2>,
    pub plus: Vec<DVec2>,
    pub minus: Vec<DVec2>,
}

/// A skeleton: its pieces. Poses of one skeleton share its structure (pieces and node counts).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Skeleton {
    pub pieces: Vec<Piece>,
}

/// Where a point lies on a skeleton.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rel {
    /// In piece `piece` at `l` (quad index + fraction along it) and `w` (−1..1 across it).
    Inside { piece: u32, l: f64, w: f64 },
    /// In no quad: the point keeps its absolute position.
    Outside,
}

fn cross(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Slack on the unit ranges, so points on a quad's edges (and rounding) count as inside.
const EDGE: f64 = 1e-9;

impl Skeleton {
    /// The structure: node count of each piece.
    pub fn shape(&self) -> Vec<usize> {
        self.pieces.iter().map(|p| p.core.len()).collect()
    }

    /// Node-wise `self + (other − self)·s` (same shape).
    pub fn lerp(&self, other: &Skeleton, s: f64) -> Skeleton {
        let mix = |a: &[DVec2], b: &[DVec2]| a.iter().zip(b).map(|(p, q)| p.lerp(*q, s)).collect();
        Skeleton {
            pieces: self
                .pieces
                .iter()
                .zip(&other.pieces)
                .map(|(a, b)| Piece {
                    core: mix(&a.core, &b.core),
                    plus: mix(&a.plus, &b.plus),
                    minus: mix(&a.minus, &b.minus),
                })
                .collect(),
        }
    }

    /// Every node coordinate in one list (piece by piece: core, plus, minus; x then y).
    pub fn flatten(&self) -> Vec<f64> {
        self.pieces
            .iter()
            .flat_map(|p| p.core.iter().chain(&p.plus).chain(&p.minus))
            .flat_map(|v| [v.x, v.y])
            .collect()
    }

    /// The same shape with node coordinates taken from a flat list (the inverse of [`Skeleton::flatten`]).
    pub fn with_coords(&self, coords: &[f64]) -> Skeleton {
        let mut it = coords.chunks_exact(2).map(|c| DVec2::new(c[0], c[1]));
        let mut take = |n: usize| (0..n).map(|_| it.next().unwrap_or(DVec2::ZERO)).collect::<Vec<_>>();
        Skeleton {
            pieces: self
                .pieces
                .iter()
                .map(|p| {
                    let n = p.core.len();
                    Piece {
                        core: take(n),
                        plus: take(n),
                        minus: take(n),
                    }
                })
                .collect(),
        }
    }

    /// Every node moved by an affine transform.
    pub fn transformed(&self, t: &glam::DAffine2) -> Skeleton {
        let map = |pts: &[DVec2]| pts.iter().map(|p| t.transform_point2(*p)).collect();
        Skeleton {
            pieces: self
                .pieces
                .iter()
                .map(|p| Piece {
                    core: map(&p.core),
                    plus: map(&p.plus),
                    minus: map(&p.minus),
                })
                .collect(),
        }
    }

    /// The length of the shortest core edge (bone).
    pub fn shortest_bone(&self) -> f64 {
        self.pieces
            .iter()
            .flat_map(|p| p.core.windows(2).map(|w| w[0].distance(w[1])))
            .fold(f64::INFINITY, f64::min)
    }

    /// The quads that cannot carry relative coordinates, as (piece, core edge, positive side, twisted):
    /// flat ones (corners nearly collinear) and twisted ones (the boundary edge crosses the bone, or the
    /// two cross edges cross each other: a bow tie).
    pub fn bad_quads(&self) -> Vec<(usize, usize, bool, bool)> {
        let mut out = Vec::new();
        for (pi, p) in self.pieces.iter().enumerate() {
            for i in 0..p.core.len().saturating_sub(1) {
                for (side, b) in [(true, &p.plus), (false, &p.minus)] {
                    let (c0, c1, b0, b1) = (p.core[i], p.core[i + 1], b[i], b[i + 1]);
                    // Both triangles of the quad flat: the corners are collinear.
                    let flat = (cross(c1 - c0, b1 - c0).abs() + cross(b1 - c0, b0 - c0).abs())
                        + (cross(c1 - c0, b0 - c0).abs() + cross(b1 - c1, b0 - c1).abs());
                    let scale = [
                        c0.distance_squared(c1),
                        c1.distance_squared(b1),
                        b1.distance_squared(b0),
                        b0.distance_squared(c0),
                    ]
                    .into_iter()
                    .fold(0.0, f64::max);
                    let bone = c0.distance_squared(c1);
                    if flat <= 1e-9 * scale.max(1e-300) || bone <= 1e-12 * scale.max(1e-300) {
                        out.push((pi, i, side, false));
                    } else if crosses(c0, c1, b0, b1) || crosses(c0, b0, c1, b1) {
                        out.push((pi, i, side, true));
                    }
                }
            }
        }
        out
    }

    /// Absolute → relative coordinates (see the module docs for the overlap rule).
    pub fn to_relative(&self, p: DVec2) -> Rel {
        let mut best: Option<(f64, Rel)> = None;
        for (pi, piece) in self.pieces.iter().enumerate() {
            for i in 0..piece.core.len().saturating_sub(1) {
                for (sign, b) in [(1.0, &piece.plus), (-1.0, &piece.minus)] {
                    if let Some((l, w)) = quad_coords(p, piece.core[i], piece.core[i + 1], b[i], b[i + 1]) {
                        if best.is_none_or(|(bw, _)| w < bw) {
                            best = Some((
                                w,
                                Rel::Inside {
                                    piece: pi as u32,
                                    l: i as f64 + l,
                                    w: sign * w,
                                },
                            ));
                        }
                    }
                }
            }
        }
        best.map_or(Rel::Outside, |(_, r)| r)
    }

    /// Relative → absolute coordinates on this skeleton (same shape as the one they were taken on).
    pub fn to_display(&self, piece: u32, l: f64, w: f64) -> DVec2 {
        let Some(p) = self.pieces.get(piece as usize) else {
            return DVec2::ZERO;
        };
        let quads = p.core.len().saturating_sub(1);
        if quads == 0 {
            return p.core.first().copied().unwrap_or(DVec2::ZERO);
        }
        let i = (l.floor().max(0.0) as usize).min(quads - 1);
        let f = l - i as f64;
        let b = if w >= 0.0 { &p.plus } else { &p.minus };
        let p5 = p.core[i].lerp(p.core[i + 1], f);
        let p6 = b[i].lerp(b[i + 1], f);
        p5.lerp(p6, w.abs())
    }
}

/// Whether segments `a0 a1` and `b0 b1` cross at a point inside both (touching ends do not count).
fn crosses(a0: DVec2, a1: DVec2, b0: DVec2, b1: DVec2) -> bool {
    let d1 = cross(a1 - a0, b0 - a0);
    let d2 = cross(a1 - a0, b1 - a0);
    let d3 = cross(b1 - b0, a0 - b0);
    let d4 = cross(b1 - b0, a1 - b0);
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// `(l, w)` of `p` in the quad `p1 p2` (core edge) / `p3 p4` (boundary edge), if it lies inside.
fn quad_coords(p: DVec2, p1: DVec2, p2: DVec2, p3: DVec2, p4: DVec2) -> Option<(f64, f64)> {
    let q = p - p1;
    let b = p2 - p1;
    let c = p3 - p1;
    let d = (p4 - p3) - (p2 - p1);
    let qa = cross(b, d);
    let qb = cross(b, c) - cross(q, d);
    let qc = -cross(q, c);
    let scale = b.length_squared().max(c.length_squared()).max(1e-300);
    let mut roots = [f64::NAN; 2];
    if qa.abs() <= 1e-12 * scale {
        // Parallel core and boundary edges: the equation is linear.
        if qb.abs() > 1e-300 {
            roots[0] = -qc / qb;
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            return None;
        }
        let t = -0.5 * (qb + qb.signum() * disc.sqrt());
        roots[0] = t / qa;
        if t != 0.0 {
            roots[1] = qc / t;
        }
    }
    let mut best: Option<(f64, f64)> = None;
    for l in roots {
        if !(l.is_finite() && (-EDGE..=1.0 + EDGE).contains(&l)) {
            continue;
        }
        let l = l.clamp(0.0, 1.0);
        let p5 = p1 + b * l;
        let p6 = p3 + (p4 - p3) * l;
        let across = p6 - p5;
        let len2 = across.length_squared();
        if len2 <= 1e-300 {
            continue;
        }
        let w = (p - p5).dot(across) / len2;
        if (-EDGE..=1.0 + EDGE).contains(&w) && best.is_none_or(|(_, bw)| w < bw) {
            best = Some((l, w.clamp(0.0, 1.0)));
        }
    }
    best
}

/// A skeleton pose at a control frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlKey {
    pub frame: u32,
    pub pose: Arc<Skeleton>,
    /// The law from this control frame to the next.
    pub taper: Taper,
}

/// A control sequence: skeleton poses at control frames, checked to share one shape.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Control {
    pub name: String,
    pub keys: Vec<ControlKey>,
    /// Per interval: Akima curves of every node coordinate through its run of three or more `smooth`
    /// control frames, if it is in one.
    pub smooth: Vec<Option<Arc<Vec<Akima>>>>,
    /// Camera moves applied to the skeleton (the paper's proposed extension): the poses are moved,
    /// so every image bound to the sequence follows without its drawings being touched.
    pub camera: Option<ControlCamera>,
}

/// A camera on a control sequence: its keys, and the pivot its zoom and rotation turn about.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ControlCamera {
    pub camera: crate::sheet::Camera,
    pub pivot: DVec2,
}

impl Control {
    /// Builds the smooth runs (see [`crate::taper::smooth_runs`]).
    pub fn new(name: String, keys: Vec<ControlKey>) -> Control {
        let tapers: Vec<Taper> = keys.iter().skip(1).zip(&keys).map(|(_, a)| a.taper).collect();
        let mut smooth = vec![None; tapers.len()];
        for (i, j) in crate::taper::smooth_runs(&tapers) {
            let run = &keys[i..=j];
            let x: Vec<f64> = run.iter().map(|k| f64::from(k.frame)).collect();
            let coords: Vec<Vec<f64>> = run.iter().map(|k| k.pose.flatten()).collect();
            let curves: Vec<Akima> = (0..coords[0].len())
                .map(|c| Akima::new(&x, &coords.iter().map(|k| k[c]).collect::<Vec<_>>()))
                .collect();
            let curves = Arc::new(curves);
            for slot in &mut smooth[i..j] {
                *slot = Some(curves.clone());
            }
        }
        Control {
            name,
            keys,
            smooth,
            camera: None,
        }
    }

    /// The skeleton at a frame: the first pose before the first control frame, the last after the
    /// last; moved by the sequence's camera, if it has one.
    pub fn pose_at(&self, frame: f64) -> Skeleton {
        let pose = self.interpolated(frame);
        let Some(cam) = &self.camera else { return pose };
        pose.transformed(&crate::camera::view_at(&cam.camera, frame).transform_about(cam.pivot))
    }

    fn interpolated(&self, frame: f64) -> Skeleton {
        let (first, last) = (&self.keys[0], &self.keys[self.keys.len() - 1]);
        if frame <= f64::from(first.frame) {
            return (*first.pose).clone();
        }
        if frame >= f64::from(last.frame) {
            return (*last.pose).clone();
        }
        let i = self.keys.partition_point(|k| f64::from(k.frame) <= frame) - 1;
        let (a, b) = (&self.keys[i], &self.keys[i + 1]);
        if let Some(Some(curves)) = self.smooth.get(i) {
            let coords: Vec<f64> = curves.iter().map(|c| c.eval(frame)).collect();
            return a.pose.with_coords(&coords);
        }
        let u = (frame - f64::from(a.frame)) / f64::from(b.frame - a.frame);
        a.pose.lerp(&b.pose, a.taper.weight(u))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    /// A straight limb of three bones, pointing up, 40 wide each side.
    fn limb() -> Skeleton {
        let ys = [300.0, 200.0, 100.0, 0.0];
        Skeleton {
            pieces: vec![Piece {
                core: ys.iter().map(|&y| v(100.0, y)).collect(),
                plus: ys.iter().map(|&y| v(60.0, y)).collect(),
                minus: ys.iter().map(|&y| v(140.0, y)).collect(),
            }],
        }
    }

    fn map(sk: &Skeleton, r: Rel, p: DVec2) -> DVec2 {
        match r {
            Rel::Inside { piece, l, w } => sk.to_display(piece, l, w),
            Rel::Outside => p,
        }
    }

    fn round_trip(p1: DVec2, p2: DVec2, p3: DVec2, p4: DVec2) {
        for i in 0..=10 {
            for j in 0..=10 {
                let (l, w) = (i as f64 / 10.0, j as f64 / 10.0);
                let p5 = p1.lerp(p2, l);
                let p6 = p3.lerp(p4, l);
                let p = p5.lerp(p6, w);
                let (gl, gw) = quad_coords(p, p1, p2, p3, p4).unwrap_or_else(|| panic!("({l}, {w}) is inside"));
                let back = p1.lerp(p2, gl).lerp(p3.lerp(p4, gl), gw);
                assert!((back - p).length() < 1e-9, "({l}, {w}): {back} vs {p}");
                // Where the relative coordinates are unique, they come back exactly.
                if w > 0.0 {
                    assert!(
                        (gl - l).abs() < 1e-9 && (gw - w).abs() < 1e-9,
                        "({l}, {w}) -> ({gl}, {gw})"
                    );
                }
            }
        }
    }

    #[test]
    fn round_trips_on_convex_trapezoid_thin_and_skewed_quads() {
        // Convex general quad.
        round_trip(v(0.0, 0.0), v(10.0, 1.0), v(-1.0, 8.0), v(12.0, 11.0));
        // Trapezoid with parallel core and boundary edges (the l² coefficient vanishes).
        round_trip(v(0.0, 0.0), v(10.0, 0.0), v(2.0, 5.0), v(7.0, 5.0));
        // A rectangle: vertical P5P6 everywhere (the paper's 0/0 case).
        round_trip(v(0.0, 0.0), v(0.0, 10.0), v(4.0, 0.0), v(4.0, 10.0));
        // Thin: 1000:1.
        round_trip(v(0.0, 0.0), v(1000.0, 0.0), v(0.0, 1.0), v(1000.0, 1.3));
        // Skewed parallelogram.
        round_trip(v(0.0, 0.0), v(10.0, 0.0), v(30.0, 5.0), v(40.0, 5.0));
    }

    /// The paper's variables: with its printed linear coefficient `CF − DE − AH − BG` the true `l` is not
    /// a root; with `CF + DE − AH − BG` it is (and that equation is ours times −1).
    #[test]
    fn the_printed_linear_coefficient_has_a_sign_error() {
        let (p1, p2, p3, p4) = (v(0.0, 0.0), v(10.0, 2.0), v(-1.0, 9.0), v(12.0, 11.0));
        let (l, w) = (0.3, 0.6);
        let p = p1.lerp(p2, l).lerp(p3.lerp(p4, l), w);
        let (a, e, b, f) = (p.x - p1.x, p.x - p3.x, p2.x - p1.x, p4.x - p3.x);
        let (c, g, d, h) = (p.y - p1.y, p.y - p3.y, p2.y - p1.y, p4.y - p3.y);
        let quadratic = |linear: f64| (b * h - d * f) * l * l + linear * l + (a * g - c * e);
        assert!(
            quadratic(c * f + d * e - a * h - b * g).abs() < 1e-9,
            "corrected coefficient"
        );
        assert!(
            quadratic(c * f - d * e - a * h - b * g).abs() > 1.0,
            "printed coefficient"
        );
    }

    #[test]
    fn the_quadratic_solves_the_papers_definition() {
        // P = (0.75, 0.5) in the unit square is l = 0.75, w = 0.5.
        let (l, w) = quad_coords(v(0.75, 0.5), v(0.0, 0.0), v(1.0, 0.0), v(0.0, 1.0), v(1.0, 1.0)).unwrap();
        assert!((l - 0.75).abs() < 1e-12 && (w - 0.5).abs() < 1e-12);
        // A point off the quad is not inside.
        assert!(quad_coords(v(2.0, 0.5), v(0.0, 0.0), v(1.0, 0.0), v(0.0, 1.0), v(1.0, 1.0)).is_none());
    }

    #[test]
    fn the_identity_pose_leaves_every_point_in_place() {
        let sk = limb();
        for x in (40..=160).step_by(7) {
            for y in (-20..=320).step_by(11) {
                let p = v(f64::from(x), f64::from(y));
                let r = sk.to_relative(p);
                assert!((map(&sk, r, p) - p).length() < 1e-9, "{p}");
            }
        }
    }

    #[test]
    fn points_outside_are_untouched_and_inside_ones_follow() {
        let rest = limb();
        let r = rest.to_relative(v(200.0, 150.0));
        assert_eq!(r, Rel::Outside);
        let Rel::Inside { l, w, .. } = rest.to_relative(v(120.0, 250.0)) else {
            panic!("inside")
        };
        assert!(
            (l - 0.5).abs() < 1e-12 && (w + 0.5).abs() < 1e-12,
            "minus side is negative w: {l} {w}"
        );
    }

    #[test]
    fn a_common_translation_changes_nothing_and_a_rigid_rotation_rotates() {
        let rest = limb();
        let moved = |sk: &Skeleton, f: &dyn Fn(DVec2) -> DVec2| Skeleton {
            pieces: sk
                .pieces
                .iter()
                .map(|p| Piece {
                    core: p.core.iter().map(|&q| f(q)).collect(),
                    plus: p.plus.iter().map(|&q| f(q)).collect(),
                    minus: p.minus.iter().map(|&q| f(q)).collect(),
                })
                .collect(),
        };
        let shift = |q: DVec2| q + v(37.0, -12.5);
        let (rest2, pose2) = (moved(&rest, &shift), moved(&rest, &shift));
        let turn = |q: DVec2| {
            let (s, c) = 0.7f64.sin_cos();
            let d = q - v(100.0, 300.0);
            v(100.0, 300.0) + v(c * d.x - s * d.y, s * d.x + c * d.y)
        };
        let turned = moved(&rest, &turn);
        for p in [v(70.0, 280.0), v(130.0, 150.0), v(99.0, 10.0), v(61.0, 201.0)] {
            let r = rest2.to_relative(shift(p));
            assert!(
                (map(&pose2, r, shift(p)) - shift(p)).length() < 1e-9,
                "translation: {p}"
            );
            let r = rest.to_relative(p);
            assert!((map(&turned, r, p) - turn(p)).length() < 1e-9, "rotation: {p}");
        }
    }

    #[test]
    fn overlapping_quads_take_the_one_nearest_the_core() {
        // Bent at node 1 by 90°: the plus sides of both bones overlap around the bend.
        let sk = Skeleton {
            pieces: vec![Piece {
                core: vec![v(0.0, 0.0), v(100.0, 0.0), v(100.0, 100.0)],
                plus: vec![v(0.0, 50.0), v(50.0, 50.0), v(50.0, 100.0)],
                minus: vec![v(0.0, -50.0), v(150.0, -50.0), v(150.0, 100.0)],
            }],
        };
        let p = v(90.0, 30.0);
        let Rel::Inside { l, w, .. } = sk.to_relative(p) else {
            panic!("inside")
        };
        // Nearer the second bone's core (x = 100) than the first's (y = 0).
        assert!(l >= 1.0, "second bone: l = {l}");
        assert!((sk.to_display(0, l, w) - p).length() < 1e-9);
        assert!(sk.bad_quads().is_empty());
    }

    #[test]
    fn flat_and_twisted_quads_are_found() {
        let sk = Skeleton {
            pieces: vec![Piece {
                core: vec![v(0.0, 0.0), v(10.0, 0.0)],
                plus: vec![v(20.0, 0.0), v(30.0, 0.0)],
                minus: vec![v(0.0, -5.0), v(10.0, -5.0)],
            }],
        };
        assert_eq!(sk.bad_quads(), vec![(0, 0, true, false)]);
        let twisted = Skeleton {
            pieces: vec![Piece {
                core: vec![v(10.0, 100.0), v(110.0, 100.0)],
                plus: vec![v(10.0, 80.0), v(110.0, 130.0)],
                minus: vec![v(10.0, 120.0), v(110.0, 120.0)],
            }],
        };
        assert_eq!(twisted.bad_quads(), vec![(0, 0, true, true)]);
        assert!(limb().bad_quads().is_empty());
    }

    #[test]
    fn control_sequences_interpolate_linear_tapered_and_smooth() {
        let a = limb();
        let b = a
            .lerp(&a, 0.0)
            .with_coords(&a.flatten().iter().map(|c| c + 10.0).collect::<Vec<_>>());
        let key = |frame, pose: &Skeleton, taper| ControlKey {
            frame,
            pose: Arc::new(pose.clone()),
            taper,
        };
        let lin = Control::new("c".into(), vec![key(0, &a, Taper::EaseIn), key(10, &b, Taper::Linear)]);
        let mid = lin.pose_at(5.0);
        assert!((mid.pieces[0].core[0] - (a.pieces[0].core[0] + DVec2::splat(2.5))).length() < 1e-12);
        assert_eq!(lin.pose_at(-1.0), a);
        assert_eq!(lin.pose_at(11.0), b);
        let c = a.with_coords(&a.flatten().iter().map(|c| c - 30.0).collect::<Vec<_>>());
        let smooth = Control::new(
            "s".into(),
            vec![
                key(0, &a, Taper::Smooth),
                key(10, &b, Taper::Smooth),
                key(20, &c, Taper::Linear),
            ],
        );
        assert!(smooth.smooth[0].is_some() && smooth.smooth[1].is_some());
        assert!((smooth.pose_at(10.0).pieces[0].core[2] - b.pieces[0].core[2]).length() < 1e-12);
    }
}
