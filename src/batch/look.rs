//! How frames look beyond the scene itself (`Look`: the pass, the cels, the background, overlays, the
//! EXR options and the rasteriser), and one frame's pixels with a look.

use crate::export::{self, Format, FrameKey, Output, Settings};
use crate::frame::{self, Frame, Options};
use crate::model::Sheet;
use crate::paint::{self, Pass};
use tiny_skia::Pixmap;

/// How frames look beyond the scene itself: the render options of the command line.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Look {
    pub pass: Pass,
    /// Only these cels (indices into `Sheet::cels`); `None` is every cel.
    pub cels: Option<Vec<usize>>,
    /// Cels outside `cels` still hide those below them (`--no-occlusion` turns this off).
    pub no_occlusion: bool,
    /// Render on a transparent background instead of the film's.
    pub transparent: bool,
    /// Draw skeleton-bound cels' skeletons over the frames.
    pub show_skeletons: bool,
    /// EXR: the images in each file (`--layers`); the default is the pass alone.
    pub layers: export::Layers,
    /// EXR: 32-bit floats instead of half floats.
    pub float: bool,
    /// EXR: the compression.
    pub exr_compression: export::ExrCompression,
    /// Which rasteriser draws the pixels.
    pub raster: paint::Raster,
}

impl Look {
    /// The frame composed with this look.
    pub(super) fn frame(&self, sheet: &Sheet, number: u32) -> frame::Frame {
        let options = Options {
            cull: true,
            skeletons: self.show_skeletons,
            only: self.cels.as_deref(),
            occlusion: !self.no_occlusion,
        };
        let mut frame = frame::frame_with(sheet, number, options);
        if self.transparent {
            frame.background = None;
        }
        frame
    }
}

/// One frame's pixels with a look applied.
pub fn frame_pixmap_with(sheet: &Sheet, number: u32, look: &Look) -> Pixmap {
    paint::raster_with(&look.frame(sheet, number), look.pass, look.raster)
}

/// Renders one frame to pixels with a rasteriser, without writing anything.
pub fn frame_pixmap(sheet: &Sheet, number: u32, raster: paint::Raster) -> Pixmap {
    paint::raster_with(&frame::frame(sheet, number), Pass::Composite, raster)
}

/// A frame composed with a look and keyed for a still format: what `render` would write for it, drawn
/// only when asked ([`Still::draw`]), so that a cache of files by key (`serve`) draws a frame only when
/// its key is new.
pub struct Still {
    pub frame: Frame,
    pub key: FrameKey,
    format: Format,
    pass: Pass,
    settings: Settings,
}

impl Look {
    /// Frame `number` of `sheet` with this look, keyed as `render` keys it for `format` and `settings`.
    pub fn still(&self, sheet: &Sheet, number: u32, format: Format, settings: Settings) -> Still {
        let frame = self.frame(sheet, number);
        let output = Output::File {
            format,
            pass: self.pass,
            settings: settings.clone(),
        };
        let key = export::frame_key(sheet, &frame, output);
        Still {
            frame,
            key,
            format,
            pass: self.pass,
            settings,
        }
    }
}

impl Still {
    /// This frame drawn at `s` times its size ([`Frame::scaled`]), keyed for its own pixels: a
    /// picture shown smaller than 1:1, drawn at the size shown.
    pub fn scaled(self, sheet: &Sheet, s: f64) -> Still {
        let frame = self.frame.scaled(s);
        let output = Output::File {
            format: self.format,
            pass: self.pass,
            settings: self.settings.clone(),
        };
        let key = export::frame_key(sheet, &frame, output);
        Still { frame, key, ..self }
    }

    /// The file's bytes, into `out`: what `render` writes for this frame (the same two steps as its
    /// workers', `Format::render` then `Format::encode`), the pixmap handed back for the next frame.
    pub fn draw(&self, sheet: &Sheet, out: &mut Vec<u8>) -> Result<(), String> {
        let (frame, pass, settings) = (&self.frame, self.pass, &self.settings);
        let images = self.format.render(sheet, frame, pass, settings);
        let encoded = self.format.encode((sheet, frame, pass), &images, settings, out);
        if let export::Rendered::Pixels(pixmap) = images {
            paint::recycle(pixmap);
        }
        encoded
    }
}
