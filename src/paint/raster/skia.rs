//! The reference backend: tiny-skia. The lines pass and occluders erase with destination-out on a
//! clear pixmap, which then goes over the background.

use super::{Canvas, Pass, erases, overlays, planes};
use crate::frame::Frame;
use crate::model::Rgba;
use crate::paint::{color, line, path};
use glam::DVec2;
use tiny_skia::{BlendMode, FillRule, Paint, PathBuilder, Pixmap, PixmapPaint, Transform};

/// A tiny-skia pixmap as a [`Canvas`] (anti-aliased, source-over unless erasing).
pub struct Skia<'a> {
    pixmap: &'a mut Pixmap,
    paint: Paint<'static>,
}

impl<'a> Skia<'a> {
    pub fn new(pixmap: &'a mut Pixmap) -> Self {
        let paint = Paint {
            anti_alias: true,
            ..Paint::default()
        };
        Skia { pixmap, paint }
    }
}

impl Canvas for Skia<'_> {
    fn fill(&mut self, points: &[DVec2], c: Rgba, erase: bool) {
        if let Some(path) = path(points, true) {
            self.paint.set_color(color(c, 1.0));
            if erase {
                self.paint.blend_mode = BlendMode::DestinationOut;
            }
            self.pixmap
                .fill_path(&path, &self.paint, FillRule::Winding, Transform::identity(), None);
            self.paint.blend_mode = BlendMode::SourceOver;
        }
    }

    fn stroke(&mut self, points: &[DVec2], closed: bool, width: f32, c: Rgba) {
        if let Some(path) = path(points, closed) {
            self.paint.set_color(color(c, 1.0));
            self.pixmap
                .stroke_path(&path, &self.paint, &line(width), Transform::identity(), None);
        }
    }

    fn dot(&mut self, center: DVec2, radius: f32, c: Rgba) {
        if let Some(d) = PathBuilder::from_circle(center.x as f32, center.y as f32, radius) {
            self.paint.set_color(color(c, 1.0));
            self.pixmap
                .fill_path(&d, &self.paint, FillRule::Winding, Transform::identity(), None);
        }
    }
}

pub(super) fn raster(frame: &Frame, pass: Pass) -> Pixmap {
    // A recycled pixmap holds an earlier frame: every pixel is painted over here first.
    let mut pixmap = super::spare_pixmap(frame.width, frame.height);
    let erases = erases(frame, pass);
    match frame.background {
        Some(bg) if !erases => pixmap.fill(color(bg, 1.0)),
        _ => pixmap.fill(tiny_skia::Color::TRANSPARENT),
    }
    planes(&mut Skia::new(&mut pixmap), frame, pass);
    if erases && let Some(bg) = frame.background {
        let mut under = Pixmap::new(frame.width, frame.height).expect("same size");
        under.fill(color(bg, 1.0));
        under.draw_pixmap(
            0,
            0,
            pixmap.as_ref(),
            &PixmapPaint::default(),
            Transform::identity(),
            None,
        );
        pixmap = under;
    }
    overlays(&mut Skia::new(&mut pixmap), frame);
    pixmap
}
