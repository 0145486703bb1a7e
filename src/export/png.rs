//! PNG files: 8-bit RGBA with straight alpha. The one PNG encoder (frames, sheets, goldens, diff
//! images) and the one un-premultiply every 8-bit output shares.

use tiny_skia::Pixmap;

/// How hard the PNG encoder works.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PngCompression {
    /// fdeflate's fast mode with the `Up` filter: about 10x faster than `default`, files ~1.5-2x larger.
    #[default]
    Fast,
    /// zlib level 6 with adaptive filtering.
    Default,
    /// zlib level 9 with adaptive filtering: the smallest files (golden references use it).
    Best,
}

/// A premultiplied pixmap's pixels as straight RGBA bytes, into `out` (cleared first).
pub fn straight_rgba(pixmap: &Pixmap, out: &mut Vec<u8>) {
    out.clear();
    out.extend(pixmap.pixels().iter().flat_map(|p| {
        let c = p.demultiply();
        [c.red(), c.green(), c.blue(), c.alpha()]
    }));
}

/// Encodes a premultiplied pixmap as an 8-bit RGBA PNG with straight alpha.
pub fn encode_png(pixmap: &Pixmap, compression: PngCompression, out: &mut Vec<u8>) -> Result<(), png::EncodingError> {
    let opaque = pixmap.pixels().iter().all(|p| p.alpha() == 255);
    let mut straight = Vec::new();
    // Opaque premultiplied pixels are already straight; others are divided by their alpha.
    let data: &[u8] = if opaque {
        pixmap.data()
    } else {
        straight_rgba(pixmap, &mut straight);
        &straight
    };
    encode_rgba(pixmap.width(), pixmap.height(), data, compression, out)
}

/// Encodes straight 8-bit RGBA rows (`width * height * 4` bytes) as a PNG.
pub fn encode_rgba(
    width: u32,
    height: u32,
    rgba: &[u8],
    compression: PngCompression,
    out: &mut Vec<u8>,
) -> Result<(), png::EncodingError> {
    let mut encoder = png::Encoder::new(&mut *out, width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    match compression {
        PngCompression::Fast => {
            encoder.set_compression(png::Compression::Fast);
            encoder.set_filter(png::Filter::Up);
        }
        PngCompression::Default => encoder.set_compression(png::Compression::Balanced),
        PngCompression::Best => encoder.set_compression(png::Compression::High),
    }
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgba)?;
    writer.finish()
}
