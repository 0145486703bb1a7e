//! A [`Frame`] → pixels (tiny-skia): anti-aliased, painted bottom plane first.
//!
//! Each plane paints its fills (non-zero winding) and then strokes its lines with round joins and caps,
//! so upper planes cover lower ones: the composite with hidden lines and surfaces removed by plane order.
//! The lines and surfaces passes keep ink or paint only; in the lines pass a plane's paint erases the
//! ink below it instead of covering it. Every path is rasterised exactly once.

use super::{color, line, overlay, path};
use crate::frame::Frame;
use tiny_skia::{BlendMode, FillRule, Paint, Pixmap, PixmapPaint, Transform};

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
            pixmap.fill(color(bg, 1.0));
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
                    paint.set_color(color(fill.color, 1.0));
                    pixmap.fill_path(&path, &paint, FillRule::Winding, Transform::identity(), None);
                }
            }
            paint.blend_mode = BlendMode::SourceOver;
        }
        if ink {
            for stroke in &plane.strokes {
                if let Some(path) = path(&stroke.points, stroke.closed) {
                    paint.set_color(color(stroke.color, 1.0));
                    pixmap.stroke_path(&path, &paint, &line(stroke.width as f32), Transform::identity(), None);
                }
            }
        }
    }
    if erases {
        if let Some(bg) = frame.background {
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
    }
    // Skeleton overlays (`--show-skeletons`) lie over every plane.
    for sk in frame.planes.iter().filter_map(|p| p.skeleton.as_ref()) {
        overlay::skeleton(&mut pixmap, sk, true, true, &mut paint);
    }
    pixmap
}
