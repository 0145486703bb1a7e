//! The paper's rubber-sheet coordinates: absolute points ↔ relative `(L, W)` over a skeleton
//! ([`RubberSheet`], implemented for [`Skeleton`]).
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
//! quad in order (piece, core edge, positive side first) on a tie — a deterministic rule. `|w|` values
//! within a relative 1e-12 of each other tie, so rounding cannot split the seam of a mirror-image pose.
//! A point on a zero-length rib (a pointed tip, a pinched node) is on the core: `W = 0` at that node.

use crate::model::{Drawing, Piece, Rel, Skeleton};
use glam::DVec2;

fn cross(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Slack on the unit ranges, so points on a quad's edges (and rounding) count as inside.
const EDGE: f64 = 1e-9;

/// Relative difference of `|w|` under which two overlapping quads tie (the overlap rule).
const TIE: f64 = 1e-12;

/// A skeleton as the paper's rubber sheet: absolute points to relative `(L, W)` and back, and the checks
/// on which skeletons can carry them. Implemented for [`Skeleton`]; `resolve` converts key drawings
/// with it once, `frame` maps relative coordinates through each frame's skeleton.
pub trait RubberSheet {
    /// The quads that cannot carry relative coordinates, as (piece, core edge, positive side, twisted):
    /// flat ones (corners nearly collinear) and twisted ones (the boundary edge crosses the bone, or the
    /// two cross edges cross each other: a bow tie).
    fn bad_quads(&self) -> Vec<(usize, usize, bool, bool)>;

    /// Absolute → relative coordinates (see the module docs for the overlap rule).
    fn to_relative(&self, p: DVec2) -> Rel;

    /// Relative → absolute coordinates on this skeleton (same shape as the one they were taken on).
    fn to_display(&self, piece: u32, l: f64, w: f64) -> DVec2;

    /// The pieces of this pose (same shape as `reference`) whose `plus` or `minus` boundary lies on the
    /// other side of the core from the reference's, as (piece, plus flipped, minus flipped): a boundary
    /// is flipped when every quad of it that is not flat in both skeletons has its boundary edge across
    /// the bone from the reference's. Such a pose mirrors the drawing across the core — `plus` and
    /// `minus` swapped, most likely.
    fn flipped_boundaries(&self, reference: &Skeleton) -> Vec<(usize, bool, bool)>;
}

impl RubberSheet for Skeleton {
    fn bad_quads(&self) -> Vec<(usize, usize, bool, bool)> {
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

    fn to_relative(&self, p: DVec2) -> Rel {
        let mut best: Option<(f64, Rel)> = None;
        for (pi, piece) in self.pieces.iter().enumerate() {
            for i in 0..piece.core.len().saturating_sub(1) {
                for (sign, b) in [(1.0, &piece.plus), (-1.0, &piece.minus)] {
                    if let Some((l, w)) = quad_coords(p, piece.core[i], piece.core[i + 1], b[i], b[i + 1]) {
                        // Equal within rounding is a tie, which the earlier quad keeps: points on the
                        // seam of two mirror-image quads must not be dealt out by their last bits.
                        if best.is_none_or(|(bw, _)| w < bw - TIE * bw) {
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

    fn to_display(&self, piece: u32, l: f64, w: f64) -> DVec2 {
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

    fn flipped_boundaries(&self, reference: &Skeleton) -> Vec<(usize, bool, bool)> {
        // The side of a quad: the boundary edge's midpoint against the bone, in units of the quad's size
        // squared, or `None` where the quad is flat (a pose may squash a boundary onto its bone).
        fn side(c0: DVec2, c1: DVec2, b0: DVec2, b1: DVec2) -> Option<f64> {
            let s = cross(c1 - c0, (b0 + b1) - (c0 + c1));
            let size = c0
                .distance_squared(c1)
                .max(c0.distance_squared(b0))
                .max(c1.distance_squared(b1));
            (s.abs() > 1e-9 * size).then_some(s.signum())
        }
        let flipped = |pose: &Piece, rest: &Piece, plus: bool| {
            let (bp, br) = if plus {
                (&pose.plus, &rest.plus)
            } else {
                (&pose.minus, &rest.minus)
            };
            let mut seen = false;
            for i in 0..pose.core.len().saturating_sub(1) {
                let now = side(pose.core[i], pose.core[i + 1], bp[i], bp[i + 1]);
                let then = side(rest.core[i], rest.core[i + 1], br[i], br[i + 1]);
                if let (Some(now), Some(then)) = (now, then) {
                    if now == then {
                        return false;
                    }
                    seen = true;
                }
            }
            seen
        };
        self.pieces
            .iter()
            .zip(&reference.pieces)
            .enumerate()
            .filter_map(|(i, (pose, rest))| {
                let (plus, minus) = (flipped(pose, rest, true), flipped(pose, rest, false));
                (plus || minus).then_some((i, plus, minus))
            })
            .collect()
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
        if len2 <= EDGE * EDGE * scale {
            // A zero-length rib: a pointed tip (the boundary meets the core at a node) or a pinched
            // node. Its only point is the node itself, on the core: W = 0, so it follows the node.
            if (p - p5).length_squared() <= EDGE * EDGE * scale && best.is_none_or(|(_, bw)| bw > 0.0) {
                best = Some((l, 0.0));
            }
            continue;
        }
        let w = (p - p5).dot(across) / len2;
        if (-EDGE..=1.0 + EDGE).contains(&w) && best.is_none_or(|(_, bw)| w < bw) {
            best = Some((l, w.clamp(0.0, 1.0)));
        }
    }
    best
}

/// Relative coordinates of every point of a drawing (in [`Drawing::points`] order) on a skeleton.
pub fn relative(d: &Drawing, skeleton: &Skeleton) -> Vec<Rel> {
    d.points().map(|p| skeleton.to_relative(*p)).collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    /// A straight limb of three bones, pointing up, 40 wide each side.
    pub(crate) fn limb() -> Skeleton {
        let ys = [300.0, 200.0, 100.0, 0.0];
        Skeleton {
            pieces: vec![Piece {
                core: ys.iter().map(|&y| v(100.0, y)).collect(),
                plus: ys.iter().map(|&y| v(60.0, y)).collect(),
                minus: ys.iter().map(|&y| v(140.0, y)).collect(),
                attach: None,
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
                    attach: p.attach,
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
                attach: None,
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

    /// A pointed tip: both boundaries meet the core at node 1, so the rib there has zero length. A point
    /// on that node is on the core (W = 0) and follows the node; so does one on a pinched first node.
    #[test]
    fn a_point_on_a_pointed_tip_follows_the_node() {
        let tip = Skeleton {
            pieces: vec![Piece {
                core: vec![v(100.0, 100.0), v(150.0, 100.0)],
                plus: vec![v(100.0, 80.0), v(150.0, 100.0)],
                minus: vec![v(100.0, 120.0), v(150.0, 100.0)],
                attach: None,
            }],
        };
        assert!(tip.bad_quads().is_empty(), "a triangle is a good quad");
        assert_eq!(
            tip.to_relative(v(150.0, 100.0)),
            Rel::Inside {
                piece: 0,
                l: 1.0,
                w: 0.0
            }
        );
        let moved = tip.transformed(&glam::DAffine2::from_angle_translation(0.4, v(7.0, -3.0)));
        let c1 = moved.pieces[0].core[1];
        assert!((map(&moved, tip.to_relative(v(150.0, 100.0)), v(150.0, 100.0)) - c1).length() < 1e-9);

        let pinched = Skeleton {
            pieces: vec![Piece {
                core: vec![v(100.0, 100.0), v(150.0, 100.0)],
                plus: vec![v(100.0, 100.0), v(150.0, 80.0)],
                minus: vec![v(100.0, 100.0), v(150.0, 120.0)],
                attach: None,
            }],
        };
        assert_eq!(
            pinched.to_relative(v(100.0, 100.0)),
            Rel::Inside {
                piece: 0,
                l: 0.0,
                w: 0.0
            }
        );
        let moved = pinched.transformed(&glam::DAffine2::from_angle_translation(-1.1, v(-20.0, 5.0)));
        let c0 = moved.pieces[0].core[0];
        assert!((map(&moved, pinched.to_relative(v(100.0, 100.0)), v(100.0, 100.0)) - c0).length() < 1e-9);
    }

    /// A hairpin whose two arms are mirror images across y = 0: the inner quads of bones 0 and 2
    /// overlap, and every point on the mirror line is equally near both cores. Rounding must not
    /// decide: the first quad in order takes them all, so neighbours on the seam stay neighbours.
    #[test]
    fn seam_points_of_a_mirrored_hairpin_go_to_the_first_quad() {
        let hairpin = Skeleton {
            pieces: vec![Piece {
                core: vec![v(0.0, -20.0), v(100.0, -10.0), v(100.0, 10.0), v(0.0, 20.0)],
                plus: vec![v(0.0, 10.0), v(80.0, -5.0), v(80.0, 5.0), v(0.0, -10.0)],
                minus: vec![v(0.0, -40.0), v(120.0, -20.0), v(120.0, 20.0), v(0.0, 40.0)],
                attach: None,
            }],
        };
        assert!(hairpin.bad_quads().is_empty());
        let piece = &hairpin.pieces[0];
        for k in 1..500 {
            let p = v(f64::from(k) * 0.1, 0.0);
            let arm = |i: usize| quad_coords(p, piece.core[i], piece.core[i + 1], piece.plus[i], piece.plus[i + 1]);
            let (Some((_, w0)), Some((_, w2))) = (arm(0), arm(2)) else {
                panic!("{p} is in both arms")
            };
            assert!((w0 - w2).abs() <= 1e-12 * w0.max(w2), "{p}: a tie in exact arithmetic");
            let Rel::Inside { l, .. } = hairpin.to_relative(p) else {
                panic!("{p} is inside")
            };
            assert!(l <= 1.0, "{p} went to a later quad: l = {l}");
        }
    }

    #[test]
    fn flat_and_twisted_quads_are_found() {
        let sk = Skeleton {
            pieces: vec![Piece {
                core: vec![v(0.0, 0.0), v(10.0, 0.0)],
                plus: vec![v(20.0, 0.0), v(30.0, 0.0)],
                minus: vec![v(0.0, -5.0), v(10.0, -5.0)],
                attach: None,
            }],
        };
        assert_eq!(sk.bad_quads(), vec![(0, 0, true, false)]);
        let twisted = Skeleton {
            pieces: vec![Piece {
                core: vec![v(10.0, 100.0), v(110.0, 100.0)],
                plus: vec![v(10.0, 80.0), v(110.0, 130.0)],
                minus: vec![v(10.0, 120.0), v(110.0, 120.0)],
                attach: None,
            }],
        };
        assert_eq!(twisted.bad_quads(), vec![(0, 0, true, true)]);
        assert!(limb().bad_quads().is_empty());
    }
}
