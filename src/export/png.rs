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
        return encode_rgba_fast(pixmap, out);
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
        return encode_rgb_fast(pixmap, out);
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

/// [`encode_png_rgb`] at `Fast`, the film's default: the `Up` filter applied straight from the RGBA
/// rows while dropping alpha, one pass instead of a copy to RGB and the png crate's filter pass.
/// Four pixels equal to the four above them, most of a drawn frame, filter to zeros without
/// arithmetic.
fn encode_rgb_fast(pixmap: &Pixmap, out: &mut Vec<u8>) -> Result<(), png::EncodingError> {
    let rgba = pixmap.data();
    let stride = pixmap.width() as usize * 4;
    let zeros = vec![0u8; stride];
    let filter = |y: usize, line: &mut [u8]| {
        let above = if y == 0 {
            &zeros[..]
        } else {
            &rgba[(y - 1) * stride..y * stride]
        };
        up_rgb(&rgba[y * stride..(y + 1) * stride], above, line);
    };
    encode_up_fast(pixmap, png::ColorType::Rgb, 3, out, filter, || rgb(pixmap))
}

/// [`encode_png`] at `Fast` (transparent films, `--transparent`, cels alone): each row made straight
/// into a buffer kept between rows and `Up`-filtered against the straight row above, without a whole
/// straight copy of the frame.
fn encode_rgba_fast(pixmap: &Pixmap, out: &mut Vec<u8>) -> Result<(), png::EncodingError> {
    let width = pixmap.width() as usize;
    let (mut row, mut above) = (vec![0u8; width * 4], vec![0u8; width * 4]);
    let filter = |y: usize, line: &mut [u8]| {
        let pixels = &pixmap.pixels()[y * width..(y + 1) * width];
        for (to, p) in row.chunks_exact_mut(4).zip(pixels) {
            to.copy_from_slice(&straight(*p));
        }
        for ((f, r), a) in line.iter_mut().zip(&row).zip(&above) {
            *f = r.wrapping_sub(*a);
        }
        std::mem::swap(&mut row, &mut above);
    };
    let raw = || {
        let mut rows = Vec::new();
        straight_rgba(pixmap, &mut rows);
        rows
    };
    encode_up_fast(pixmap, png::ColorType::Rgba, 4, out, filter, raw)
}

/// What the png crate writes at `Fast` (`encode_rows`), with the filtering done by the caller:
/// `filter(y, line)` writes row `y` (rows in order) filtered with `Up` into `line`, the header and
/// the chunks are the png crate's, the rows are deflated by fdeflate one at a time, and where that
/// would be larger than storing, the rows from `raw` are stored as the png crate does. Unit tests
/// hold the bytes equal to `encode_rows`'s.
fn encode_up_fast(
    pixmap: &Pixmap,
    color: png::ColorType,
    channels: usize,
    out: &mut Vec<u8>,
    mut filter: impl FnMut(usize, &mut [u8]),
    raw: impl FnOnce() -> Vec<u8>,
) -> Result<(), png::EncodingError> {
    let (width, height) = (pixmap.width() as usize, pixmap.height() as usize);
    let mut encoder = png::Encoder::new(&mut *out, pixmap.width(), pixmap.height());
    encoder.set_color(color);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    let row = width * channels;
    let mut compressor = fdeflate::Compressor::new(std::io::Cursor::new(Vec::new()))?;
    let mut line = vec![0u8; 1 + row];
    line[0] = 2; // the Up filter
    for y in 0..height {
        filter(y, &mut line[1..]);
        compressor.write_data(&line)?;
    }
    let mut zlib = compressor.finish()?.into_inner();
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

/// One row filtered with PNG's `Up` (each byte minus the byte above it) as RGB, from RGBA rows.
fn up_rgb(row: &[u8], above: &[u8], out: &mut [u8]) {
    let (rows, row_rest) = row.as_chunks::<16>();
    let (aboves, above_rest) = above.as_chunks::<16>();
    let (outs, out_rest) = out.as_chunks_mut::<12>();
    for ((o, r), a) in outs.iter_mut().zip(rows).zip(aboves) {
        if r == a {
            *o = [0; 12];
        } else {
            let d: [u8; 16] = std::array::from_fn(|i| r[i].wrapping_sub(a[i]));
            *o = [
                d[0], d[1], d[2], d[4], d[5], d[6], d[8], d[9], d[10], d[12], d[13], d[14],
            ];
        }
    }
    for ((o, r), a) in out_rest
        .chunks_exact_mut(3)
        .zip(row_rest.chunks_exact(4))
        .zip(above_rest.chunks_exact(4))
    {
        for i in 0..3 {
            o[i] = r[i].wrapping_sub(a[i]);
        }
    }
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
mod fast_rgb_tests {
    use super::*;

    /// The png crate's own bytes for rows of `color` samples at `Fast`.
    fn reference(p: &Pixmap, color: png::ColorType, rows: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        encode_rows(p.width(), p.height(), color, rows, PngCompression::Fast, &mut out).unwrap();
        out
    }

    /// Both fused encoders write the bytes the png crate writes from RGB rows (opaque frames) and from
    /// straight RGBA rows (transparent ones) at `Fast`, on 300 random pixmaps each: widths with and
    /// without pixels left over after the four-pixel chunks, rows equal to the row above and rows that
    /// differ, empty, opaque and partly covered pixels.
    #[test]
    fn fast_encoders_write_the_png_crate_s_bytes() {
        for p in super::super::test_pixmaps(300, true) {
            let mut fast = Vec::new();
            encode_png_rgb(&p, PngCompression::Fast, &mut fast).unwrap();
            let rgb: Vec<u8> = p.data().chunks_exact(4).flat_map(|c| [c[0], c[1], c[2]]).collect();
            assert_eq!(
                fast,
                reference(&p, png::ColorType::Rgb, &rgb),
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
            let want = reference(&p, png::ColorType::Rgba, &straight);
            assert_eq!(fast, want, "RGBA {}x{}", p.width(), p.height());
        }
    }
}
