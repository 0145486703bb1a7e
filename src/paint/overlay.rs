//! The one skeleton painter: boundaries thin, the core thicker, its nodes as dots — the paper's stick
//! figure, over frames (`--show-skeletons`) and in the INBETWEEN display.

use super::{line, path};
use crate::model::Skeleton;
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Transform};

/// The skeleton's colour, as every overlay (raster and SVG) draws it.
pub const BONE: [u8; 3] = [232, 64, 42];

/// Draws a skeleton: strong (key frames, overlays: core 2 px, dots of radius 3, boundaries at alpha 140)
/// or light (in-betweens: core 1 px at alpha 80, dots of radius 2, boundaries at alpha 40); boundaries
/// only when asked for.
pub fn skeleton(pixmap: &mut Pixmap, sk: &Skeleton, strong: bool, boundaries: bool, paint: &mut Paint) {
    let [r, g, b] = BONE;
    let (alpha, width, dot, edge) = if strong {
        (255, 2.0, 3.0, 140)
    } else {
        (80, 1.0, 2.0, 40)
    };
    for piece in &sk.pieces {
        if boundaries {
            paint.set_color(Color::from_rgba8(r, g, b, edge));
            for boundary in [&piece.plus, &piece.minus] {
                if let Some(p) = path(boundary, false) {
                    pixmap.stroke_path(&p, paint, &line(1.0), Transform::identity(), None);
                }
            }
        }
        paint.set_color(Color::from_rgba8(r, g, b, alpha));
        if let Some(p) = path(&piece.core, false) {
            pixmap.stroke_path(&p, paint, &line(width), Transform::identity(), None);
        }
        for node in &piece.core {
            if let Some(d) = PathBuilder::from_circle(node.x as f32, node.y as f32, dot) {
                pixmap.fill_path(&d, paint, FillRule::Winding, Transform::identity(), None);
            }
        }
    }
}
