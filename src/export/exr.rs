//! OpenEXR frames: linear light, premultiplied alpha, half (or f32) floats, ZIP, layers.

use super::rational_rate;
use tiny_skia::Pixmap;

/// One image of an EXR file: its channel-name prefix (empty for the main RGBA) and its pixels.
pub struct ExrLayer<'a> {
    pub prefix: String,
    pub pixmap: &'a Pixmap,
}

/// The sRGB transfer function inverted: 8-bit sRGB value → linear light, as f32 and as the half float
/// of that f32 (made once).
fn srgb_to_linear() -> &'static ([f32; 256], [exr::prelude::f16; 256]) {
    static TABLES: std::sync::OnceLock<([f32; 256], [exr::prelude::f16; 256])> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        let mut t = [0.0; 256];
        for (i, v) in t.iter_mut().enumerate() {
            let c = i as f64 / 255.0;
            *v = if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            } as f32;
        }
        (t, t.map(exr::prelude::f16::from_f32))
    })
}

/// A pixmap's pixels in linear light with premultiplied alpha, as four planes R, G, B, A.
pub fn linear_premultiplied(pixmap: &Pixmap) -> [Vec<f32>; 4] {
    planes(pixmap, |v| v, |c, a| c * a)
}

/// [`linear_premultiplied`] as half floats: the same values rounded once, opaque pixels (most of a
/// film) straight from a table.
fn linear_premultiplied_f16(pixmap: &Pixmap) -> [Vec<exr::prelude::f16>; 4] {
    let (_, half) = srgb_to_linear();
    let one = exr::prelude::f16::from_f32(1.0);
    let n = pixmap.pixels().len();
    let mut planes: [Vec<exr::prelude::f16>; 4] = std::array::from_fn(|_| Vec::with_capacity(n));
    let (lut, _) = srgb_to_linear();
    let zero = exr::prelude::f16::ZERO;
    for p in pixmap.pixels() {
        if p.alpha() == 255 {
            planes[0].push(half[usize::from(p.red())]);
            planes[1].push(half[usize::from(p.green())]);
            planes[2].push(half[usize::from(p.blue())]);
            planes[3].push(one);
        } else if p.alpha() == 0 {
            // Empty pixels, most of a cel's layer: premultiplied, all four samples are zero.
            for plane in &mut planes {
                plane.push(zero);
            }
        } else {
            let c = p.demultiply();
            let a = f32::from(c.alpha()) / 255.0;
            let h = exr::prelude::f16::from_f32;
            planes[0].push(h(lut[usize::from(c.red())] * a));
            planes[1].push(h(lut[usize::from(c.green())] * a));
            planes[2].push(h(lut[usize::from(c.blue())] * a));
            planes[3].push(h(a));
        }
    }
    planes
}

/// The four planes of a pixmap, each sample `premultiply(table value, alpha)`, opaque pixels through
/// `opaque` alone.
fn planes(pixmap: &Pixmap, opaque: impl Fn(f32) -> f32, premultiply: impl Fn(f32, f32) -> f32) -> [Vec<f32>; 4] {
    let (lut, _) = srgb_to_linear();
    let n = pixmap.pixels().len();
    let mut planes: [Vec<f32>; 4] = std::array::from_fn(|_| Vec::with_capacity(n));
    for p in pixmap.pixels() {
        if p.alpha() == 255 {
            planes[0].push(opaque(lut[usize::from(p.red())]));
            planes[1].push(opaque(lut[usize::from(p.green())]));
            planes[2].push(opaque(lut[usize::from(p.blue())]));
            planes[3].push(1.0);
        } else if p.alpha() == 0 {
            for plane in &mut planes {
                plane.push(0.0);
            }
        } else {
            let c = p.demultiply();
            let a = f32::from(c.alpha()) / 255.0;
            planes[0].push(premultiply(lut[usize::from(c.red())], a));
            planes[1].push(premultiply(lut[usize::from(c.green())], a));
            planes[2].push(premultiply(lut[usize::from(c.blue())], a));
            planes[3].push(a);
        }
    }
    planes
}

/// Encodes images as one OpenEXR file: linear-light values (the sRGB colours decoded), premultiplied
/// alpha, half floats (or f32 with `float`), ZIP compression, one scan-line part whose channels are
/// `R G B A` for the first image and `PREFIX.R …` for the others (the layer naming Nuke, Blender and
/// DaVinci Resolve read). The header holds the frame rate (`framesPerSecond`), the frame number
/// (`frameNumber`) and, for integer rates up to 30, a SMPTE time code.
pub fn encode_exr(layers: &[ExrLayer<'_>], rate: f64, frame: u32, float: bool) -> Result<Vec<u8>, String> {
    encode_exr_with(layers, rate, frame, float, ExrCompression::Zip)
}

/// The compressions OpenEXR files can use, as the exr crate writes them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ExrCompression {
    /// Uncompressed: the largest files, the least work.
    None,
    /// Run-length encoding: fast, good for flat colour.
    Rle,
    /// Deflate per scan line (ZIPS).
    Zips,
    /// Deflate per 16 scan lines (ZIP): lossless, read by every compositor; the default.
    #[default]
    Zip,
    /// Wavelet, lossless, good for grainy images.
    Piz,
    /// Lossy for 32-bit floats (24-bit), lossless for halves.
    Pxr24,
    /// Lossy, fixed rate, for half floats.
    B44,
    /// B44 with flat areas smaller.
    B44a,
}

impl ExrCompression {
    fn exr(self) -> exr::prelude::Compression {
        use exr::prelude::Compression as C;
        match self {
            ExrCompression::None => C::Uncompressed,
            ExrCompression::Rle => C::RLE,
            ExrCompression::Zips => C::ZIP1,
            ExrCompression::Zip => C::ZIP16,
            ExrCompression::Piz => C::PIZ,
            ExrCompression::Pxr24 => C::PXR24,
            ExrCompression::B44 => C::B44,
            ExrCompression::B44a => C::B44A,
        }
    }
}

/// [`encode_exr`] with a chosen compression.
pub fn encode_exr_with(
    layers: &[ExrLayer<'_>],
    rate: f64,
    frame: u32,
    float: bool,
    compression: ExrCompression,
) -> Result<Vec<u8>, String> {
    use exr::prelude::*;
    let first = layers.first().ok_or("no image to write")?;
    let (w, h) = (first.pixmap.width() as usize, first.pixmap.height() as usize);
    let mut channels: Vec<AnyChannel<FlatSamples>> = Vec::new();
    for layer in layers {
        let samples: Vec<FlatSamples> = if float {
            linear_premultiplied(layer.pixmap)
                .into_iter()
                .map(FlatSamples::F32)
                .collect()
        } else {
            linear_premultiplied_f16(layer.pixmap)
                .into_iter()
                .map(FlatSamples::F16)
                .collect()
        };
        for (name, samples) in ["R", "G", "B", "A"].iter().zip(samples) {
            let full = if layer.prefix.is_empty() {
                name.to_string()
            } else {
                format!("{}.{name}", layer.prefix)
            };
            channels.push(AnyChannel::new(full.as_str(), samples));
        }
    }
    let mut attributes = LayerAttributes {
        // Rates are at most 1000 frames/s (checked in `sheet`), so both parts fit EXR's i32/u32.
        frames_per_second: Some({
            let (num, den) = rational_rate(rate);
            (num as i32, den as u32)
        }),
        software_name: Some(Text::from("inbetween")),
        ..LayerAttributes::default()
    };
    attributes.other.insert(
        Text::from("frameNumber"),
        exr::meta::attribute::AttributeValue::I32(frame as i32),
    );
    let encoding = Encoding {
        compression: compression.exr(),
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let layer = Layer::new((w, h), attributes, encoding, AnyChannels::sort(channels.into()));
    let mut image = Image::from_layer(layer);
    if (rate - rate.round()).abs() < 1e-9 && (1.0..=30.0).contains(&rate) {
        let fps = rate.round() as u32;
        let seconds = frame / fps;
        image.attributes.time_code = Some(exr::meta::attribute::TimeCode {
            hours: ((seconds / 3600) % 24) as u8,
            minutes: ((seconds / 60) % 60) as u8,
            seconds: (seconds % 60) as u8,
            frame: (frame % fps) as u8,
            drop_frame: false,
            color_frame: false,
            field_phase: false,
            binary_group_flags: [false; 3],
            binary_groups: [0; 8],
        });
    }
    let mut out = std::io::Cursor::new(Vec::new());
    image.write().to_buffered(&mut out).map_err(|e| e.to_string())?;
    Ok(out.into_inner())
}
