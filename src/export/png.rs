//! PNG files: 8-bit RGBA with straight alpha. The one PNG encoder (frames, sheets, goldens, diff
//! images) and the one un-premultiply every 8-bit output shares.

use tiny_skia::Pixmap;

/// How hard the PNG encoder works.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PngCompression {
    /// fdeflate's fast mode with the `Up` filter: about 10x faster than `default`, files ~1.5-2x larger.
    #[default]
    Fast,
    /// zlib level 6 with adaptive (minimum-sum) filtering.
    Default,
    /// The smallest of [`BEST_CANDIDATES`], `Default`'s settings among them, so never larger than
    /// `Default`: about 8x its time. Golden references, sheets and report images use it.
    Best,
}

/// What `Best` tries, in order (the first of equal sizes wins, so the bytes are deterministic): zlib
/// 6 and 9 with each of the filters that win on drawn frames. One setting is not enough: the png
/// crate's `Compression::High` (zlib 9, adaptive) is larger than `Balanced` (zlib 6, adaptive) on
/// every frame of the reference film (97 289 against 94 896 bytes on frame 72), because
/// miniz_oxide's level 9 does not always compress better than 6, and `Up` or minimum-entropy
/// filtering beat minimum-sum on flat colour and anti-aliased edges.
const BEST_CANDIDATES: [(u8, png::Filter); 8] = [
    (6, png::Filter::Adaptive),
    (6, png::Filter::MinEntropy),
    (6, png::Filter::Up),
    (6, png::Filter::Paeth),
    (9, png::Filter::Adaptive),
    (9, png::Filter::MinEntropy),
    (9, png::Filter::Up),
    (9, png::Filter::Paeth),
];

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

/// Encodes an opaque pixmap as an 8-bit RGB PNG: a quarter less data to filter and deflate than RGBA,
/// and what Blender and ffmpeg write for opaque frames. Alpha is dropped: the caller knows the frame is
/// opaque (an opaque background under everything).
pub fn encode_png_rgb(
    pixmap: &Pixmap,
    compression: PngCompression,
    out: &mut Vec<u8>,
) -> Result<(), png::EncodingError> {
    thread_local! {
        /// Each worker's RGB rows, kept from frame to frame: a film's frames share one size, so the
        /// buffer is allocated and zeroed once, not per frame.
        static RGB: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    RGB.with_borrow_mut(|rgb| {
        let rgba = pixmap.data();
        let pixels = rgba.len() / 4;
        rgb.resize(pixels * 3, 0);
        // Four pixels at a time through fixed-size arrays, so the copy compiles to shuffles rather
        // than a call per pixel; then the pixels left over.
        let (from, from_rest) = rgba.as_chunks::<16>();
        let (to, to_rest) = rgb.as_chunks_mut::<12>();
        for (t, f) in to.iter_mut().zip(from) {
            *t = [
                f[0], f[1], f[2], f[4], f[5], f[6], f[8], f[9], f[10], f[12], f[13], f[14],
            ];
        }
        for (t, f) in to_rest.chunks_exact_mut(3).zip(from_rest.chunks_exact(4)) {
            t.copy_from_slice(&f[..3]);
        }
        encode_rows(
            pixmap.width(),
            pixmap.height(),
            png::ColorType::Rgb,
            rgb,
            compression,
            out,
        )
    })
}

/// Encodes straight 8-bit RGBA rows (`width * height * 4` bytes) as a PNG.
pub fn encode_rgba(
    width: u32,
    height: u32,
    rgba: &[u8],
    compression: PngCompression,
    out: &mut Vec<u8>,
) -> Result<(), png::EncodingError> {
    encode_rows(width, height, png::ColorType::Rgba, rgba, compression, out)
}

/// Encodes 8-bit rows of `color` samples as a PNG at the given effort.
fn encode_rows(
    width: u32,
    height: u32,
    color: png::ColorType,
    rgba: &[u8],
    compression: PngCompression,
    out: &mut Vec<u8>,
) -> Result<(), png::EncodingError> {
    let encode = |out: &mut Vec<u8>, deflate: png::DeflateCompression, filter: png::Filter| {
        let mut encoder = png::Encoder::new(out, width, height);
        encoder.set_color(color);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_deflate_compression(deflate);
        encoder.set_filter(filter);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(rgba)?;
        writer.finish()
    };
    match compression {
        PngCompression::Fast => encode(out, png::DeflateCompression::FdeflateUltraFast, png::Filter::Up),
        PngCompression::Default => encode(out, png::DeflateCompression::Level(6), png::Filter::Adaptive),
        PngCompression::Best => {
            let mut smallest: Option<Vec<u8>> = None;
            for (level, filter) in BEST_CANDIDATES {
                let mut candidate = Vec::new();
                encode(&mut candidate, png::DeflateCompression::Level(level), filter)?;
                if smallest.as_ref().is_none_or(|s| candidate.len() < s.len()) {
                    smallest = Some(candidate);
                }
            }
            out.extend_from_slice(&smallest.expect("at least one candidate"));
            Ok(())
        }
    }
}
