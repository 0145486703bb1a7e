//! Everything that leaves the program as a file: one table of formats, their encoders (one file each),
//! frame-number patterns, and the one write-then-rename helper. The only module that writes files.
//!
//! Files are written to a temporary file beside them and renamed into place ([`PartFile`]), so an
//! interrupted render never leaves a truncated frame under a final name, and a failed preview leaves
//! nothing.

mod animation;
mod exr;
mod ffmpeg;
mod file;
mod huffman;
mod json;
mod key;
pub mod manifest;
mod part;
mod pattern;
mod png;
mod runs;
mod svg;
mod wav;
mod zlib_runs;

pub use animation::{GIF_SPEED, Preview};
pub use exr::{ExrCompression, ExrLayer, encode_exr, encode_exr_with, linear_premultiplied};
pub use ffmpeg::FFMPEG_ENV;
pub use file::{PartFile, Staged, create_folder, prepare, remove_file, write_file, write_file_creating, write_image};
pub use json::{FileStatus, diagnostic_json, file_json, fragment_json, frame_json, summary_json, write_frame_json};
pub use key::{FrameKey, OUTPUT_VERSION, Output, default_key, frame_key, onion_key};
pub use part::PartOwner;
pub use pattern::{FramePattern, PatternError};
pub use png::{PngCompression, encode_png, encode_png_rgb, encode_rgba, straight_rgba};
pub use runs::Runs;
pub use svg::{frame_svg, frame_svg_pass};
pub use wav::{SOUND_EXTENSION, frame_samples, names_sound, quantise, write_sound, write_wav_to};

use crate::frame::{self, Frame};
use crate::model::Sheet;
use crate::paint::{self, Pass, Word};
use std::fmt;
use std::path::{Path, PathBuf};

/// A still-frame format: one file per frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Png,
    /// OpenEXR: linear light, premultiplied alpha, ZIP compression.
    Exr,
    /// SVG vector frames.
    Svg,
}

/// An animation format: the film in one file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PreviewFormat {
    Gif,
    /// Animated PNG.
    Apng,
    /// Encoded by an `ffmpeg` process into `container` (`mp4` or `mov`), the sound (if any) with the
    /// ffmpeg encoder `audio` (AAC in MP4, PCM in MOV).
    Ffmpeg {
        container: &'static str,
        audio: &'static str,
    },
}

/// One extension: what it is as a frame sequence, what it is as a preview, or why it cannot be written.
struct Row {
    extension: &'static str,
    still: Option<Format>,
    animation: Option<PreviewFormat>,
    refused: Option<&'static str>,
}

/// The formats, by extension (matched without regard to case). `.png` is a still for frame sequences
/// and an animated PNG as a preview.
const FORMATS: [Row; 8] = [
    Row {
        extension: "png",
        still: Some(Format::Png),
        animation: Some(PreviewFormat::Apng),
        refused: None,
    },
    Row {
        extension: "exr",
        still: Some(Format::Exr),
        animation: None,
        refused: None,
    },
    Row {
        extension: "svg",
        still: Some(Format::Svg),
        animation: None,
        refused: None,
    },
    Row {
        extension: "gif",
        still: None,
        animation: Some(PreviewFormat::Gif),
        refused: None,
    },
    Row {
        extension: "apng",
        still: None,
        animation: Some(PreviewFormat::Apng),
        refused: None,
    },
    Row {
        extension: "mp4",
        still: None,
        animation: Some(PreviewFormat::Ffmpeg {
            container: "mp4",
            audio: "aac",
        }),
        refused: None,
    },
    Row {
        extension: "mov",
        still: None,
        animation: Some(PreviewFormat::Ffmpeg {
            container: "mov",
            audio: "pcm_s16le",
        }),
        refused: None,
    },
    Row {
        extension: "webp",
        still: None,
        animation: None,
        refused: Some("no well-kept animated WebP encoder is available to inbetween"),
    },
];

/// The still formats' extensions as messages list them: "`.png`, `.exr` or `.svg`".
fn stills() -> String {
    or_list(
        FORMATS
            .iter()
            .filter(|r| r.still.is_some())
            .map(|r| format!("`.{}`", r.extension)),
    )
}

/// The preview formats' extensions as messages list them, an extension that is a still too after the
/// preview-only one it also writes: "`.gif`, `.apng` (or `.png`), `.mp4` or `.mov`".
fn previews() -> String {
    or_list(
        FORMATS
            .iter()
            .filter(|r| r.still.is_none() && r.animation.is_some())
            .map(|r| {
                let also = FORMATS.iter().find(|o| o.still.is_some() && o.animation == r.animation);
                match also {
                    Some(o) => format!("`.{}` (or `.{}`)", r.extension, o.extension),
                    None => format!("`.{}`", r.extension),
                }
            }),
    )
}

fn or_list(items: impl Iterator<Item = String>) -> String {
    let items: Vec<String> = items.collect();
    match items.as_slice() {
        [init @ .., last] if !init.is_empty() => format!("{} or {last}", init.join(", ")),
        _ => items.concat(),
    }
}

fn row(extension: &str) -> Option<&'static Row> {
    FORMATS.iter().find(|r| r.extension.eq_ignore_ascii_case(extension))
}

fn extension(path: &Path) -> Option<String> {
    path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase)
}

impl Format {
    /// Each still format by its extension (`--format` of a frame written to standard output), in the
    /// table's order.
    pub fn words() -> Vec<Word<Format>> {
        FORMATS
            .iter()
            .filter_map(|r| Some((r.extension, r.still?, None)))
            .collect()
    }

    /// The extension of this still format's files (without its dot), as the table spells it.
    pub fn extension(self) -> &'static str {
        FORMATS
            .iter()
            .find(|r| r.still == Some(self))
            .map_or("", |r| r.extension)
    }

    /// The still format of an extension (without its dot).
    pub fn still(extension: &str) -> Result<Format, String> {
        row(extension)
            .and_then(|r| r.still)
            .ok_or_else(|| format!("cannot write `.{extension}` files; the output must end in {}", stills()))
    }

    /// What a frame is made of before it is encoded in this format: its pixels (the pass, and for EXR
    /// the [`Layers`] chosen: the pass, the lines and surfaces passes, cels alone, unoccluded on
    /// transparency, so a compositor can re-stack them), or nothing for a vector format. An EXR image is taken as runs
    /// as soon as it is rasterised and its pixmap goes back for the next ([`Runs`]); a layer on
    /// transparency is rasterised only over the box its drawing can touch ([`paint::raster_placed`]).
    pub fn render(self, sheet: &Sheet, frame: &Frame, pass: Pass, settings: &Settings) -> Rendered {
        match self {
            Format::Svg => Rendered::Vector,
            Format::Png => Rendered::Pixels(paint::raster_with(frame, pass, settings.raster)),
            Format::Exr => {
                let size = (frame.width, frame.height);
                let layer = |prefix: String, frame: &Frame, pass| {
                    let placed = paint::raster_placed(frame, pass, settings.raster);
                    let runs = Runs::placed(&placed, size);
                    paint::recycle(placed.pixmap);
                    ExrLayer { prefix, runs }
                };
                let chosen = &settings.layers;
                let mut layers = Vec::with_capacity(chosen.count());
                if chosen.composite {
                    layers.push(layer(String::new(), frame, pass));
                }
                if chosen.lines {
                    layers.push(layer("lines".into(), frame, Pass::Lines));
                }
                if chosen.surfaces {
                    layers.push(layer("surfaces".into(), frame, Pass::Surfaces));
                }
                for &index in &chosen.cels {
                    let alone = frame::alone(sheet, frame.number, index);
                    layers.push(layer(
                        format!("cel_{}", sheet.cels[index].name),
                        &alone,
                        Pass::Composite,
                    ));
                }
                Rendered::Layers(layers)
            }
        }
    }

    /// Encodes a frame from what [`Format::render`] made of it.
    pub fn encode(
        self,
        (sheet, frame, pass): (&Sheet, &Frame, Pass),
        rendered: &Rendered,
        settings: &Settings,
        out: &mut Vec<u8>,
    ) -> Result<(), String> {
        out.clear();
        match self {
            Format::Png => {
                let Rendered::Pixels(pixmap) = rendered else {
                    return Err("no image to write".into());
                };
                // An opaque background under everything makes every frame of the film opaque: RGB, the
                // same for every frame of the sequence.
                if frame.background.is_some_and(|c| c.a >= 1.0) {
                    encode_png_rgb(pixmap, settings.png, out)
                } else {
                    encode_png(pixmap, settings.png, out)
                }
                .map_err(|e| e.to_string())
            }
            Format::Exr => {
                let Rendered::Layers(layers) = rendered else {
                    return Err("no image to write".into());
                };
                *out = encode_exr_with(layers, sheet.film.rate, frame.number, settings.float, settings.exr)?;
                Ok(())
            }
            Format::Svg => {
                *out = frame_svg_pass(sheet, frame, pass).into_bytes();
                Ok(())
            }
        }
    }
}

/// What [`Format::render`] makes of a frame for [`Format::encode`].
pub enum Rendered {
    /// A PNG frame's pixels: the caller hands the pixmap back ([`paint::recycle`]) once it is encoded.
    Pixels(tiny_skia::Pixmap),
    /// An EXR frame's images, as runs.
    Layers(Vec<ExrLayer>),
    /// Nothing: an SVG frame is written from the frame itself.
    Vector,
}

/// Encoder settings from the command line.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Settings {
    pub png: PngCompression,
    /// EXR: the images in each file (`--layers`).
    pub layers: Layers,
    /// EXR: 32-bit floats instead of half floats.
    pub float: bool,
    /// EXR: the compression.
    pub exr: ExrCompression,
    /// Which rasteriser draws the pixels (`--raster`).
    pub raster: paint::Raster,
}

/// The images of an EXR frame (`--layers`): the image of `--pass` as channels `R G B A` (the layer
/// `composite`), the lines and surfaces passes (`lines.R` …, `surfaces.R` …) and cels alone
/// (`cel_NAME.R` …). The default, a frame without `--layers`, is the first alone.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layers {
    pub composite: bool,
    pub lines: bool,
    pub surfaces: bool,
    /// Cels alone, by index into `Sheet::cels`: in the sheet's order, each once.
    pub cels: Vec<usize>,
}

impl Default for Layers {
    fn default() -> Layers {
        Layers {
            composite: true,
            lines: false,
            surfaces: false,
            cels: Vec::new(),
        }
    }
}

impl Layers {
    /// Every layer: the composite, both passes and every cel (`--layers`, `--layers all`).
    pub fn all(sheet: &Sheet) -> Layers {
        Layers {
            composite: true,
            lines: true,
            surfaces: true,
            cels: (0..sheet.cels.len()).collect(),
        }
    }

    /// How many images a file holds.
    pub fn count(&self) -> usize {
        usize::from(self.composite) + usize::from(self.lines) + usize::from(self.surfaces) + self.cels.len()
    }

    /// The layers `--layers` names, comma-separated: `all`, `composite`, `lines`, `surfaces`, `cels`
    /// (every cel) or `cel:NAME`, in any order (a file holds them in one order, each once). A word
    /// that is no layer, a cel the scene does not have, or a list that leaves nothing to write is an
    /// error listing the layers of this scene.
    pub fn parse(text: &str, sheet: &Sheet) -> Result<Layers, String> {
        let mut chosen = Layers {
            composite: false,
            lines: false,
            surfaces: false,
            cels: Vec::new(),
        };
        let names: Vec<&str> = text.split(',').map(str::trim).filter(|n| !n.is_empty()).collect();
        for name in &names {
            match *name {
                "all" => chosen = Layers::all(sheet),
                "composite" => chosen.composite = true,
                "lines" => chosen.lines = true,
                "surfaces" => chosen.surfaces = true,
                "cels" => chosen.cels.extend(0..sheet.cels.len()),
                _ => match name.strip_prefix("cel:").map(str::trim) {
                    Some(cel) => match sheet.cels.iter().position(|c| c.name == cel) {
                        Some(index) => chosen.cels.push(index),
                        None => {
                            return Err(format!(
                                "--layers: there is no cel named `{cel}`; {}",
                                Layers::listed(sheet)
                            ));
                        }
                    },
                    None => {
                        // `--layers` takes an optional value, so a scene named right after it is taken
                        // for one.
                        let scene = if name.contains(['.', '/']) {
                            " (a scene's path? name the scene before `--layers`, or write `--layers=all`)"
                        } else {
                            ""
                        };
                        return Err(format!(
                            "--layers: `{name}` is not a layer{scene}; {}",
                            Layers::listed(sheet)
                        ));
                    }
                },
            }
        }
        chosen.cels.sort_unstable();
        chosen.cels.dedup();
        if chosen.count() == 0 {
            let why = if names.is_empty() {
                "names no layer"
            } else {
                "leaves no layer to write (the scene has no cels)"
            };
            return Err(format!("--layers {why}; {}", Layers::listed(sheet)));
        }
        Ok(chosen)
    }

    /// The layers of `sheet`, as an error message lists them.
    fn listed(sheet: &Sheet) -> String {
        let cels: Vec<String> = sheet.cels.iter().map(|c| format!("`cel:{}`", c.name)).collect();
        let cels = if cels.is_empty() {
            "and no cel".to_string()
        } else {
            format!("and one cel alone: {}", cels.join(", "))
        };
        format!(
            "the layers are `all`, `composite` (the --pass image), `lines`, `surfaces`, `cels` (every cel alone) {cels}; \
             separate several with commas, e.g. `--layers composite,lines`"
        )
    }
}

impl PreviewFormat {
    /// The format of `path` by its extension: `.gif`, `.apng` or `.png` (animated PNG), `.mp4`, `.mov`.
    pub fn from_path(path: &Path) -> Result<PreviewFormat, String> {
        let Some(ext) = extension(path) else {
            return Err(format!(
                "`{}` has no extension; the preview must end in {}",
                path.display(),
                previews()
            ));
        };
        match row(&ext) {
            Some(Row { animation: Some(a), .. }) => Ok(*a),
            Some(Row { refused: Some(why), .. }) => Err(format!(
                "cannot write an animated `.{ext}` preview: {why}; the preview must end in {}",
                previews()
            )),
            _ => Err(format!(
                "cannot write a `.{ext}` preview; the preview must end in {}",
                previews()
            )),
        }
    }

    /// Whether an output names a preview rather than a frame sequence (`.png` is a frame sequence).
    pub fn names_preview(output: &str) -> bool {
        extension(Path::new(output))
            .and_then(|e| row(&e))
            .is_some_and(|r| r.animation.is_some() && r.still.is_none())
    }
}

/// A frame rate as an exact rational where it is one of the NTSC rates (`23.976` is `24000/1001`).
pub fn rational_rate(rate: f64) -> (u64, u64) {
    let ntsc = rate * 1.001;
    if (rate - rate.round()).abs() < 1e-9 {
        (rate.round() as u64, 1)
    } else if (ntsc - ntsc.round()).abs() < 1e-3 {
        (ntsc.round() as u64 * 1000, 1001)
    } else {
        ((rate * 1000.0).round() as u64, 1000)
    }
}

impl ExportError {
    /// Why `path` could not be written.
    pub fn new(path: &Path, message: impl Into<String>) -> ExportError {
        ExportError {
            path: path.to_path_buf(),
            message: message.into(),
            stdout_closed: false,
        }
    }

    /// The system's error writing `path`.
    pub(crate) fn at(path: &Path, e: std::io::Error) -> ExportError {
        ExportError {
            stdout_closed: path == Path::new("-") && e.kind() == std::io::ErrorKind::BrokenPipe,
            ..ExportError::new(path, e.to_string())
        }
    }

    /// Whether this is standard output (`-`) that its reader closed (`| head`): the end of the
    /// reader's interest, not a failure worth a message.
    pub fn stdout_closed(&self) -> bool {
        self.stdout_closed
    }
}

/// A failure to write output.
#[derive(Debug)]
pub struct ExportError {
    pub path: PathBuf,
    pub message: String,
    stdout_closed: bool,
}

impl fmt::Display for ExportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot write `{}`: {}", self.path.display(), self.message)
    }
}

/// A seeded xorshift32 generator for the encoders' tests (`seed` not 0).
#[cfg(test)]
pub(crate) fn xorshift(mut state: u32) -> impl FnMut() -> u32 {
    move || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        state
    }
}

/// Seeded random pixmaps for the encoders' tests: sizes from 1 x 1 to 40 x 24, runs of equal pixels
/// (flat colour), rows repeating the row above, empty, opaque and partly covered pixels; `opaque`
/// makes every pixel opaque.
#[cfg(test)]
pub(crate) fn test_pixmaps(count: usize, opaque: bool) -> Vec<tiny_skia::Pixmap> {
    let mut next = xorshift(0x9e37_79b9);
    (0..count)
        .map(|_| {
            let (w, h) = (1 + next() % 40, 1 + next() % 24);
            let mut p = tiny_skia::Pixmap::new(w, h).expect("a small pixmap");
            let w = w as usize;
            let mut previous = tiny_skia::PremultipliedColorU8::TRANSPARENT;
            for i in 0..p.pixels().len() {
                let roll = next() % 10;
                let px = if roll < 5 && i % w != 0 {
                    previous
                } else if roll < 7 && i >= w {
                    p.pixels()[i - w]
                } else {
                    let a = match next() % 4 {
                        _ if opaque => 255,
                        0 => 0,
                        1 => 255,
                        _ => next() as u8,
                    };
                    let c = |v: u32| (v as u8).min(a);
                    let v = next();
                    tiny_skia::PremultipliedColorU8::from_rgba(c(v), c(v >> 8), c(v >> 16), a).expect("premultiplied")
                };
                p.pixels_mut()[i] = px;
                previous = px;
            }
            p
        })
        .collect()
}
