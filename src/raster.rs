//! A [`Frame`] → pixels (tiny-skia): anti-aliased, painted bottom plane first.
//!
//! Each plane paints its fills (non-zero winding) and then strokes its lines with round joins and caps,
//! so upper planes cover lower ones: the composite with hidden lines and surfaces removed by plane order.
//! Every path is rasterised exactly once.

use crate::compose::Frame;
use crate::sheet::Rgba;
use glam::DVec2;
use tiny_skia::{Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Stroke as SkStroke, Transform};

/// Rasterises a frame. The pixmap is premultiplied RGBA, as tiny-skia keeps it.
pub fn raster(frame: &Frame) -> Pixmap {
    let mut pixmap = Pixmap::new(frame.width, frame.height).expect("sheet guarantees a valid frame size");
    if let Some(bg) = frame.background {
        pixmap.fill(color(bg));
    }
    let mut paint = Paint {
        anti_alias: true,
        ..Paint::default()
    };
    for plane in &frame.planes {
        for fill in &plane.fills {
            if let Some(path) = path(&fill.points, true) {
                paint.set_color(color(fill.color));
                pixmap.fill_path(&path, &paint, FillRule::Winding, Transform::identity(), None);
            }
        }
        for stroke in &plane.strokes {
            if let Some(path) = path(&stroke.points, stroke.closed) {
                paint.set_color(color(stroke.color));
                let style = SkStroke {
                    width: stroke.width as f32,
                    line_cap: LineCap::Round,
                    line_join: LineJoin::Round,
                    ..SkStroke::default()
                };
                pixmap.stroke_path(&path, &paint, &style, Transform::identity(), None);
            }
        }
    }
    pixmap
}

fn color(c: Rgba) -> Color {
    Color::from_rgba(
        c.r.clamp(0.0, 1.0),
        c.g.clamp(0.0, 1.0),
        c.b.clamp(0.0, 1.0),
        c.a.clamp(0.0, 1.0),
    )
    .unwrap_or(Color::BLACK)
}

/// A polyline path; `None` when it has no extent tiny-skia can draw (a single point, non-finite values).
fn path(points: &[DVec2], closed: bool) -> Option<tiny_skia::Path> {
    let (first, rest) = points.split_first()?;
    let mut pb = PathBuilder::with_capacity(points.len() + 1, points.len() + 1);
    pb.move_to(first.x as f32, first.y as f32);
    for p in rest {
        pb.line_to(p.x as f32, p.y as f32);
    }
    if closed {
        pb.close();
    }
    pb.finish()
}
