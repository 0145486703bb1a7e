//! Drawings: ordered strokes (ink) and fills (paint), the paper's pictures made of lines.

use super::Rgba;
use crate::diag::Span;
use glam::DVec2;

/// A polyline: the paper's stroke. Closed strokes join their last point to the first.
#[derive(Debug, Clone, PartialEq)]
pub struct Stroke {
    pub points: Vec<DVec2>,
    pub closed: bool,
    pub width: f64,
    pub color: Rgba,
    /// What draws it, for a click on it in `inbetween serve`: its `stroke` statement (in the drawing a
    /// `use` brings in), or the path of the SVG it was taken from. No frame key reads it.
    pub span: Span,
}

/// A closed surface, filled with the non-zero winding rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Fill {
    pub points: Vec<DVec2>,
    pub color: Rgba,
    /// What paints it, as [`Stroke::span`] says.
    pub span: Span,
}

/// A drawing: ordered strokes (ink) and fills (paint). On a cel, paint is under ink, as on a real cel
/// where the ink is on the front and the paint on the back.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Drawing {
    pub strokes: Vec<Stroke>,
    pub fills: Vec<Fill>,
}

impl Drawing {
    /// Every point: strokes' then fills', in order. This order is the one relative coordinates
    /// ([`crate::model::Bound::rel`]) and smooth curves ([`crate::model::SmoothRun::curves`]) follow.
    pub fn points(&self) -> impl Iterator<Item = &DVec2> {
        self.strokes
            .iter()
            .flat_map(|s| &s.points)
            .chain(self.fills.iter().flat_map(|f| &f.points))
    }

    /// Every point, mutably, in the order of [`Drawing::points`].
    pub fn points_mut(&mut self) -> impl Iterator<Item = &mut DVec2> {
        self.strokes
            .iter_mut()
            .flat_map(|s| &mut s.points)
            .chain(self.fills.iter_mut().flat_map(|f| &mut f.points))
    }

    /// The centre of the bounding box (the default rotation pivot); the origin for an empty drawing.
    pub fn bbox_centre(&self) -> DVec2 {
        let mut lo = DVec2::splat(f64::INFINITY);
        let mut hi = DVec2::splat(f64::NEG_INFINITY);
        for p in self.points() {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if lo.x.is_finite() { (lo + hi) * 0.5 } else { DVec2::ZERO }
    }
}
