//! OpenEXR frames: linear light, premultiplied alpha, half (or f32) floats, ZIP, layers.

use super::rational_rate;
use tiny_skia::Pixmap;

/// One image of an EXR file: its channel-name prefix (empty for the main RGBA) and its pixels.
pub struct ExrLayer<'a> {
    pub prefix: String,
    pub pixmap: &'a Pixmap,
}

/// The sRGB transfer function inverted: 8-bit sRGB value → linear light.
fn srgb_to_linear_table() -> [f32; 256] {
    let mut t = [0.0; 256];
    for (i, v) in t.iter_mut().enumerate() {
        let c = i as f64 / 255.0;
        *v = if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        } as f32;
    }
    t
}

/// A pixmap's pixels in linear light with premultiplied alpha, as four planes R, G, B, A.
pub fn linear_premultiplied(pixmap: &Pixmap) -> [Vec<f32>; 4] {
    let lut = srgb_to_linear_table();
    let n = pixmap.pixels().len();
    let mut planes = [
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    ];
    for p in pixmap.pixels() {
        let c = p.demultiply();
        let a = f32::from(c.alpha()) / 255.0;
        planes[0].push(lut[usize::from(c.red())] * a);
        planes[1].push(lut[usize::from(c.green())] * a);
        planes[2].push(lut[usize::from(c.blue())] * a);
        planes[3].push(a);
    }
    planes
}

/// Encodes images as one OpenEXR file: linear-light values (the sRGB colours decoded), premultiplied
/// alpha, half floats (or f32 with `float`), ZIP compression, one scan-line part whose channels are
/// `R G B A` for the first image and `PREFIX.R …` for the others (the layer naming Nuke, Blender and
/// DaVinci Resolve read). The header holds the frame rate (`framesPerSecond`), the frame number
/// (`frameNumber`) and, for integer rates up to 30, a SMPTE time code.
pub fn encode_exr(layers: &[ExrLayer<'_>], rate: f64, frame: u32, float: bool) -> Result<Vec<u8>, String> {
    use exr::prelude::*;
    let first = layers.first().ok_or("no image to write")?;
    let (w, h) = (first.pixmap.width() as usize, first.pixmap.height() as usize);
    let mut channels: Vec<AnyChannel<FlatSamples>> = Vec::new();
    for layer in layers {
        let planes = linear_premultiplied(layer.pixmap);
        for (name, values) in ["R", "G", "B", "A"].iter().zip(planes) {
            let full = if layer.prefix.is_empty() {
                name.to_string()
            } else {
                format!("{}.{name}", layer.prefix)
            };
            let samples = if float {
                FlatSamples::F32(values)
            } else {
                FlatSamples::F16(values.into_iter().map(f16::from_f32).collect())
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
        compression: Compression::ZIP16,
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
