//! Frames → pixels and pictures: the raster (tiny-skia, the reference, or vello_cpu), the skeleton overlay, the one box
//! filter, hidden-line vectors, and the overviews: the INBETWEEN display (onion) and contact sheets.
//! Pure functions of frames; nothing here writes a file.

mod canvas;
mod contact;
mod label;
mod onion;
pub mod overlay;
mod raster;
pub mod resample;
mod text;
mod trail;
pub mod vector;
mod xsheet;

pub use canvas::Canvas;
pub use contact::contact_sheet;
pub use onion::{OnionOptions, onion};
pub use raster::{Pass, Placed, Raster, Skia, raster, raster_pass, raster_placed, raster_with, recycle};
pub use xsheet::{XSHEET_MAX_FRAMES, exposure_sheet};

use crate::model::Rgba;
use glam::DVec2;
use tiny_skia::{Color, LineCap, LineJoin, PathBuilder, Stroke as SkStroke};

/// A scene colour for tiny-skia, with its alpha multiplied by `alpha`.
pub(crate) fn color(c: Rgba, alpha: f32) -> Color {
    Color::from_rgba(
        c.r.clamp(0.0, 1.0),
        c.g.clamp(0.0, 1.0),
        c.b.clamp(0.0, 1.0),
        (c.a * alpha).clamp(0.0, 1.0),
    )
    .unwrap_or(Color::BLACK)
}

/// A value as the command line and the logs name it: its word, the value, and a line of help for
/// `--help` (`None`: listed without one). Each option's table lives beside its type
/// (`Pass::WORDS`, `Raster::WORDS`, `export::PngCompression::WORDS`, …), so the CLI copies none.
pub type Word<T> = (&'static str, T, Option<&'static str>);

/// The word of `value` in its table, `None` for a value the table leaves out.
pub fn word_of<T: PartialEq>(words: &[Word<T>], value: &T) -> Option<&'static str> {
    words.iter().find(|(_, v, _)| v == value).map(|(word, _, _)| *word)
}

/// A tiny-skia colour of 0–255 channels, as the overviews' palettes are written.
pub(crate) fn rgba8((r, g, b, a): (u8, u8, u8, u8)) -> Color {
    Color::from_rgba8(r, g, b, a)
}

/// A stroke style of `width` pixels with round joins and caps, as every line here is drawn.
pub(crate) fn line(width: f32) -> SkStroke {
    SkStroke {
        width,
        line_cap: LineCap::Round,
        line_join: LineJoin::Round,
        ..SkStroke::default()
    }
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
