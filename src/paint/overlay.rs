//! The one skeleton painter: boundaries thin, the core thicker, its nodes as dots — the paper's stick
//! figure, over frames (`--show-skeletons`, either raster backend) and in the INBETWEEN display.

use super::canvas::Canvas;
use crate::model::{Rgba, Skeleton};

/// The skeleton's colour, as every overlay (raster and SVG) draws it.
pub const BONE: [u8; 3] = [232, 64, 42];

/// Draws a skeleton: strong (key frames, overlays: core 2 px, dots of radius 3, boundaries at alpha 140)
/// or light (in-betweens: core 1 px at alpha 80, dots of radius 2, boundaries at alpha 40); boundaries
/// only when asked for.
pub fn skeleton(canvas: &mut impl Canvas, sk: &Skeleton, strong: bool, boundaries: bool) {
    let (alpha, width, dot, edge) = if strong {
        (255, 2.0, 3.0, 140)
    } else {
        (80, 1.0, 2.0, 40)
    };
    for piece in &sk.pieces {
        if boundaries {
            for boundary in [&piece.plus, &piece.minus] {
                canvas.stroke(boundary, false, 1.0, bone(edge));
            }
        }
        canvas.stroke(&piece.core, false, width, bone(alpha));
        for node in &piece.core {
            canvas.dot(*node, dot, bone(alpha));
        }
    }
}

/// [`BONE`] at an alpha of 0-255, as tiny-skia's `Color::from_rgba8` makes it.
fn bone(alpha: u8) -> Rgba {
    let [r, g, b] = BONE;
    let unit = |v: u8| f32::from(v) / 255.0;
    Rgba {
        r: unit(r),
        g: unit(g),
        b: unit(b),
        a: unit(alpha),
    }
}
