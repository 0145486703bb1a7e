//! PNG files: 8-bit RGB for opaque frames, RGBA with straight alpha otherwise. The one PNG encoder
//! (frames, sheets, goldens, diff images) and the one un-premultiply every 8-bit output shares.

use super::zlib_runs::RunDeflater;
use crate::paint::Word;
use tiny_skia::Pixmap;

/// How hard the PNG encoder works.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PngCompression {
    /// Frames: each row filtered with `Sub`, `Up` or `Paeth` and deflated straight from runs of equal
    /// pixels ([`super::zlib_runs`]), 6–18x faster than `default` for files 0.99–1.14x its size by
    /// scene (README's Output section). Other images (rows given as bytes): fdeflate with the `Up` filter.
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
/// the film's default, from runs of equal pixels, without the filtered rows ever being laid out: each
/// row is filtered with whichever of `Sub`, `Up` and `Paeth` makes about the fewest literals, and
/// [`super::zlib_runs::RunDeflater`] codes those as literals and matches with Huffman codes made for
/// the frame, and with matches far back where a stretch of literals came before within 32 KiB (a
/// slanted edge's anti-aliasing again a row or a few rows down: what kept the files above
/// `default`'s). `Sub` (each byte minus the same byte of the pixel before it) makes a run of equal
/// pixels its first pixel's differences and then zeros; `Up` (minus the pixel above) makes every
/// stretch where the row is the row above zeros, and one where both rows hold one colour each the
/// same differences again and again, a pattern repeated by matches a pixel back; `Paeth` makes zeros
/// but where a run of either row begins, and there too where the row above's edges continue (see
/// [`paeth_residuals`]). Most rows of a flat film are the row above, or nearly: coded with `Sub` they
/// cost every run again, with `Up` or `Paeth` a few bytes. The filter is still chosen by literals
/// alone: weighing what each filter's bytes would match far back would run the matcher three times,
/// and the files are within 6 % of `default`'s without. Where the stream would be larger than
/// storing (noise), the rows from `raw` are stored. The png crate writes the header and chunks; the
/// tests decode every case with it.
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
    thread_local! {
        /// Each worker's deflater, kept from frame to frame so that its buffers (a 1080p frame's
        /// runs, symbols and hash chains, a few MiB) are allocated once, not for every frame.
        /// Nothing of one stream is read in the next (and it starts from `reset`), so the bytes do
        /// not depend on what a worker encoded before.
        static DEFLATER: std::cell::RefCell<RunDeflater> = std::cell::RefCell::new(RunDeflater::with_far_matches());
    }
    let mut zlib = DEFLATER.with_borrow_mut(|deflater| {
        deflater.reset();
        deflate_rows(pixmap, channels, deflater)
    });
    let row = width * channels;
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

/// A frame's rows filtered (each with `Sub`, `Up` or `Paeth`, [`encode_runs_fast`]) and deflated by
/// `deflater` from their runs: the zlib stream.
fn deflate_rows(pixmap: &Pixmap, channels: usize, deflater: &mut RunDeflater) -> Vec<u8> {
    let (width, height) = (pixmap.width() as usize, pixmap.height() as usize);
    // This row's runs and the row above's, as where each ends and its bytes (alpha dropped or
    // un-premultiplied once per run); the row above the first is empty, so it is always `Sub`. Ties
    // go to `Sub`, then `Up`: the choice depends only on the runs, so the bytes are the same anywhere.
    let (mut row, mut above): (Vec<Run>, Vec<Run>) = (Vec::new(), Vec::new());
    for y in 0..height {
        row.clear();
        let pixels = &pixmap.pixels()[y * width..(y + 1) * width];
        super::runs::pixel_runs(pixels, |_, end, p| {
            let now = if channels == 3 {
                [p.red(), p.green(), p.blue(), 0]
            } else {
                straight(p)
            };
            row.push((end, now));
        });
        let sub = sub_literals(&row, channels);
        let (up, paeth) = match above.is_empty() {
            true => (usize::MAX, usize::MAX),
            false => (
                up_literals(&row, &above, channels),
                paeth_literals(&row, &above, channels),
            ),
        };
        if paeth < up.min(sub) {
            deflater.push(4, 1); // the Paeth filter
            paeth_residuals(&row, &above, |len, residual| {
                for byte in &residual[..channels] {
                    deflater.push(*byte, 1);
                }
                deflater.push(0, channels * (len - 1));
            });
        } else if up < sub {
            deflater.push(2, 1); // the Up filter
            let mut pending = ([0u8; 4], 0);
            stretches(&row, &above, |len, now, then| {
                let difference = std::array::from_fn(|c| now[c].wrapping_sub(then[c]));
                if difference == pending.0 {
                    pending.1 += len;
                    return;
                }
                push_differences(deflater, pending, channels);
                pending = (difference, len);
            });
            push_differences(deflater, pending, channels);
        } else {
            deflater.push(1, 1); // the Sub filter
            let (mut before, mut x) = ([0u8; 4], 0);
            for &(end, now) in &row {
                for c in 0..channels {
                    deflater.push(now[c].wrapping_sub(before[c]), 1);
                }
                deflater.push(0, channels * (end - x - 1));
                (before, x) = (now, end);
            }
        }
        std::mem::swap(&mut row, &mut above);
    }
    deflater.finish().to_vec()
}

/// A run of a row: where it ends, and its pixel's bytes (alpha dropped or straight).
type Run = (usize, [u8; 4]);

/// A row against the row above, both as runs: `each(pixels, now, above)` for every stretch where
/// neither changes, left to right, with the bytes of the row's pixel and of the pixel above.
fn stretches(row: &[Run], above: &[Run], mut each: impl FnMut(usize, [u8; 4], [u8; 4])) {
    let (mut i, mut j, mut x) = (0, 0, 0);
    while i < row.len() && j < above.len() {
        let ((end, now), (end_above, then)) = (row[i], above[j]);
        let stop = end.min(end_above);
        each(stop - x, now, then);
        x = stop;
        i += usize::from(end == stop);
        j += usize::from(end_above == stop);
    }
}

/// What `Paeth` makes of a row, stretch by stretch ([`stretches`]): `each(pixels, residual)`, the
/// residual of the stretch's first pixel, every other pixel's being zero. Inside a stretch the pixel
/// to the left is the pixel itself and the pixels above and above-left are equal, so the predictor
/// (RFC 2083 §6.6: of left, above and above-left, the nearest to left + above - above-left) is the
/// pixel to the left: a row is zeros but where either row's runs begin.
fn paeth_residuals(row: &[Run], above: &[Run], mut each: impl FnMut(usize, [u8; 4])) {
    // Left of the row, the pixels are zero.
    let (mut left, mut above_left) = ([0u8; 4], [0u8; 4]);
    stretches(row, above, |len, now, then| {
        let residual = std::array::from_fn(|c| now[c].wrapping_sub(paeth(left[c], then[c], above_left[c])));
        each(len, residual);
        (left, above_left) = (now, then);
    });
}

/// The Paeth predictor of a byte from the bytes to its left (`a`), above (`b`) and above-left (`c`).
fn paeth(a: u8, b: u8, c: u8) -> u8 {
    let (ia, ib, ic) = (i16::from(a), i16::from(b), i16::from(c));
    let p = ia + ib - ic;
    let (pa, pb, pc) = ((p - ia).abs(), (p - ib).abs(), (p - ic).abs());
    if pa <= pb && pa <= pc {
        a
    } else if pb <= pc {
        b
    } else {
        c
    }
}

/// About how many literals a filter makes of a row, from its bytes as stretches (one pixel's bytes,
/// then zeros): the run coder writes a literal where a byte differs from the one before it, and a
/// byte like the one before continues that byte's run (coded by matches), so the count is the
/// row's changes of byte, its filter byte first.
struct Literals {
    literals: usize,
    last: u8,
}

impl Literals {
    fn new(filter: u8) -> Literals {
        Literals {
            literals: 1,
            last: filter,
        }
    }

    /// A stretch of `len` pixels: `first`'s bytes, then zeros.
    fn stretch(&mut self, first: &[u8], len: usize) {
        self.bytes(first);
        if len > 1 {
            self.bytes(&[0]);
        }
    }

    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.literals += usize::from(b != self.last);
            self.last = b;
        }
    }
}

/// About how many literals `Paeth` makes of a row ([`Literals`]).
fn paeth_literals(row: &[Run], above: &[Run], channels: usize) -> usize {
    let mut count = Literals::new(4);
    paeth_residuals(row, above, |len, residual| count.stretch(&residual[..channels], len));
    count.literals
}

/// About how many literals `Sub` makes of a row ([`Literals`]): each run's first pixel's
/// differences, then zeros. (The filters make about as many matches, one per 258 bytes of a run, so
/// they are left out.)
fn sub_literals(row: &[Run], channels: usize) -> usize {
    let (mut count, mut before) = (Literals::new(1), [0u8; 4]);
    let mut x = 0;
    for &(end, now) in row {
        let difference: [u8; 4] = std::array::from_fn(|c| now[c].wrapping_sub(before[c]));
        count.stretch(&difference[..channels], end - x);
        x = end;
        before = now;
    }
    count.literals
}

/// About how many literals `Up` makes of a row ([`Literals`]): zeros where it is the row above, and
/// for each other stretch one pixel's differences (repeated by matches a pixel back; stretches of
/// the same difference join).
fn up_literals(row: &[Run], above: &[Run], channels: usize) -> usize {
    let (mut count, mut last) = (Literals::new(2), None);
    stretches(row, above, |_, now, then| {
        let difference: [u8; 4] = std::array::from_fn(|c| now[c].wrapping_sub(then[c]));
        if last != Some(difference) {
            count.bytes(&difference[..channels]);
            last = Some(difference);
        }
    });
    count.literals
}

/// `pixels` pixels of one difference of an `Up` row: zeros as one run, other differences as a pattern
/// repeated.
fn push_differences(deflater: &mut RunDeflater, (difference, pixels): ([u8; 4], usize), channels: usize) {
    if difference == [0; 4] {
        deflater.push(0, channels * pixels);
    } else {
        deflater.push_pattern(&difference[..channels], pixels);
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

    /// The zlib stream of a file's IDAT chunks, inflated by zlib-rs (which checks its Adler-32).
    fn inflate_idat(file: &[u8]) -> Vec<u8> {
        let (mut at, mut zlib) = (8, Vec::new());
        while at + 12 <= file.len() {
            let n = u32::from_be_bytes(file[at..at + 4].try_into().unwrap()) as usize;
            if &file[at + 4..at + 8] == b"IDAT" {
                zlib.extend_from_slice(&file[at + 8..at + 8 + n]);
            }
            at += 12 + n;
        }
        let mut out = vec![0; 1 << 20];
        let (got, rc) = zlib_rs::decompress_slice(&mut out, &zlib, zlib_rs::InflateConfig::default());
        assert_eq!(rc, zlib_rs::ReturnCode::Ok, "zlib-rs inflates the stream");
        got.to_vec()
    }

    /// Pixmaps like a drawn film's: rows that are the row above, or the row above with a stretch
    /// changed (a new colour, a copy of the pixels either side, single pixels), on random pixmaps
    /// opaque and not, so that `Up` rows of every kind (zeros, one difference repeated, differences
    /// changing pixel by pixel), `Paeth` and `Sub` rows follow each other. Each decodes (png crate) to
    /// its pixels, zlib-rs inflates its stream, and every filter is used.
    #[test]
    fn rows_like_the_row_above_decode_to_their_pixels() {
        let mut next = super::super::xorshift(0x1234_5678);
        let mut filters = [0usize; 5];
        for (i, mut p) in super::super::test_pixmaps(400, false).into_iter().enumerate() {
            let opaque = i % 2 == 0;
            let w = p.width() as usize;
            for y in 1..p.height() as usize {
                if next().is_multiple_of(4) {
                    continue;
                }
                let (above, row) = p.pixels_mut()[(y - 1) * w..(y + 1) * w].split_at_mut(w);
                row.copy_from_slice(above);
                for _ in 0..next() % 3 {
                    let start = next() as usize % w;
                    let end = (start + 1 + next() as usize % 12).min(w);
                    let v = next();
                    let a = if opaque || v.is_multiple_of(3) {
                        255
                    } else {
                        (v >> 24) as u8
                    };
                    let c = |v: u32| (v as u8).min(a);
                    let colour = tiny_skia::PremultipliedColorU8::from_rgba(c(v), c(v >> 8), c(v >> 16), a).unwrap();
                    row[start..end].fill(colour);
                }
            }
            if opaque {
                for px in p.pixels_mut() {
                    let c = px.demultiply();
                    *px = tiny_skia::PremultipliedColorU8::from_rgba(c.red(), c.green(), c.blue(), 255).unwrap();
                }
            }
            let mut file = Vec::new();
            let (color, pixels) = if opaque {
                encode_png_rgb(&p, PngCompression::Fast, &mut file).unwrap();
                (png::ColorType::Rgb, rgb(&p))
            } else {
                encode_png(&p, PngCompression::Fast, &mut file).unwrap();
                let mut straight = Vec::new();
                straight_rgba(&p, &mut straight);
                (png::ColorType::Rgba, straight)
            };
            assert!(
                decode(&file) == (color, pixels),
                "pixmap {i} {}x{}",
                p.width(),
                p.height()
            );
            let rows = inflate_idat(&file);
            let stride = 1 + w * if opaque { 3 } else { 4 };
            assert_eq!(rows.len(), stride * p.height() as usize, "pixmap {i}");
            for row in rows.chunks_exact(stride) {
                filters[usize::from(row[0])] += 1;
            }
        }
        assert!(
            filters[1] > 100 && filters[2] > 100 && filters[4] > 100,
            "rows filtered Sub, Up and Paeth: {filters:?}"
        );
    }

    const SLOPES: [f32; 4] = [0.1, 0.37, 1.0, 2.6];

    /// Four strokes 2.5 pixels wide at `slope` (rise over run) across a 320 x 180 pixmap, over a
    /// flat colour or transparency.
    fn slanted(slope: f32, opaque: bool) -> Pixmap {
        let mut p = Pixmap::new(320, 180).unwrap();
        if opaque {
            p.fill(tiny_skia::Color::from_rgba8(246, 241, 231, 255));
        }
        let mut paint = tiny_skia::Paint::default();
        paint.set_color_rgba8(34, 34, 68, 255);
        let mut path = tiny_skia::PathBuilder::new();
        for k in 0..4 {
            let x = 20.0 + 70.0 * k as f32;
            path.move_to(x, 5.0);
            path.line_to(x + 170.0 / slope.max(1.0), 5.0 + 170.0 * slope.min(1.0));
        }
        let stroke = tiny_skia::Stroke {
            width: 2.5,
            ..Default::default()
        };
        p.stroke_path(
            &path.finish().unwrap(),
            &paint,
            &stroke,
            tiny_skia::Transform::identity(),
            None,
        );
        p
    }

    /// Slanted anti-aliased edges (strokes at a few angles over flat fills, opaque and on
    /// transparency), whose edge bytes come back rows apart: the files decode to their pixels and,
    /// with far matches for those repeats, stay within 10 % of `default`'s size (without them, 3 to 4
    /// times: a thin line on an empty frame is nearly all edge).
    #[test]
    fn slanted_edges_decode_and_stay_near_defaults_size() {
        for (i, slope) in SLOPES.into_iter().enumerate() {
            let opaque = i % 2 == 0;
            let p = slanted(slope, opaque);
            let (mut fast, mut default) = (Vec::new(), Vec::new());
            let (color, pixels) = if opaque {
                encode_png_rgb(&p, PngCompression::Fast, &mut fast).unwrap();
                encode_png_rgb(&p, PngCompression::Default, &mut default).unwrap();
                (png::ColorType::Rgb, rgb(&p))
            } else {
                encode_png(&p, PngCompression::Fast, &mut fast).unwrap();
                encode_png(&p, PngCompression::Default, &mut default).unwrap();
                let mut straight = Vec::new();
                straight_rgba(&p, &mut straight);
                (png::ColorType::Rgba, straight)
            };
            assert!(decode(&fast) == (color, pixels), "slope {slope}");
            let ratio = fast.len() as f64 / default.len() as f64;
            assert!(
                ratio < 1.1,
                "slope {slope}: fast {} bytes, default {}",
                fast.len(),
                default.len()
            );
        }
    }

    /// A worker's deflater is kept from frame to frame, its hash chains among it: a frame's file is
    /// the same encoded first, after other frames (larger and smaller), or on another thread.
    #[test]
    fn a_file_does_not_depend_on_the_frames_before() {
        let mut pixmaps = super::super::test_pixmaps(40, true);
        pixmaps.extend(SLOPES.map(|slope| slanted(slope, true)));
        pixmaps.swap(3, 41);
        let encode = |p: &Pixmap| {
            let mut out = Vec::new();
            encode_png_rgb(p, PngCompression::Fast, &mut out).unwrap();
            out
        };
        let first: Vec<Vec<u8>> =
            std::thread::scope(|s| s.spawn(|| pixmaps.iter().map(encode).collect()).join().unwrap());
        for (i, p) in pixmaps.iter().enumerate().rev() {
            let alone = std::thread::scope(|s| s.spawn(|| encode(p)).join().unwrap());
            assert!(encode(p) == first[i] && alone == first[i], "pixmap {i}");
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
