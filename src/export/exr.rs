//! OpenEXR frames: linear light, premultiplied alpha, half (or f32) floats, ZIP, layers.

use super::Runs;
use super::rational_rate;
use super::zlib_runs::RunDeflater;
use crate::paint::Word;
use tiny_skia::Pixmap;

/// One image of an EXR file: its channel-name prefix (empty for the main RGBA) and its pixels, as
/// runs ([`Runs`]: taken from each image as soon as it is rasterised).
pub struct ExrLayer {
    pub prefix: String,
    pub runs: Runs,
}

impl ExrLayer {
    /// A layer of a whole frame's pixmap.
    pub fn of(prefix: impl Into<String>, pixmap: &Pixmap) -> ExrLayer {
        ExrLayer {
            prefix: prefix.into(),
            runs: Runs::whole(pixmap),
        }
    }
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
    let n = pixmap.pixels().len();
    let mut planes: [Vec<f32>; 4] = std::array::from_fn(|_| Vec::with_capacity(n));
    for p in pixmap.pixels() {
        for (plane, v) in planes.iter_mut().zip(linear(*p)) {
            plane.push(v);
        }
    }
    planes
}

/// One premultiplied 8-bit sRGB pixel in linear light, premultiplied: R, G, B, A. Opaque and empty
/// pixels need no division by alpha.
fn linear(p: tiny_skia::PremultipliedColorU8) -> [f32; 4] {
    let (lut, _) = srgb_to_linear();
    match p.alpha() {
        255 => [
            lut[usize::from(p.red())],
            lut[usize::from(p.green())],
            lut[usize::from(p.blue())],
            1.0,
        ],
        0 => [0.0; 4],
        _ => {
            let c = p.demultiply();
            let alpha = f32::from(c.alpha()) / 255.0;
            [
                lut[usize::from(c.red())] * alpha,
                lut[usize::from(c.green())] * alpha,
                lut[usize::from(c.blue())] * alpha,
                alpha,
            ]
        }
    }
}

/// Encodes images as one OpenEXR file: linear-light values (the sRGB colours decoded), premultiplied
/// alpha, half floats (or f32 with `float`), ZIP compression, one scan-line part whose channels are
/// `R G B A` for the first image and `PREFIX.R …` for the others (the layer naming Nuke, Blender and
/// DaVinci Resolve read). The header holds the frame rate (`framesPerSecond`), the frame number
/// (`frameNumber`) and, for integer rates up to 30, a SMPTE time code.
pub fn encode_exr(layers: &[ExrLayer], rate: f64, frame: u32, float: bool) -> Result<Vec<u8>, String> {
    encode_exr_with(layers, rate, frame, float, ExrCompression::Zip)
}

/// The compressions OpenEXR files can use: ZIP, ZIPS and none written here, the others by the exr crate.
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
    /// Each compression by its word (`--exr-compression`).
    pub const WORDS: &'static [Word<ExrCompression>] = &[
        ("none", ExrCompression::None, None),
        ("rle", ExrCompression::Rle, None),
        ("zips", ExrCompression::Zips, None),
        ("zip", ExrCompression::Zip, None),
        ("piz", ExrCompression::Piz, None),
        ("pxr24", ExrCompression::Pxr24, None),
        ("b44", ExrCompression::B44, None),
        ("b44a", ExrCompression::B44a, None),
    ];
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
///
/// The pixels go to the file one block of scan lines at a time, converted straight from the layers'
/// runs (no whole-frame planes). ZIP, ZIPS and uncompressed blocks are made here — halves deflated
/// straight from the lines' runs of equal pixels ([`zip_halves`]), f32s by zlib-rs after the byte
/// split and predictor ([`zip`]) — and the other compressions by the exr crate, which also writes
/// the header and offset table. Every sample reads back exactly (unit test with the exr crate's
/// reader).
pub fn encode_exr_with(
    layers: &[ExrLayer],
    rate: f64,
    frame: u32,
    float: bool,
    compression: ExrCompression,
) -> Result<Vec<u8>, String> {
    use exr::block::writer::ChunksWriter;

    let (w, h) = frame_size(layers)?;
    let order = channel_order(layers)?;
    let codec = compression.exr();
    let header = header(&order, (w, h), (rate, frame), float, codec);
    let lines = codec.scan_lines_per_block();
    let mut blocks = Blocks::new(layers, &order, float, compression);
    let mut file = std::io::Cursor::new(Vec::with_capacity(w * h));
    let headers: exr::meta::Headers = std::iter::once(header).collect();
    exr::block::write(&mut file, headers, false, |meta, writer| {
        for (index, top) in (0..h).step_by(lines).enumerate() {
            let chunk = blocks.chunk(top..(top + lines).min(h), &meta.headers)?;
            writer.write_chunk(index, chunk)?;
        }
        Ok(())
    })
    .map_err(|e| e.to_string())?;
    Ok(file.into_inner())
}

/// The frame's size, which every layer must have.
fn frame_size(layers: &[ExrLayer]) -> Result<(usize, usize), String> {
    let first = layers.first().ok_or("no image to write")?;
    let (w, h) = (first.runs.width() as usize, first.runs.height() as usize);
    if layers
        .iter()
        .any(|l| l.runs.width() as usize != w || l.runs.height() as usize != h)
    {
        return Err("the layers of an EXR frame differ in size".into());
    }
    Ok((w, h))
}

/// The channels in the order the file stores them, by name: (name, layer, component R=0 G=1 B=2 A=3).
/// Two layers may not share a name.
fn channel_order(layers: &[ExrLayer]) -> Result<Vec<(String, usize, usize)>, String> {
    let mut order: Vec<(String, usize, usize)> = Vec::with_capacity(layers.len() * 4);
    for (index, layer) in layers.iter().enumerate() {
        for (component, name) in ["R", "G", "B", "A"].iter().enumerate() {
            let full = if layer.prefix.is_empty() {
                name.to_string()
            } else {
                format!("{}.{name}", layer.prefix)
            };
            order.push((full, index, component));
        }
    }
    order.sort_by(|a, b| a.0.cmp(&b.0));
    if order.windows(2).any(|p| p[0].0 == p[1].0) {
        return Err("two layers of an EXR frame share a name".into());
    }
    Ok(order)
}

/// The file's one header: the channels (halves, or f32s with `float`), one scan-line part compressed
/// with `codec`, the frame rate and number, and a SMPTE time code for integer rates up to 30.
fn header(
    order: &[(String, usize, usize)],
    size: (usize, usize),
    (rate, frame): (f64, u32),
    float: bool,
    codec: exr::prelude::Compression,
) -> exr::meta::header::Header {
    use exr::meta::attribute::{ChannelDescription, SampleType};
    use exr::prelude::*;

    let sample_type = if float { SampleType::F32 } else { SampleType::F16 };
    let channels = order
        .iter()
        .map(|(name, ..)| ChannelDescription::named(name.as_str(), sample_type))
        .collect();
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
    let mut shared = ImageAttributes::with_size(size);
    shared.time_code = time_code(rate, frame);
    exr::meta::header::Header::new(Text::from(""), size, channels)
        .with_encoding(codec, exr::meta::BlockDescription::ScanLines, LineOrder::Increasing)
        .with_attributes(attributes)
        .with_shared_attributes(shared)
}

/// Frame `frame`'s SMPTE time code at an integer `rate` from 1 to 30; `None` at other rates.
fn time_code(rate: f64, frame: u32) -> Option<exr::meta::attribute::TimeCode> {
    if !((rate - rate.round()).abs() < 1e-9 && (1.0..=30.0).contains(&rate)) {
        return None;
    }
    let fps = rate.round() as u32;
    let seconds = frame / fps;
    Some(exr::meta::attribute::TimeCode {
        hours: ((seconds / 3600) % 24) as u8,
        minutes: ((seconds / 60) % 60) as u8,
        seconds: (seconds % 60) as u8,
        frame: (frame % fps) as u8,
        drop_frame: false,
        color_frame: false,
        field_phase: false,
        binary_group_flags: [false; 3],
        binary_groups: [0; 8],
    })
}

/// Makes a file's scan-line blocks from its layers' runs, one block at a time, its buffers kept from
/// block to block.
struct Blocks<'a> {
    layers: &'a [ExrLayer],
    float: bool,
    compression: ExrCompression,
    /// Samples a channel holds in a line: the width, twice that for f32s (two 16-bit halves each).
    stride: usize,
    /// `slots[layer][component]`: the channel (in file order) that holds a layer's component.
    slots: Vec<[usize; 4]>,
    /// Channel by channel in file order: which layer and component (R=0 G=1 B=2 A=3) it holds.
    sources: Vec<(usize, usize)>,
    /// A block's samples, line by line, each line channel by channel ([`convert_line`]).
    samples: Vec<u16>,
    /// [`zip`]'s buffers: the predicted bytes and the deflated ones.
    split: Vec<u8>,
    deflated: Vec<u8>,
    /// [`zip_halves`]'s buffers: each line's runs, where each line's list starts, the deflater.
    runs_of_lines: Vec<(u32, [u16; 4])>,
    rows: Vec<usize>,
    deflater: RunDeflater,
}

impl<'a> Blocks<'a> {
    fn new(layers: &'a [ExrLayer], order: &[(String, usize, usize)], float: bool, compression: ExrCompression) -> Self {
        let w = layers[0].runs.width() as usize;
        let mut slots = vec![[0; 4]; layers.len()];
        for (channel, (_, layer, component)) in order.iter().enumerate() {
            slots[*layer][*component] = channel;
        }
        Blocks {
            layers,
            float,
            compression,
            stride: if float { 2 * w } else { w },
            slots,
            sources: order.iter().map(|(_, layer, component)| (*layer, *component)).collect(),
            samples: Vec::new(),
            split: Vec::new(),
            deflated: Vec::new(),
            runs_of_lines: Vec::new(),
            rows: Vec::new(),
            deflater: RunDeflater::new(),
        }
    }

    /// The block of scan lines `lines`, compressed: ZIP, ZIPS and none here, the others by the exr
    /// crate (for the file's `headers`).
    fn chunk(
        &mut self,
        lines: std::ops::Range<usize>,
        headers: &[exr::meta::header::Header],
    ) -> exr::error::Result<exr::block::chunk::Chunk> {
        use exr::block::chunk::{Chunk, CompressedBlock, CompressedScanLineBlock};
        use exr::block::{BlockIndex, UncompressedBlock};
        use exr::math::Vec2;

        let (top, bottom) = (lines.start, lines.end);
        let y_coordinate = top as i32;
        let scan_line_chunk = |bytes| Chunk {
            layer_index: 0,
            compressed_block: CompressedBlock::ScanLine(CompressedScanLineBlock {
                y_coordinate,
                compressed_pixels_le: bytes,
            }),
        };
        let (layers, float) = (self.layers, self.float);
        let deflated_here = matches!(self.compression, ExrCompression::Zip | ExrCompression::Zips);
        // Halves go from runs to deflated bytes; a block that does not shrink (noise, not films)
        // takes the general path below, which stores it raw.
        if deflated_here
            && !float
            && let Some(bytes) = zip_halves(
                layers,
                lines,
                &self.sources,
                &mut self.runs_of_lines,
                &mut self.rows,
                &mut self.deflater,
            )
        {
            return Ok(scan_line_chunk(bytes));
        }
        let line_samples = self.sources.len() * self.stride;
        // Every sample is written below, so a block's buffer is not cleared between blocks.
        self.samples.resize((bottom - top) * line_samples, 0);
        for (y, line) in (top..bottom).zip(self.samples.chunks_exact_mut(line_samples)) {
            convert_line(layers, y, &self.slots, float, self.stride, line);
        }
        let samples = &self.samples;
        Ok(match self.compression {
            ExrCompression::None => scan_line_chunk(little_endian(samples)),
            ExrCompression::Zip | ExrCompression::Zips if float => {
                scan_line_chunk(zip(samples, &mut self.split, &mut self.deflated))
            }
            ExrCompression::Zip | ExrCompression::Zips => scan_line_chunk(little_endian(samples)),
            _ => UncompressedBlock {
                index: BlockIndex {
                    layer: 0,
                    pixel_position: Vec2(0, top),
                    pixel_size: Vec2(layers[0].runs.width() as usize, bottom - top),
                    level: Vec2(0, 0),
                },
                // Native-endian samples, as the exr crate's compressors take them; an f32 is
                // rebuilt from its two 16-bit halves so its bytes are in the machine's order.
                data: if float {
                    samples
                        .chunks_exact(2)
                        .flat_map(|p| (u32::from(p[0]) | u32::from(p[1]) << 16).to_ne_bytes())
                        .collect()
                } else {
                    samples.iter().flat_map(|s| s.to_ne_bytes()).collect()
                },
            }
            .compress_to_chunk(headers)?,
        })
    }
}

/// Samples as the file's little-endian bytes.
fn little_endian(samples: &[u16]) -> Vec<u8> {
    samples.iter().flat_map(|s| s.to_le_bytes()).collect()
}

/// One block of f32 samples compressed as OpenEXR's ZIP does it: the bytes split into the low and the
/// high byte of every 16-bit half of a sample (the file's even and odd bytes), each byte replaced by
/// its difference from the one before plus 128, then zlib. A block deflate cannot shrink is stored as
/// it is, which readers recognise by its size.
///
/// Deflate is zlib-rs at level 2, with match search: a flat colour's four bytes split into two bytes a
/// sample per half, a pattern of period two that runs miss (files 16x larger with runs alone). Each
/// worker keeps its compressor, reset per block.
fn zip(samples: &[u16], split: &mut Vec<u8>, deflated: &mut Vec<u8>) -> Vec<u8> {
    predict(samples, split);
    deflate(split, deflated).unwrap_or_else(|| little_endian(samples))
}

/// ZIP's byte split and predictor over a block's samples, into `split`.
fn predict(samples: &[u16], split: &mut Vec<u8>) {
    let n = samples.len();
    // Every byte is written below, so the buffer is not cleared between blocks.
    split.resize(2 * n, 0);
    let (low, high) = split.split_at_mut(n);
    if let (Some(first), Some(last)) = (samples.first(), samples.last()) {
        // Every byte but the first is its difference from the byte before it in the split order: the
        // low bytes in sample order, then the high bytes, the first of which follows the last low byte.
        low[0] = *first as u8;
        high[0] = delta((first >> 8) as u8, *last as u8);
        let pairs = samples[..n - 1].iter().zip(&samples[1..]);
        for ((l, h), (before, now)) in low[1..].iter_mut().zip(&mut high[1..]).zip(pairs) {
            *l = delta(*now as u8, *before as u8);
            *h = delta((now >> 8) as u8, (before >> 8) as u8);
        }
    }
}

/// Deflates a predicted block with this worker's compressor; `None` where deflate does not shrink it
/// (the block is then stored as it is).
fn deflate(split: &[u8], deflated: &mut Vec<u8>) -> Option<Vec<u8>> {
    thread_local! {
        static DEFLATE: std::cell::RefCell<Option<zlib_rs::Deflate>> = const { std::cell::RefCell::new(None) };
    }
    deflated.resize(zlib_rs::compress_bound(split.len()), 0);
    let written = DEFLATE.with_borrow_mut(|deflate| {
        let deflate = deflate.get_or_insert_with(|| zlib_rs::Deflate::new_with_config(zlib_rs::DeflateConfig::new(2)));
        deflate.reset();
        match deflate.compress(split, deflated, zlib_rs::DeflateFlush::Finish) {
            Ok(zlib_rs::Status::StreamEnd) => Some(deflate.total_out() as usize),
            _ => None,
        }
    });
    written
        .filter(|size| *size < split.len())
        .map(|size| deflated[..size].to_vec())
}

/// A block of half-float lines as ZIP's deflated bytes, made from the lines' runs of equal pixels
/// without the predicted bytes ever being laid out: a run of equal samples is, after ZIP's byte split
/// and predictor, one difference and then 128s, which [`RunDeflater`] codes as a literal and
/// distance-1 matches, so flat colour and empty pixels cost a few bits per run. `None` where that is
/// not smaller than the raw samples (the block is then stored as it is). `runs_of_lines`, `rows` and
/// `deflater` are kept across a file's blocks: each line's runs for each layer (where each run ends,
/// and its four samples), where each of those lists starts, and the deflater's buffers.
fn zip_halves(
    layers: &[ExrLayer],
    lines: std::ops::Range<usize>,
    sources: &[(usize, usize)],
    runs_of_lines: &mut Vec<(u32, [u16; 4])>,
    rows: &mut Vec<usize>,
    deflater: &mut RunDeflater,
) -> Option<Vec<u8>> {
    let width = layers[0].runs.width() as usize;
    runs_of_lines.clear();
    rows.clear();
    for y in lines.clone() {
        for layer in layers {
            rows.push(runs_of_lines.len());
            runs(layer, y, false, |_, end, value| {
                runs_of_lines.push((end as u32, value.map(|v| v as u16)));
            });
        }
    }
    rows.push(runs_of_lines.len());
    let raw = 2 * lines.len() * sources.len() * width;
    // The predicted bytes: the low byte of every sample in file order (line by line, each line's
    // channels by name), then the high bytes; each byte less the one before it, plus 128, except the
    // very first.
    let mut before = None;
    for shift in [0, 8] {
        for line in 0..lines.len() {
            for &(layer, component) in sources {
                let row = line * layers.len() + layer;
                let mut x = 0;
                for &(end, samples) in &runs_of_lines[rows[row]..rows[row + 1]] {
                    let byte = (samples[component] >> shift) as u8;
                    deflater.push(before.map_or(byte, |b| delta(byte, b)), 1);
                    deflater.push(128, end as usize - x - 1);
                    before = Some(byte);
                    x = end as usize;
                }
            }
        }
    }
    let stream = deflater.finish();
    (stream.len() < raw).then(|| stream.to_vec())
}

/// Converts line `y` of every layer into `line`, the line's samples in the file's channel order:
/// linear light, premultiplied, `stride` samples a channel (the width, twice that for f32s, whose
/// low and high 16 bits are stored as two samples). `slots[layer][component]` is where each channel
/// goes. Opaque pixels (most of a film) come straight from a table, empty ones (most of a cel's
/// layer) are zeros, and a run of equal pixels (flat colour) is converted once and written as a fill.
fn convert_line(layers: &[ExrLayer], y: usize, slots: &[[usize; 4]], float: bool, stride: usize, line: &mut [u16]) {
    for (layer, slot) in layers.iter().zip(slots) {
        runs(layer, y, float, |x, end, value| {
            for (channel, v) in slot.iter().zip(value) {
                let plane = &mut line[channel * stride..(channel + 1) * stride];
                if float {
                    for pair in plane[2 * x..2 * end].chunks_exact_mut(2) {
                        pair[0] = v as u16;
                        pair[1] = (v >> 16) as u16;
                    }
                } else {
                    plane[x..end].fill(v as u16);
                }
            }
        });
    }
}

/// Line `y` of a layer as runs of equal pixels (flat colour, empty pixels), left to right:
/// `each(start, end, samples)` with the run's samples converted once ([`linear_sample`]).
fn runs(layer: &ExrLayer, y: usize, float: bool, mut each: impl FnMut(usize, usize, [u32; 4])) {
    let mut x = 0;
    for &(end, p) in layer.runs.row(y) {
        each(x, end as usize, linear_sample(p, float));
        x = end as usize;
    }
}

/// ZIP's predictor on one byte: its difference from the byte before it, plus 128.
fn delta(now: u8, before: u8) -> u8 {
    now.wrapping_sub(before).wrapping_add(128)
}

/// One premultiplied pixel in linear light as the bits of its R, G, B, A samples: halves, or f32s
/// with `float`. Opaque halves come straight from the table.
fn linear_sample(p: tiny_skia::PremultipliedColorU8, float: bool) -> [u32; 4] {
    if float {
        return linear(p).map(f32::to_bits);
    }
    if p.alpha() == 255 {
        let (_, half) = srgb_to_linear();
        let one = exr::prelude::f16::from_f32(1.0);
        return [
            half[usize::from(p.red())],
            half[usize::from(p.green())],
            half[usize::from(p.blue())],
            one,
        ]
        .map(|h| u32::from(h.to_bits()));
    }
    linear(p).map(|c| u32::from(exr::prelude::f16::from_f32(c).to_bits()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use exr::prelude::*;
    use tiny_skia::PremultipliedColorU8;

    /// A pixmap with what films hold: runs of flat opaque colour, empty pixels, anti-aliased edges
    /// (partial alpha), and a width that is not a multiple of anything.
    fn pixmap(seed: u32) -> Pixmap {
        let (w, h) = (37, 41);
        let mut p = Pixmap::new(w, h).unwrap();
        let mut state = seed;
        for (i, px) in p.pixels_mut().iter_mut().enumerate() {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            let x = i as u32 % w;
            let kind = (state >> 16) % 7;
            let a = match kind {
                0 => 0,
                1 => (state >> 8) as u8,
                _ => 255,
            };
            let c = |v: u32| (v as u8).min(a);
            *px = if x < 12 && kind != 1 {
                PremultipliedColorU8::from_rgba(200, 120, 40, 255).unwrap()
            } else {
                PremultipliedColorU8::from_rgba(c(state >> 3), c(state >> 11), c(state >> 19), a).unwrap()
            };
        }
        p
    }

    /// Every compression.
    const ALL: [ExrCompression; 8] = [
        ExrCompression::None,
        ExrCompression::Rle,
        ExrCompression::Zips,
        ExrCompression::Zip,
        ExrCompression::Piz,
        ExrCompression::Pxr24,
        ExrCompression::B44,
        ExrCompression::B44a,
    ];

    /// Two layers: the main one and a prefixed one.
    fn two_layers(main: &Pixmap, other: &Pixmap, prefix: &str) -> [ExrLayer; 2] {
        [ExrLayer::of("", main), ExrLayer::of(prefix, other)]
    }

    fn decode(bytes: &[u8]) -> FlatImage {
        exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .all_layers()
            .all_attributes()
            .from_buffered(std::io::Cursor::new(bytes))
            .expect("the exr crate reads what we write")
    }

    /// The red channel of the second of two layers (prefixed, so last in the file's order) reads back
    /// as its halves, exactly.
    fn assert_second_red_reads_back(layers: &[ExrLayer; 2], second: &Pixmap, compression: ExrCompression, what: &str) {
        let image = decode(&encode_exr_with(layers, 24.0, 0, false, compression).unwrap());
        let channels = &image.layer_data[0].channel_data.list;
        assert_eq!(channels.len(), 8, "{what}");
        let got: Vec<f32> = channels[7].sample_data.values_as_f32().collect();
        let want: Vec<f32> = linear_premultiplied(second)[0]
            .iter()
            .map(|v| f16::from_f32(*v).to_f32())
            .collect();
        assert_eq!(got, want, "{what}: R of the second layer");
    }

    /// Every sample the exr crate reads back from our blocks is exactly the premultiplied linear value
    /// rounded once (to half, or kept as f32), for every compression, in every channel of two layers.
    #[test]
    fn every_sample_reads_back_exactly() {
        let (a, b) = (pixmap(1), pixmap(2));
        let layers = two_layers(&a, &b, "cel_x");
        let lossless = [
            (ExrCompression::None, true),
            (ExrCompression::Rle, true),
            (ExrCompression::Zips, true),
            (ExrCompression::Zip, true),
            (ExrCompression::Piz, true),
            (ExrCompression::Pxr24, false),
        ];
        for (compression, for_floats) in lossless {
            for float in [false, true] {
                if float && !for_floats {
                    continue;
                }
                let bytes = encode_exr_with(&layers, 24.0, 7, float, compression).unwrap();
                let image = decode(&bytes);
                let channels = &image.layer_data[0].channel_data.list;
                assert_eq!(channels.len(), 8, "{compression:?}");
                for (layer, prefix) in [(&a, ""), (&b, "cel_x.")] {
                    let want = linear_premultiplied(layer);
                    for (plane, name) in want.iter().zip(["R", "G", "B", "A"]) {
                        let full = format!("{prefix}{name}");
                        let got = channels.iter().find(|c| c.name == *full.as_str()).expect("channel");
                        let got: Vec<f32> = got.sample_data.values_as_f32().collect();
                        let want: Vec<f32> = if float {
                            plane.clone()
                        } else {
                            plane.iter().map(|v| f16::from_f32(*v).to_f32()).collect()
                        };
                        assert_eq!(got, want, "{compression:?} float {float} {full}");
                    }
                }
            }
        }
    }

    /// The blocks deflated from runs inflate to exactly what converting and then predicting makes, on
    /// 300 random pixmap pairs, every block of each; and 40 of them read back exactly.
    #[test]
    fn random_pixmaps_deflate_from_runs_exactly() {
        let pixmaps = super::super::test_pixmaps(600, false);
        // One deflater for every block of every pair, as a file's blocks share one.
        let mut deflater = RunDeflater::new();
        for (i, pair) in pixmaps.chunks_exact(2).enumerate() {
            let a = &pair[0];
            let b = Pixmap::from_vec(
                pair[1].data().iter().cycle().take(a.data().len()).copied().collect(),
                tiny_skia::IntSize::from_wh(a.width(), a.height()).unwrap(),
            )
            .unwrap();
            let layers = two_layers(a, &b, "q");
            let slots = [[3, 2, 1, 0], [7, 6, 5, 4]];
            let sources = [(0, 3), (0, 2), (0, 1), (0, 0), (1, 3), (1, 2), (1, 1), (1, 0)];
            let w = a.width() as usize;
            let h = a.height() as usize;
            for top in (0..h).step_by(16) {
                let lines = top..(top + 16).min(h);
                let mut samples = vec![0u16; lines.len() * 8 * w];
                for (y, line) in lines.clone().zip(samples.chunks_exact_mut(8 * w)) {
                    convert_line(&layers, y, &slots, false, w, line);
                }
                let mut want = Vec::new();
                predict(&samples, &mut want);
                let deflated = zip_halves(
                    &layers,
                    lines.clone(),
                    &sources,
                    &mut Vec::new(),
                    &mut Vec::new(),
                    &mut deflater,
                );
                // A block the runs do not shrink is left to the general path, which stores it raw.
                let Some(deflated) = deflated else {
                    assert!(super::super::zlib_runs::deflate_runs(&want).len() >= want.len());
                    continue;
                };
                let mut got = vec![0; want.len()];
                let (got, rc) = zlib_rs::decompress_slice(&mut got, &deflated, zlib_rs::InflateConfig::default());
                assert_eq!(rc, zlib_rs::ReturnCode::Ok, "pair {i}, lines {lines:?}");
                assert_eq!(got, &want[..], "pair {i}, lines {lines:?}");
            }
            if i < 40 {
                assert_second_red_reads_back(&layers, &b, ExrCompression::Zip, &format!("pair {i}"));
            }
        }
    }

    /// A block that deflate cannot shrink is stored raw, and readers still take it.
    #[test]
    fn incompressible_blocks_are_stored() {
        let noise = pixmap(9);
        let mut state = 5u32;
        let samples: Vec<u16> = (0..64)
            .map(|_| {
                state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                (state >> 8) as u16
            })
            .collect();
        let stored = zip(&samples, &mut Vec::new(), &mut Vec::new());
        assert_eq!(stored, little_endian(&samples), "64 samples of noise do not deflate");
        // A line of two pixels is 16 bytes of halves a layer, fewer than any stream of them.
        let mut tiny = Pixmap::new(2, 2).unwrap();
        for (i, px) in tiny.pixels_mut().iter_mut().enumerate() {
            *px = PremultipliedColorU8::from_rgba(40 * i as u8, 90, 7 * i as u8 + 30, 200).unwrap();
        }
        let noisy = two_layers(&tiny, &tiny, "n");
        let sources = [(0, 3), (0, 2), (0, 1), (0, 0), (1, 3), (1, 2), (1, 1), (1, 0)];
        assert!(
            zip_halves(
                &noisy,
                0..1,
                &sources,
                &mut Vec::new(),
                &mut Vec::new(),
                &mut RunDeflater::new()
            )
            .is_none(),
            "two pixels do not shrink as runs"
        );
        assert_second_red_reads_back(&noisy, &tiny, ExrCompression::Zips, "stored halves");
        let layers = [ExrLayer::of("", &noise)];
        let image = decode(&encode_exr_with(&layers, 24.0, 0, true, ExrCompression::Zips).unwrap());
        assert_eq!(image.layer_data[0].channel_data.list.len(), 4);
    }

    #[test]
    fn layers_of_another_size_or_the_same_name_are_refused() {
        let (a, small) = (pixmap(1), Pixmap::new(3, 3).unwrap());
        let two = |p: &str, q| two_layers(&a, q, p);
        assert!(encode_exr_with(&two("x", &small), 24.0, 0, false, ExrCompression::Zip).is_err());
        assert!(encode_exr_with(&two("", &a), 24.0, 0, false, ExrCompression::Zip).is_err());
    }

    /// A cel placed in the frame (transparent outside it) is written exactly as the whole frame's
    /// image with its pixels, in every compression and both sample types.
    #[test]
    fn a_placed_layer_is_written_as_the_whole_frame() {
        let main = pixmap(3);
        let (w, h) = (main.width(), main.height());
        let (left, top, bw, bh) = (5, 7, 15, 23);
        let source = pixmap(9);
        let mut cut = Pixmap::new(bw, bh).unwrap();
        let mut whole = Pixmap::new(w, h).unwrap();
        for y in 0..bh {
            for x in 0..bw {
                let p = source.pixels()[(y * w + x) as usize];
                cut.pixels_mut()[(y * bw + x) as usize] = p;
                whole.pixels_mut()[((top + y) * w + left + x) as usize] = p;
            }
        }
        let as_whole = two_layers(&main, &whole, "cel_c");
        let placed = [
            ExrLayer::of("", &main),
            ExrLayer {
                prefix: "cel_c".into(),
                runs: Runs::boxed(cut.pixels(), (left, top, bw, bh), (w, h)),
            },
        ];
        for compression in ALL {
            for float in [false, true] {
                let encode = |layers| encode_exr_with(layers, 24.0, 0, float, compression).unwrap();
                assert!(encode(&as_whole) == encode(&placed), "{compression:?} float {float}");
            }
        }
    }
}
