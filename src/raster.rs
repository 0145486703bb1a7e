//! A [`Frame`] → pixels (tiny-skia): anti-aliased, painted bottom plane first.
//!
//! Each plane paints its fills (non-zero winding) and then strokes its lines with round joins and caps,
//! so upper planes cover lower ones: the composite with hidden lines and surfaces removed by plane order.
//! The lines and surfaces passes keep ink or paint only; in the lines pass a plane's paint erases the
//! ink below it instead of covering it. Every path is rasterised exactly once.

use crate::compose::Frame;
use crate::sheet::Rgba;
use glam::DVec2;
use tiny_skia::{
    BlendMode, Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, PixmapPaint, Stroke as SkStroke,
    Transform,
};

/// Which image of the composite playback to produce (the paper's "composite line image with hidden
/// lines removed and a composite surface sequence", and their composite).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Pass {
    /// Paint and ink of every plane, bottom to top.
    #[default]
    Composite,
    /// Only ink (strokes); each plane's paint still hides the ink of the planes below: hidden lines removed.
    Lines,
    /// Only paint (fills), composited by plane order.
    Surfaces,
}

/// Rasterises a frame's composite. The pixmap is premultiplied RGBA, as tiny-skia keeps it.
pub fn raster(frame: &Frame) -> Pixmap {
    raster_pass(frame, Pass::Composite)
}

/// Rasterises one pass of a frame. Occluding planes (cels left out of a `--cels` subset) only hide
/// what is below them.
pub fn raster_pass(frame: &Frame, pass: Pass) -> Pixmap {
    let mut pixmap = Pixmap::new(frame.width, frame.height).expect("sheet guarantees a valid frame size");
    let mut paint = Paint {
        anti_alias: true,
        ..Paint::default()
    };
    // Hiding without painting erases what lies below; the background must not be erased with it, so
    // those passes draw on a clear layer that then goes over the background.
    let erases = pass == Pass::Lines || frame.planes.iter().any(|p| p.occluder);
    if !erases {
        if let Some(bg) = frame.background {
            pixmap.fill(color(bg));
        }
    }
    for plane in &frame.planes {
        let (paint_fills, erase_fills, ink) = match (plane.occluder, pass) {
            (true, _) => (false, true, false),
            (false, Pass::Composite) => (true, false, true),
            (false, Pass::Lines) => (false, true, true),
            (false, Pass::Surfaces) => (true, false, false),
        };
        if paint_fills || erase_fills {
            paint.blend_mode = if erase_fills {
                BlendMode::DestinationOut
            } else {
                BlendMode::SourceOver
            };
            for fill in &plane.fills {
                if let Some(path) = path(&fill.points, true) {
                    paint.set_color(color(fill.color));
                    pixmap.fill_path(&path, &paint, FillRule::Winding, Transform::identity(), None);
                }
            }
            paint.blend_mode = BlendMode::SourceOver;
        }
        if ink {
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
    }
    if erases {
        if let Some(bg) = frame.background {
            let mut under = Pixmap::new(frame.width, frame.height).expect("same size");
            under.fill(color(bg));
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
    }
    // Skeleton overlays (`--show-skeletons`) lie over every plane.
    for sk in frame.planes.iter().filter_map(|p| p.skeleton.as_ref()) {
        skeleton_overlay(&mut pixmap, sk, &mut paint);
    }
    pixmap
}

/// Boundaries thin, the core thicker, its nodes as dots: the paper's stick figure over the image.
fn skeleton_overlay(pixmap: &mut Pixmap, sk: &crate::skeleton::Skeleton, paint: &mut Paint) {
    let line = |width: f32| SkStroke {
        width,
        line_cap: LineCap::Round,
        line_join: LineJoin::Round,
        ..SkStroke::default()
    };
    for piece in &sk.pieces {
        paint.set_color(Color::from_rgba8(232, 64, 42, 140));
        for boundary in [&piece.plus, &piece.minus] {
            if let Some(p) = path(boundary, false) {
                pixmap.stroke_path(&p, paint, &line(1.0), Transform::identity(), None);
            }
        }
        paint.set_color(Color::from_rgba8(232, 64, 42, 255));
        if let Some(p) = path(&piece.core, false) {
            pixmap.stroke_path(&p, paint, &line(2.0), Transform::identity(), None);
        }
        for node in &piece.core {
            if let Some(dot) = PathBuilder::from_circle(node.x as f32, node.y as f32, 3.0) {
                pixmap.fill_path(&dot, paint, FillRule::Winding, Transform::identity(), None);
            }
        }
    }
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
pub fn path(points: &[DVec2], closed: bool) -> Option<tiny_skia::Path> {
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
