//! Whether the flattened shapes of an imported drawing overlap, for the artwork's warnings: a subpath
//! that cuts a hole in another (`artwork.rs` fills each on its own), and a later shape's paint over an
//! earlier shape's ink (a drawing puts every fill under every stroke), and how deep that ink runs. Boxes first, so that shapes far
//! apart cost a comparison of four numbers; then winding numbers and crossing segments.

use glam::DVec2;

/// An axis-aligned box around some points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    min: DVec2,
    max: DVec2,
}

impl Bounds {
    pub fn of(points: &[DVec2]) -> Bounds {
        let start = Bounds {
            min: DVec2::splat(f64::INFINITY),
            max: DVec2::splat(f64::NEG_INFINITY),
        };
        points.iter().fold(start, |b, p| Bounds {
            min: b.min.min(*p),
            max: b.max.max(*p),
        })
    }

    pub fn meets(&self, other: &Bounds) -> bool {
        self.min.x <= other.max.x && other.min.x <= self.max.x && self.min.y <= other.max.y && other.min.y <= self.max.y
    }
}

/// The polygon's winding number around `p` (0: outside under the non-zero rule).
pub fn winding(polygon: &[DVec2], p: DVec2) -> i32 {
    let mut w = 0;
    for (i, a) in polygon.iter().enumerate() {
        let b = polygon[(i + 1) % polygon.len()];
        let side = (b - *a).perp_dot(p - *a);
        if a.y <= p.y {
            if b.y > p.y && side > 0.0 {
                w += 1;
            }
        } else if b.y <= p.y && side < 0.0 {
            w -= 1;
        }
    }
    w
}

/// Twice the polygon's signed area: its sign is its direction.
pub fn signed_area(polygon: &[DVec2]) -> f64 {
    (0..polygon.len())
        .map(|i| polygon[i].perp_dot(polygon[(i + 1) % polygon.len()]))
        .sum()
}

/// Whether segments `ab` and `cd` cross, each passing strictly from one side of the other to the
/// other side (touching ends and collinear runs are not crossings).
fn cross(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let side = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    let (c1, c2) = (side(a, b, c), side(a, b, d));
    let (c3, c4) = (side(c, d, a), side(c, d, b));
    c1 * c2 < 0.0 && c3 * c4 < 0.0
}

/// The segments of a polyline, with the closing one when it is closed.
fn segments(points: &[DVec2], closed: bool) -> impl Iterator<Item = (DVec2, DVec2)> + '_ {
    let n = points.len();
    let count = if closed && n > 2 { n } else { n.saturating_sub(1) };
    (0..count).map(move |i| (points[i], points[(i + 1) % n]))
}

/// Whether a polyline passes through the inside of a polygon (non-zero): one of its points is inside,
/// or one of its segments crosses an edge of the polygon.
pub fn enters(line: &[DVec2], closed: bool, polygon: &[DVec2]) -> bool {
    if polygon.len() < 3 || line.is_empty() {
        return false;
    }
    if line.iter().any(|p| winding(polygon, *p) != 0) {
        return true;
    }
    let area = Bounds::of(polygon);
    segments(line, closed)
        .filter(|(a, b)| area.meets(&Bounds::of(&[*a, *b])))
        .any(|(a, b)| segments(polygon, true).any(|(c, d)| cross(a, b, c, d)))
}

/// The distance from `p` to the segment `ab`.
fn distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).length()
}

/// Where segment `ab` meets segment `cd`, as a fraction of `ab`, touching ends included (a line through
/// a polygon's vertex is cut there); `None` when they do not meet or run side by side.
fn crossing(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> Option<f64> {
    let side = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    let across = (b - a).perp_dot(d - c);
    let meets = side(a, b, c) * side(a, b, d) <= 0.0 && side(c, d, a) * side(c, d, b) <= 0.0;
    (meets && across != 0.0).then(|| (c - a).perp_dot(d - c) / across)
}

/// How deep a polyline runs inside a polygon (non-zero): the largest distance to the polygon's edges
/// from the line's points inside it and from the middles of its pieces between crossings; 0 when it
/// stays outside.
pub fn depth(line: &[DVec2], closed: bool, polygon: &[DVec2]) -> f64 {
    if polygon.len() < 3 {
        return 0.0;
    }
    let area = Bounds::of(polygon);
    let depth_at = |p: DVec2| {
        if !area.meets(&Bounds::of(&[p])) || winding(polygon, p) == 0 {
            return 0.0;
        }
        segments(polygon, true)
            .map(|(a, b)| distance(p, a, b))
            .fold(f64::INFINITY, f64::min)
    };
    let mut greatest = line.iter().map(|p| depth_at(*p)).fold(0.0, f64::max);
    for (a, b) in segments(line, closed).filter(|(a, b)| area.meets(&Bounds::of(&[*a, *b]))) {
        let mut at: Vec<f64> = segments(polygon, true)
            .filter_map(|(c, d)| crossing(a, b, c, d))
            .collect();
        if at.is_empty() {
            continue;
        }
        at.extend([0.0, 1.0]);
        at.sort_by(f64::total_cmp);
        for piece in at.windows(2) {
            greatest = greatest.max(depth_at(a.lerp(b, (piece[0] + piece[1]) / 2.0)));
        }
    }
    greatest
}

/// Whether filling two subpaths of one path together cuts a hole that filling each on its own does
/// not: they overlap, and the overlap is outside the fill (even-odd: always; non-zero: when they run
/// in opposite directions, so that their windings cancel).
pub fn cuts_hole(a: &[DVec2], b: &[DVec2], even_odd: bool) -> bool {
    if !Bounds::of(a).meets(&Bounds::of(b)) || !(enters(a, true, b) || enters(b, true, a)) {
        return false;
    }
    even_odd || signed_area(a) * signed_area(b) < 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y: f64, side: f64) -> Vec<DVec2> {
        vec![
            DVec2::new(x, y),
            DVec2::new(x + side, y),
            DVec2::new(x + side, y + side),
            DVec2::new(x, y + side),
        ]
    }

    #[test]
    fn two_ears_cut_no_hole_and_a_reversed_inner_square_does() {
        let (left, right) = (square(0.0, 0.0, 10.0), square(20.0, 0.0, 10.0));
        assert!(!cuts_hole(&left, &right, true));
        let outer = square(0.0, 0.0, 10.0);
        let mut inner = square(3.0, 3.0, 4.0);
        assert!(
            !cuts_hole(&outer, &inner, false),
            "same direction: filled under non-zero"
        );
        assert!(cuts_hole(&outer, &inner, true));
        inner.reverse();
        assert!(cuts_hole(&outer, &inner, false));
        assert!(cuts_hole(&inner, &outer, false), "either order");
    }

    #[test]
    fn a_line_enters_a_polygon_through_a_point_or_across_it() {
        let box_ = square(0.0, 0.0, 10.0);
        let across = [DVec2::new(-5.0, 5.0), DVec2::new(15.0, 5.0)];
        assert!(enters(&across, false, &box_), "no point inside, but it crosses");
        let into = [DVec2::new(-5.0, 5.0), DVec2::new(5.0, 5.0)];
        assert!(enters(&into, false, &box_));
        let beside = [DVec2::new(-5.0, 0.0), DVec2::new(-5.0, 10.0)];
        assert!(!enters(&beside, false, &box_));
        let touching = [DVec2::new(10.0, -5.0), DVec2::new(10.0, -1.0), DVec2::new(15.0, 0.0)];
        assert!(!enters(&touching, false, &box_));
    }

    #[test]
    fn a_line_across_a_square_runs_as_deep_as_its_middle() {
        let box_ = square(0.0, 0.0, 10.0);
        let across = [DVec2::new(-5.0, 4.0), DVec2::new(15.0, 4.0)];
        assert!((depth(&across, false, &box_) - 4.0).abs() < 1e-9);
        let end_inside = [DVec2::new(5.0, -5.0), DVec2::new(5.0, 3.0)];
        assert!((depth(&end_inside, false, &box_) - 3.0).abs() < 1e-9);
        let outside = [DVec2::new(-5.0, -5.0), DVec2::new(-1.0, 20.0)];
        assert_eq!(depth(&outside, false, &box_), 0.0);
        // Through two vertices (a diamond's corners), crossing no edge strictly.
        let diamond = [
            DVec2::new(5.0, 0.0),
            DVec2::new(10.0, 5.0),
            DVec2::new(5.0, 10.0),
            DVec2::new(0.0, 5.0),
        ];
        let through = [DVec2::new(-5.0, 5.0), DVec2::new(15.0, 5.0)];
        assert!((depth(&through, false, &diamond) - 5.0 / 2f64.sqrt()).abs() < 1e-9);
        // A corner clipped: a shallow piece.
        let corner = [DVec2::new(-1.0, 1.0), DVec2::new(1.0, -1.0)];
        assert!(depth(&corner, false, &box_) < 0.1);
    }

    #[test]
    fn bounds_meet_when_they_share_a_point() {
        let a = Bounds::of(&square(0.0, 0.0, 10.0));
        assert!(a.meets(&Bounds::of(&square(10.0, 10.0, 1.0))));
        assert!(!a.meets(&Bounds::of(&square(11.0, 0.0, 1.0))));
    }
}
