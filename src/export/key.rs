//! Frame keys: a digest of exactly what determines a frame file's bytes, so that a render can skip a
//! frame whose file is already what it would write, draw a held frame once, and `verify` can tell a
//! scene change (other inputs) from a renderer change (the same inputs, other pixels).
//!
//! A key is the SHA-256 of a canonical serialization: a domain tag, [`OUTPUT_VERSION`], the format and
//! its settings by their words, then the evaluated [`Frame`] field by field in a fixed order — the
//! size, the background, and per plane its fills, strokes, skeleton and occluder flag, every number by
//! its bits (little-endian) and every list after its length. Nothing of the scene's text goes in:
//! comments, layout, a drawing's name or an edit to other frames cannot change a frame's key, only
//! what that frame shows. What a format writes besides the pixels goes in for that format only: the
//! cels' names for SVG (`<g id>`) and EXR layers (`cel_NAME`), the frame number and rate for EXR
//! (its header holds them, so EXR frames are never byte-equal copies of each other).
//!
//! The same bytes on every run, thread count and CPU: floats are hashed by their bits, and frames
//! themselves are byte-reproducible (`tests/determinism.rs`).

use super::{ExrCompression, Format, Layers, PngCompression, Settings};
use crate::frame::{self, Frame, Plane};
use crate::model::{Rgba, Sheet, Skeleton};
use crate::paint::{self, Pass, Raster, Word};
use glam::DVec2;
use sha2::{Digest, Sha256};
use std::fmt;

/// The version of the renderer's output. **Bump it whenever any frame's bytes change** for the same
/// frame — a raster, encoder or format change: every key changes with it, so no file written before is
/// taken for one written after. `tests/keys.rs` fails when a golden's pixels differ from a frame
/// rendered now whose key is the one the golden was blessed with.
pub const OUTPUT_VERSION: u32 = 3;

/// A frame's key: 32 bytes, written as 64 hex digits.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameKey(pub [u8; 32]);

impl fmt::Display for FrameKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for b in self.0 {
            write!(f, "{b:02x}")?;
        }
        Ok(())
    }
}

impl fmt::Debug for FrameKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "FrameKey({self})")
    }
}

impl std::str::FromStr for FrameKey {
    type Err = String;

    fn from_str(text: &str) -> Result<FrameKey, String> {
        let bad = || format!("`{text}` is not a frame key (64 hex digits)");
        if text.len() != 64 || !text.is_ascii() {
            return Err(bad());
        }
        let mut key = [0u8; 32];
        for (i, byte) in key.iter_mut().enumerate() {
            *byte = u8::from_str_radix(&text[2 * i..2 * i + 2], 16).map_err(|_| bad())?;
        }
        Ok(FrameKey(key))
    }
}

impl serde::Serialize for FrameKey {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> serde::Deserialize<'de> for FrameKey {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<FrameKey, D::Error> {
        let text = <std::borrow::Cow<'de, str>>::deserialize(d)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// What a frame is made into: a file of a still format with its settings, or the pixels a golden is
/// compared with (`verify`), which depend only on the pass and the rasteriser.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Output {
    File {
        format: Format,
        pass: Pass,
        settings: Settings,
    },
    Pixels {
        pass: Pass,
        raster: Raster,
    },
}

/// The key of `frame` (composed from `sheet` as the render composes it, with its look applied) made
/// into `output`.
pub fn frame_key(sheet: &Sheet, frame: &Frame, output: Output) -> FrameKey {
    let mut k = KeyWriter::new();
    k.text("inbetween frame key");
    k.u32(OUTPUT_VERSION);
    match output {
        Output::Pixels { pass, raster } => {
            k.text("pixels");
            k.word(Pass::WORDS, pass);
            k.word(Raster::WORDS, raster);
            k.frame(frame, None);
        }
        Output::File { format, pass, settings } => {
            k.text(format.extension());
            k.word(Pass::WORDS, pass);
            k.word(Raster::WORDS, settings.raster);
            match format {
                Format::Png => {
                    k.word(PngCompression::WORDS, settings.png);
                    k.frame(frame, None);
                }
                Format::Svg => k.frame(frame, Some(sheet)),
                Format::Exr => {
                    k.word(ExrCompression::WORDS, settings.exr);
                    k.bool(settings.float);
                    k.f64(sheet.film.rate);
                    k.u32(frame.number);
                    k.frame(frame, Some(sheet));
                    layers(&mut k, sheet, frame.number, &settings.layers);
                }
            }
        }
    }
    k.finish()
}

/// The key of frame `number` as `render -o f_####.png` writes it with the default options (what
/// `eval --key` prints and `eval`'s JSON carries).
pub fn default_key(sheet: &Sheet, number: u32) -> FrameKey {
    let output = Output::File {
        format: Format::Png,
        pass: Pass::Composite,
        settings: Settings::default(),
    };
    frame_key(sheet, &frame::frame(sheet, number), output)
}

/// The key of an onion sheet (`paint::onion`, the paper's INBETWEEN display) of `frames` at the film's
/// size, as `serve` shows it: each frame as the render composes it, the frames' order, and the
/// sheet's own background, which the display draws on.
pub fn onion_key(sheet: &Sheet, frames: &[u32]) -> FrameKey {
    let mut k = KeyWriter::new();
    k.text("inbetween onion key");
    k.u32(OUTPUT_VERSION);
    match sheet.film.background {
        None => k.bool(false),
        Some(c) => {
            k.bool(true);
            k.color(c);
        }
    }
    k.u64(frames.len() as u64);
    for &n in frames {
        k.u32(n);
        k.frame(&frame::frame(sheet, n), None);
    }
    k.finish()
}

/// An EXR frame's layers (`--layers`): which images it holds, and each cel alone as
/// [`Format::render`] composes it.
fn layers(k: &mut KeyWriter, sheet: &Sheet, number: u32, layers: &Layers) {
    k.bool(layers.composite);
    k.bool(layers.lines);
    k.bool(layers.surfaces);
    k.u64(layers.cels.len() as u64);
    for &index in &layers.cels {
        k.frame(&frame::alone(sheet, number, index), Some(sheet));
    }
}

/// The canonical serialization, fed to SHA-256 through a buffer (most fields are a few bytes).
struct KeyWriter {
    hasher: Sha256,
    buffer: Vec<u8>,
}

impl KeyWriter {
    fn new() -> KeyWriter {
        KeyWriter {
            hasher: Sha256::new(),
            buffer: Vec::with_capacity(1 << 14),
        }
    }

    fn bytes(&mut self, bytes: &[u8]) {
        if self.buffer.len() + bytes.len() > self.buffer.capacity() {
            self.hasher.update(&self.buffer);
            self.buffer.clear();
        }
        self.buffer.extend_from_slice(bytes);
    }

    fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }

    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }

    fn f64(&mut self, v: f64) {
        self.bytes(&v.to_bits().to_le_bytes());
    }

    fn bool(&mut self, v: bool) {
        self.bytes(&[u8::from(v)]);
    }

    fn text(&mut self, text: &str) {
        self.u64(text.len() as u64);
        self.bytes(text.as_bytes());
    }

    /// An option by its word in its table (stable, unlike the enum's layout).
    fn word<T: PartialEq>(&mut self, words: &[Word<T>], value: T) {
        self.text(paint::word_of(words, &value).unwrap_or("?"));
    }

    fn color(&mut self, c: Rgba) {
        for v in [c.r, c.g, c.b, c.a] {
            self.bytes(&v.to_bits().to_le_bytes());
        }
    }

    fn points(&mut self, points: &[DVec2]) {
        self.u64(points.len() as u64);
        for p in points {
            self.f64(p.x);
            self.f64(p.y);
        }
    }

    /// A frame: size, background, planes. With `names`, each plane's cel by name (formats that write
    /// it); the cel's index never goes in, so a cel added elsewhere in the sheet changes no key.
    fn frame(&mut self, frame: &Frame, names: Option<&Sheet>) {
        self.u32(frame.width);
        self.u32(frame.height);
        match frame.background {
            None => self.bool(false),
            Some(c) => {
                self.bool(true);
                self.color(c);
            }
        }
        self.u64(frame.planes.len() as u64);
        for plane in &frame.planes {
            self.plane(plane, names);
        }
    }

    fn plane(&mut self, plane: &Plane, names: Option<&Sheet>) {
        if let Some(sheet) = names {
            self.text(sheet.cels.get(plane.cel).map_or("", |c| c.name.as_str()));
        }
        self.bool(plane.occluder);
        self.u64(plane.fills.len() as u64);
        for f in &plane.fills {
            self.points(&f.points);
            self.color(f.color);
        }
        self.u64(plane.strokes.len() as u64);
        for s in &plane.strokes {
            self.points(&s.points);
            self.bool(s.closed);
            self.f64(s.width);
            self.color(s.color);
        }
        match &plane.skeleton {
            None => self.bool(false),
            Some(skeleton) => {
                self.bool(true);
                self.skeleton(skeleton);
            }
        }
    }

    fn skeleton(&mut self, skeleton: &Skeleton) {
        self.u64(skeleton.pieces.len() as u64);
        for piece in &skeleton.pieces {
            self.points(&piece.core);
            self.points(&piece.plus);
            self.points(&piece.minus);
            match piece.attach {
                None => self.bool(false),
                Some(a) => {
                    self.bool(true);
                    self.u64(a.piece as u64);
                    self.u64(a.node as u64);
                }
            }
        }
    }

    fn finish(mut self) -> FrameKey {
        self.hasher.update(&self.buffer);
        FrameKey(self.hasher.finalize().into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sheet(text: &str) -> Sheet {
        let checked = crate::check("k.dope", text);
        checked.sheet.unwrap_or_else(|| panic!("{:?}", checked.diagnostics))
    }

    const BALL: &str = r#"film "k" { size 64 x 48 rate 24 frames 6 background #fff }
drawing a { stroke (10,10) (20,20) width 3 color #000 }
drawing b { stroke (30,10) (40,20) width 3 color #000 }
cel ball {
  key 0 a hold
  key 2 a
  key 4 b
}
"#;

    fn png(sheet: &Sheet, n: u32) -> FrameKey {
        default_key(sheet, n)
    }

    #[test]
    fn a_key_is_64_hex_digits_and_reads_back() {
        let s = sheet(BALL);
        let key = png(&s, 0);
        let text = key.to_string();
        assert_eq!(text.len(), 64);
        assert_eq!(text.parse::<FrameKey>(), Ok(key));
        assert!("xyz".parse::<FrameKey>().is_err());
        assert!("g".repeat(64).parse::<FrameKey>().is_err());
    }

    #[test]
    fn equal_pictures_have_equal_keys_and_other_pictures_other_keys() {
        let s = sheet(BALL);
        // Frames 0, 1 and 2 hold drawing `a`; frame 3 is on the way to `b`.
        assert_eq!(png(&s, 0), png(&s, 1));
        assert_eq!(png(&s, 1), png(&s, 2));
        assert_ne!(png(&s, 2), png(&s, 3));
        assert_ne!(png(&s, 3), png(&s, 4));
    }

    #[test]
    fn comments_layout_and_names_change_no_key() {
        let a = sheet(BALL);
        let renamed = BALL
            .replace(" a ", " first ")
            .replace(" a}", " first}")
            .replace("key 2 a", "key 2 first");
        let b = sheet(&format!("// a comment\n\n{renamed}"));
        for n in 0..6 {
            assert_eq!(png(&a, n), png(&b, n), "frame {n}");
        }
    }

    #[test]
    fn every_output_setting_is_in_the_key() {
        let s = sheet(BALL);
        let f = frame::frame(&s, 0);
        let file = |format, pass, settings| Output::File { format, pass, settings };
        let base = Settings::default();
        let exr_layers = |names: &str| {
            let layers = Layers::parse(names, &s).unwrap();
            file(Format::Exr, Pass::Composite, Settings { layers, ..base.clone() })
        };
        let key = |output| frame_key(&s, &f, output);
        // The default settings but one, for a composite of `format`.
        let but = |format, settings: Settings| key(file(format, Pass::Composite, settings));
        let keys = [
            key(file(Format::Png, Pass::Composite, base.clone())),
            key(file(Format::Png, Pass::Lines, base.clone())),
            key(file(Format::Svg, Pass::Composite, base.clone())),
            key(file(Format::Exr, Pass::Composite, base.clone())),
            but(
                Format::Png,
                Settings {
                    png: PngCompression::Best,
                    ..base.clone()
                },
            ),
            but(
                Format::Png,
                Settings {
                    raster: Raster::TinySkia,
                    ..base.clone()
                },
            ),
            but(
                Format::Exr,
                Settings {
                    float: true,
                    ..base.clone()
                },
            ),
            but(
                Format::Exr,
                Settings {
                    layers: Layers::all(&s),
                    ..base.clone()
                },
            ),
            but(
                Format::Exr,
                Settings {
                    exr: ExrCompression::None,
                    ..base.clone()
                },
            ),
            key(exr_layers("lines")),
            key(exr_layers("cels")),
            key(exr_layers("composite,cels")),
            key(Output::Pixels {
                pass: Pass::Composite,
                raster: Raster::Vello,
            }),
        ];
        // `--layers composite` writes what no `--layers` writes, and the order of the names is no
        // part of the choice.
        assert_eq!(
            key(exr_layers("composite")),
            key(file(Format::Exr, Pass::Composite, base.clone()))
        );
        assert_eq!(
            key(exr_layers("cels,composite, cels")),
            key(exr_layers("composite,cels"))
        );
        for (i, a) in keys.iter().enumerate() {
            for b in &keys[i + 1..] {
                assert_ne!(a, b);
            }
        }
        let mut transparent = f.clone();
        transparent.background = None;
        assert_ne!(
            png(&s, 0),
            frame_key(&s, &transparent, file(Format::Png, Pass::Composite, base.clone()))
        );
    }

    #[test]
    fn an_onion_key_is_its_frames_in_order() {
        let s = sheet(BALL);
        let key = onion_key(&s, &[0, 2, 4]);
        assert_eq!(key, onion_key(&s, &[0, 2, 4]));
        assert_ne!(key, onion_key(&s, &[0, 2, 3]));
        assert_ne!(key, onion_key(&s, &[2, 0, 4]));
        assert_ne!(key, png(&s, 2));
    }

    #[test]
    fn exr_frames_are_keyed_by_their_number() {
        let s = sheet(BALL);
        let exr = |n| {
            let output = Output::File {
                format: Format::Exr,
                pass: Pass::Composite,
                settings: Settings::default(),
            };
            frame_key(&s, &frame::frame(&s, n), output)
        };
        // Held, yet each EXR header holds its own frame number.
        assert_ne!(exr(0), exr(1));
    }
}
