//! PNG files: 8-bit RGB for opaque frames, RGBA with straight alpha otherwise. The one PNG encoder
//! (frames, sheets, goldens, diff images) and the one un-premultiply every 8-bit output shares.

use crate::paint::Word;
use tiny_skia::Pixmap;

/// How hard the PNG encoder works.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PngCompression {
    /// Frames: rows filtered with `Sub` and deflated straight from runs of equal pixels
    /// ([`super::zlib_runs`]), about 10x faster than `default` for files ~5 % larger (127 against 121
    /// KiB on reference frame 72). Other images (rows given as bytes): fdeflate with the `Up` filter.
    #[default]
    Fast,
    /// zlib level 6 with adaptive (minimum-sum) filtering.
    Default,
    /// The smallest of [`BEST_CANDIDATES`], `Default`'s settings among them, so never larger than
    /// `Default`: about 8x its time. Golden references, sheets and report images use it.
    Best,
}

impl PngCompression {
    /// Each level by its word (`--png-compression`), with a line of help.
    pub const WORDS: &'static [Word<PngCompression>] = &[
        (
            "fast",
            PngCompression::Fast,
            Some("deflated from runs of equal pixels, fastest (default)"),
        ),
        (
            "default",
            PngCompression::Default,
            Some("zlib level 6, adaptive filters"),
        ),
        (
            "best",
            PngCompression::Best,
            Some("the smallest of zlib levels 6 and 9 with four filters each: about 8x default's time"),
        ),
    ];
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
    out.extend(pixmap.pixels().iter().flat_map(|p| straight(*p)));
}

/// One premultiplied pixel as straight RGBA: what `demultiply` gives, with the division left out for
/// opaque pixels and empty ones (a valid premultiplied pixel with alpha 0 has no colour).
fn straight(p: tiny_skia::PremultipliedColorU8) -> [u8; 4] {
    match p.alpha() {
        255 => [p.red(), p.green(), p.blue(), 255],
        0 if u32::from(p.red()) + u32::from(p.green()) + u32::from(p.blue()) == 0 => [0; 4],
        _ => {
            let c = p.demultiply();
            [c.red(), c.green(), c.blue(), c.alpha()]
        }
    }
}

/// An opaque pixmap's pixels as RGB bytes (alpha dropped).
fn rgb(pixmap: &Pixmap) -> Vec<u8> {
    pixmap.data().chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect()
}

/// Encodes a premultiplied pixmap as an 8-bit RGBA PNG with straight alpha.
pub fn encode_png(pixmap: &Pixmap, compression: PngCompression, out: &mut Vec<u8>) -> Result<(), png::EncodingError> {
    if compression == PngCompression::Fast {
        return encode_runs_fast(pixmap, 4, out, || {
            let mut rows = Vec::new();
            straight_rgba(pixmap, &mut rows);
            rows
        });
    }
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
    if compression == PngCompression::Fast {
        return encode_runs_fast(pixmap, 3, out, || rgb(pixmap));
    }
    encode_rows(
        pixmap.width(),
        pixmap.height(),
        png::ColorType::Rgb,
        &rgb(pixmap),
        compression,
        out,
    )
}

/// [`encode_png_rgb`] (`channels` 3, alpha dropped) or [`encode_png`] (4, straight alpha) at `Fast`,
/// the film's default, from runs of equal pixels: every row is filtered with `Sub` (each byte minus
/// the same byte of the pixel before it), so a run is its first pixel's differences and then zeros,
/// which [`super::zlib_runs::RunDeflater`] codes as literals and matches with Huffman codes made for
/// the frame, without the filtered rows ever being laid out. Where that would be larger than storing
/// (noise), the rows from `raw` are stored. The png crate writes the header and chunks; the tests
/// decode every case with it.
fn encode_runs_fast(
    pixmap: &Pixmap,
    channels: usize,
    out: &mut Vec<u8>,
    raw: impl FnOnce() -> Vec<u8>,
) -> Result<(), png::EncodingError> {
    let (width, height) = (pixmap.width() as usize, pixmap.height() as usize);
    let mut encoder = png::Encoder::new(&mut *out, pixmap.width(), pixmap.height());
    encoder.set_color(if channels == 3 {
        png::ColorType::Rgb
    } else {
        png::ColorType::Rgba
    });
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    let mut deflater = super::zlib_runs::RunDeflater::new();
    for y in 0..height {
        deflater.push(1, 1); // the Sub filter
        let pixels = &pixmap.pixels()[y * width..(y + 1) * width];
        let mut before = [0u8; 4];
        super::runs::pixel_runs(pixels, |x, end, p| {
            let now = if channels == 3 {
                [p.red(), p.green(), p.blue(), 0]
            } else {
                straight(p)
            };
            for c in 0..channels {
                deflater.push(now[c].wrapping_sub(before[c]), 1);
            }
            deflater.push(0, channels * (end - x - 1));
            before = now;
        });
    }
    let row = width * channels;
    let mut zlib = deflater.finish().to_vec();
    if zlib.len() > fdeflate::StoredOnlyCompressor::<()>::compressed_size((1 + row) * height) {
        let mut stored = fdeflate::StoredOnlyCompressor::new(std::io::Cursor::new(Vec::new()))?;
        for raw_row in raw().chunks_exact(row) {
            stored.write_data(&[0])?;
            stored.write_data(raw_row)?;
        }
        zlib = stored.finish()?.into_inner();
    }
    for chunk in zlib.chunks(u32::MAX as usize >> 1) {
        writer.write_chunk(png::chunk::IDAT, chunk)?;
    }
    writer.finish()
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

#[cfg(test)]
mod fast_tests {
    use super::*;

    /// What the png crate decodes from a file: its colour type and its rows.
    fn decode(bytes: &[u8]) -> (png::ColorType, Vec<u8>) {
        let mut reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().unwrap();
        let mut rows = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut rows).unwrap();
        rows.truncate(info.buffer_size());
        (info.color_type, rows)
    }

    /// The files written from runs decode (with the png crate) to exactly the RGB rows of opaque
    /// pixmaps and the straight RGBA rows of transparent ones, on 300 random pixmaps each: widths of
    /// every kind, runs of equal pixels and single pixels, empty, opaque and partly covered pixels.
    #[test]
    fn fast_files_decode_to_their_pixels() {
        for p in super::super::test_pixmaps(300, true) {
            let mut fast = Vec::new();
            encode_png_rgb(&p, PngCompression::Fast, &mut fast).unwrap();
            assert_eq!(
                decode(&fast),
                (png::ColorType::Rgb, rgb(&p)),
                "RGB {}x{}",
                p.width(),
                p.height()
            );
        }
        for p in super::super::test_pixmaps(300, false) {
            let mut fast = Vec::new();
            encode_png(&p, PngCompression::Fast, &mut fast).unwrap();
            let mut straight = Vec::new();
            straight_rgba(&p, &mut straight);
            assert_eq!(
                decode(&fast),
                (png::ColorType::Rgba, straight),
                "RGBA {}x{}",
                p.width(),
                p.height()
            );
        }
    }

    /// Rows of noise decode (stored where runs cannot shrink them); a flat 1080p frame costs about
    /// three bits per 258 bytes.
    #[test]
    fn noise_is_stored_and_flat_colour_is_small() {
        let mut noise = Pixmap::new(7, 5).unwrap();
        let mut state = 3u32;
        for px in noise.pixels_mut() {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            let [r, g, b, _] = state.to_le_bytes();
            *px = tiny_skia::PremultipliedColorU8::from_rgba(r, g, b, 255).unwrap();
        }
        let mut out = Vec::new();
        encode_png_rgb(&noise, PngCompression::Fast, &mut out).unwrap();
        assert_eq!(decode(&out), (png::ColorType::Rgb, rgb(&noise)));
        let mut flat = Pixmap::new(1920, 1080).unwrap();
        flat.fill(tiny_skia::Color::from_rgba8(200, 120, 40, 255));
        out.clear();
        encode_png_rgb(&flat, PngCompression::Fast, &mut out).unwrap();
        assert!(out.len() < 12_000, "{} bytes", out.len());
        assert!(
            decode(&out) == (png::ColorType::Rgb, rgb(&flat)),
            "the flat frame decodes"
        );
    }
}
