//! The surface everything in `paint` draws through: a fill that can erase, a stroke and a dot. The
//! raster's plane loop and the skeleton painter speak to it; each raster backend implements it.

use crate::model::Rgba;
use glam::DVec2;

/// A surface the raster draws on. Colours are straight (not premultiplied) RGBA.
pub trait Canvas {
    /// Fills a closed polygon with the non-zero rule; with `erase`, removes what lies below instead
    /// (destination-out), by the fill's coverage and alpha.
    fn fill(&mut self, points: &[DVec2], color: Rgba, erase: bool);
    /// Strokes a polyline `width` pixels wide with round joins and caps.
    fn stroke(&mut self, points: &[DVec2], closed: bool, width: f32, color: Rgba);
    /// Fills a disc.
    fn dot(&mut self, center: DVec2, radius: f32, color: Rgba);
    /// An erasing fill of `points` was left out because nothing is painted yet (see the raster's plane
    /// loop): the pixels stay as they are. A backend whose bytes depend on whether a frame erases at all
    /// says so here.
    fn erase_left_out(&mut self, _points: &[DVec2]) {}
}
