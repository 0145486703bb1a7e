//! Pixels → files: frame naming, PNG encoding, writing. The only module that writes files.
//!
//! Files are written to `NAME.part` and renamed into place, so an interrupted render never leaves a
//! truncated frame under a final name.

use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};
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

/// An output file format, from the pattern's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Png,
    /// OpenEXR: linear light, premultiplied alpha, ZIP compression.
    Exr,
    /// SVG vector frames.
    Svg,
}

/// A file name pattern with a frame-number placeholder: a run of `#` (`shot_####.png`, width = count) or
/// printf-style `%04d` / `%d`. Without a placeholder it names a single file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FramePattern {
    prefix: String,
    suffix: String,
    /// Zero-padded width; `None` when there is no placeholder.
    width: Option<usize>,
    pub format: Format,
}

/// Why a pattern cannot be used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PatternError(pub String);

impl fmt::Display for PatternError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl FramePattern {
    pub fn parse(pattern: &str) -> Result<FramePattern, PatternError> {
        let ext = Path::new(pattern)
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let format = match ext.as_deref() {
            Some("png") => Format::Png,
            Some("exr") => Format::Exr,
            Some("svg") => Format::Svg,
            Some(other) => {
                return Err(PatternError(format!(
                    "cannot write `.{other}` files; the output must end in `.png`, `.exr` or `.svg`"
                )));
            }
            None => {
                return Err(PatternError(format!(
                    "`{pattern}` has no extension; name the output like `out/shot_####.png`"
                )));
            }
        };
        let hashes = pattern.find('#').map(|start| {
            let len = pattern[start..].chars().take_while(|&c| c == '#').count();
            (start, len)
        });
        let printf = find_printf(pattern);
        let (start, len, width) = match (hashes, printf) {
            (Some(_), Some(_)) => {
                return Err(PatternError(format!(
                    "`{pattern}` has both `#` and `%d` placeholders; use one"
                )));
            }
            (Some((start, len)), None) => {
                if pattern[start + len..].contains('#') {
                    return Err(PatternError(format!("`{pattern}` has more than one `#` placeholder")));
                }
                (start, len, Some(len))
            }
            (None, Some((start, len, width))) => (start, len, Some(width)),
            (None, None) => {
                return Ok(FramePattern {
                    prefix: pattern.to_string(),
                    suffix: String::new(),
                    width: None,
                    format,
                });
            }
        };
        Ok(FramePattern {
            prefix: pattern[..start].to_string(),
            suffix: pattern[start + len..].to_string(),
            width,
            format,
        })
    }

    /// Whether the pattern numbers its files (and so can hold more than one frame).
    pub fn is_sequence(&self) -> bool {
        self.width.is_some()
    }

    /// The file of one frame.
    pub fn path(&self, frame: u32) -> PathBuf {
        match self.width {
            Some(w) => PathBuf::from(format!("{}{:0w$}{}", self.prefix, frame, self.suffix, w = w)),
            None => PathBuf::from(&self.prefix),
        }
    }
}

/// Finds `%d` or `%0Nd`: (start, length, width).
fn find_printf(pattern: &str) -> Option<(usize, usize, usize)> {
    let bytes = pattern.as_bytes();
    let mut i = 0;
    while let Some(off) = pattern[i..].find('%') {
        let start = i + off;
        let mut j = start + 1;
        while j < bytes.len() && bytes[j].is_ascii_digit() {
            j += 1;
        }
        if j < bytes.len() && bytes[j] == b'd' {
            let digits = &pattern[start + 1..j];
            let width = digits.trim_start_matches('0').parse().unwrap_or(1).clamp(1, 12);
            return Some((start, j + 1 - start, width));
        }
        i = start + 1;
    }
    None
}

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

/// Encodes a premultiplied pixmap as an 8-bit RGBA PNG with straight alpha.
pub fn encode_png(pixmap: &Pixmap, compression: PngCompression, out: &mut Vec<u8>) -> Result<(), png::EncodingError> {
    let opaque = pixmap.pixels().iter().all(|p| p.alpha() == 255);
    let straight;
    // Opaque premultiplied pixels are already straight; others are divided by their alpha.
    let data: &[u8] = if opaque {
        pixmap.data()
    } else {
        straight = pixmap
            .pixels()
            .iter()
            .flat_map(|p| {
                let c = p.demultiply();
                [c.red(), c.green(), c.blue(), c.alpha()]
            })
            .collect::<Vec<u8>>();
        &straight
    };
    let mut encoder = png::Encoder::new(&mut *out, pixmap.width(), pixmap.height());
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
    writer.write_image_data(data)?;
    writer.finish()
}

/// `#rrggbbaa` of a colour, channels rounded to 8 bits.
fn hex(c: crate::sheet::Rgba) -> String {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    format!("#{:02x}{:02x}{:02x}{:02x}", b(c.r), b(c.g), b(c.b), b(c.a))
}

fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn json_points(points: &[glam::DVec2]) -> String {
    let items: Vec<String> = points.iter().map(|p| format!("[{}, {}]", p.x, p.y)).collect();
    format!("[{}]", items.join(", "))
}

/// The evaluated geometry of a frame as JSON (the schema is in README.md, "inbetween eval").
/// Numbers are in frame pixels after the camera, printed in their shortest exact form.
pub fn frame_json(sheet: &crate::sheet::Sheet, frame: &crate::compose::Frame) -> String {
    let f = &sheet.film;
    let mut out = String::new();
    out.push_str(&format!(
        "{{\n  \"film\": {{\"title\": {}, \"width\": {}, \"height\": {}, \"rate\": {}, \"frames\": {}}},\n",
        json_string(&f.title),
        f.width,
        f.height,
        f.rate,
        f.frames
    ));
    out.push_str(&format!("  \"frame\": {},\n", frame.number));
    out.push_str(&format!(
        "  \"background\": {},\n  \"cels\": [",
        frame.background.map_or("null".to_string(), |c| json_string(&hex(c)))
    ));
    for (i, plane) in frame.planes.iter().enumerate() {
        let cel = &sheet.cels[plane.cel];
        out.push_str(if i == 0 { "\n" } else { ",\n" });
        out.push_str(&format!(
            "    {{\"name\": {}, \"level\": {},\n",
            json_string(&cel.name),
            cel.level
        ));
        let fills: Vec<String> = plane
            .fills
            .iter()
            .map(|fl| {
                format!(
                    "{{\"color\": {}, \"points\": {}}}",
                    json_string(&hex(fl.color)),
                    json_points(&fl.points)
                )
            })
            .collect();
        out.push_str(&format!("     \"fills\": [{}],\n", fills.join(", ")));
        let strokes: Vec<String> = plane
            .strokes
            .iter()
            .map(|s| {
                format!(
                    "{{\"closed\": {}, \"width\": {}, \"color\": {}, \"points\": {}}}",
                    s.closed,
                    s.width,
                    json_string(&hex(s.color)),
                    json_points(&s.points)
                )
            })
            .collect();
        out.push_str(&format!("     \"strokes\": [{}],\n", strokes.join(", ")));
        let skeleton = plane.skeleton.as_ref().map_or("null".to_string(), |sk| {
            let pieces: Vec<String> = sk
                .pieces
                .iter()
                .map(|p| {
                    format!(
                        "{{\"core\": {}, \"plus\": {}, \"minus\": {}}}",
                        json_points(&p.core),
                        json_points(&p.plus),
                        json_points(&p.minus)
                    )
                })
                .collect();
            format!("{{\"pieces\": [{}]}}", pieces.join(", "))
        });
        out.push_str(&format!("     \"skeleton\": {}}}", skeleton));
    }
    out.push_str("\n  ]\n}\n");
    out
}

/// A frame as SVG for a pass: the composite (plane order), the surfaces (fills only), or the lines with
/// hidden parts removed geometrically (only the visible segments, for plotters and vector editors).
pub fn frame_svg_pass(sheet: &crate::sheet::Sheet, frame: &crate::compose::Frame, pass: crate::raster::Pass) -> String {
    use crate::raster::Pass;
    match pass {
        Pass::Composite => frame_svg(sheet, frame),
        Pass::Surfaces => {
            let mut surfaces = frame.clone();
            for p in &mut surfaces.planes {
                p.strokes.clear();
            }
            frame_svg(sheet, &surfaces)
        }
        Pass::Lines => lines_svg(sheet, frame),
    }
}

/// The hidden-line image as SVG: each visible piece of each stroke is a path, grouped by cel.
fn lines_svg(sheet: &crate::sheet::Sheet, frame: &crate::compose::Frame) -> String {
    let visible = crate::vector::visible_lines(frame);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\">\n",
        frame.width, frame.height
    );
    if let Some(bg) = frame.background {
        let h = hex(bg);
        out.push_str(&format!(
            "  <rect width=\"100%\" height=\"100%\" fill=\"{}\" fill-opacity=\"{}\"/>\n",
            &h[..7],
            short(f64::from(bg.a))
        ));
    }
    let mut current: Option<usize> = None;
    for v in &visible {
        if current != Some(v.plane) {
            if current.is_some() {
                out.push_str("  </g>\n");
            }
            out.push_str(&format!(
                "  <g id=\"cel-{}\">\n",
                sheet.cels[frame.planes[v.plane].cel].name
            ));
            current = Some(v.plane);
        }
        let h = hex(v.color);
        for line in &v.polylines {
            let mut d = String::new();
            for (i, p) in line.iter().enumerate() {
                d.push_str(&format!(
                    "{}{} {} ",
                    if i == 0 { "M" } else { "L" },
                    short(p.x),
                    short(p.y)
                ));
            }
            out.push_str(&format!(
                "    <path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-opacity=\"{}\" stroke-width=\"{}\" stroke-linecap=\"round\" stroke-linejoin=\"round\"/>\n",
                d.trim_end(),
                &h[..7],
                short(f64::from(v.color.a)),
                short(v.width)
            ));
        }
    }
    if current.is_some() {
        out.push_str("  </g>\n");
    }
    out.push_str("</svg>\n");
    out
}

/// A number at 3 decimals without trailing zeros: SVG coordinates a thousandth of a pixel apart are
/// indistinguishable, and the files stay small.
fn short(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

/// A frame as an SVG document: one group per cel in plane order (lower cels first), paint under ink,
/// skeletons (if composed with them) on top.
pub fn frame_svg(sheet: &crate::sheet::Sheet, frame: &crate::compose::Frame) -> String {
    let d = |points: &[glam::DVec2], closed: bool| {
        let mut s = String::new();
        for (i, p) in points.iter().enumerate() {
            s.push_str(&format!(
                "{}{} {} ",
                if i == 0 { "M" } else { "L" },
                short(p.x),
                short(p.y)
            ));
        }
        if closed {
            s.push('Z');
        }
        s.trim_end().to_string()
    };
    let paint = |c: crate::sheet::Rgba| {
        let h = hex(c);
        (
            h[..7].to_string(),
            format!("{}", (f64::from(c.a.clamp(0.0, 1.0)) * 1000.0).round() / 1000.0),
        )
    };
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\">\n",
        frame.width, frame.height
    );
    if let Some(bg) = frame.background {
        let (c, a) = paint(bg);
        out.push_str(&format!(
            "  <rect width=\"100%\" height=\"100%\" fill=\"{c}\" fill-opacity=\"{a}\"/>\n"
        ));
    }
    for plane in &frame.planes {
        let cel = &sheet.cels[plane.cel];
        out.push_str(&format!("  <g id=\"cel-{}\">\n", cel.name));
        for f in &plane.fills {
            let (c, a) = paint(f.color);
            out.push_str(&format!(
                "    <path d=\"{}\" fill=\"{c}\" fill-opacity=\"{a}\" fill-rule=\"nonzero\"/>\n",
                d(&f.points, true)
            ));
        }
        for s in &plane.strokes {
            let (c, a) = paint(s.color);
            out.push_str(&format!(
                "    <path d=\"{}\" fill=\"none\" stroke=\"{c}\" stroke-opacity=\"{a}\" stroke-width=\"{}\" stroke-linecap=\"round\" stroke-linejoin=\"round\"/>\n",
                d(&s.points, s.closed),
                short(s.width)
            ));
        }
        out.push_str("  </g>\n");
    }
    for (plane, sk) in frame.planes.iter().filter_map(|p| p.skeleton.as_ref().map(|s| (p, s))) {
        out.push_str(&format!(
            "  <g id=\"skeleton-{}\" fill=\"none\" stroke=\"#e8402a\">\n",
            sheet.cels[plane.cel].name
        ));
        for p in &sk.pieces {
            for b in [&p.plus, &p.minus] {
                out.push_str(&format!(
                    "    <path d=\"{}\" stroke-width=\"1\" stroke-opacity=\"0.55\"/>\n",
                    d(b, false)
                ));
            }
            out.push_str(&format!("    <path d=\"{}\" stroke-width=\"2\"/>\n", d(&p.core, false)));
        }
        out.push_str("  </g>\n");
    }
    out.push_str("</svg>\n");
    out
}

/// A failure to write output.
#[derive(Debug)]
pub struct ExportError {
    pub path: PathBuf,
    pub message: String,
}

impl fmt::Display for ExportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot write `{}`: {}", self.path.display(), self.message)
    }
}

/// Creates the folder a pattern writes into.
pub fn prepare(pattern: &FramePattern) -> Result<(), ExportError> {
    let path = pattern.path(0);
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => std::fs::create_dir_all(dir).map_err(|e| ExportError {
            path: dir.to_path_buf(),
            message: e.to_string(),
        }),
        _ => Ok(()),
    }
}

/// Writes a file through a `.part` file and a rename.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    let err = |e: std::io::Error| ExportError {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut part = path.as_os_str().to_owned();
    part.push(".part");
    let part = PathBuf::from(part);
    let mut file = std::fs::File::create(&part).map_err(err)?;
    file.write_all(bytes).map_err(err)?;
    drop(file);
    std::fs::rename(&part, path).map_err(err)
}

/// Writes a file, creating its folder first.
pub fn write_file_creating(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| ExportError {
            path: dir.to_path_buf(),
            message: e.to_string(),
        })?;
    }
    write_file(path, bytes)
}

/// Writes one image as PNG with the smallest encoding (sheets are looked at and kept, not streamed).
pub fn write_image(path: &Path, pixmap: &Pixmap) -> Result<(), ExportError> {
    let mut bytes = Vec::new();
    encode_png(pixmap, PngCompression::Best, &mut bytes).map_err(|e| ExportError {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_file_creating(path, &bytes)
}

/// Opens a file for a stream of bytes (an animated preview), creating its folder.
pub fn create_stream(path: &Path) -> Result<Box<dyn Write + Send>, ExportError> {
    let err = |p: &Path, e: std::io::Error| ExportError {
        path: p.to_path_buf(),
        message: e.to_string(),
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| err(dir, e))?;
    }
    let file = std::fs::File::create(path).map_err(|e| err(path, e))?;
    Ok(Box::new(std::io::BufWriter::new(file)))
}

/// Removes a file (a stale golden reference).
pub fn remove_file(path: &Path) -> Result<(), ExportError> {
    std::fs::remove_file(path).map_err(|e| ExportError {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_name_frames() {
        let p = FramePattern::parse("out/shot_####.png").unwrap();
        assert_eq!(p.path(7), PathBuf::from("out/shot_0007.png"));
        assert_eq!(p.path(123456), PathBuf::from("out/shot_123456.png"));
        let p = FramePattern::parse("f%04d.png").unwrap();
        assert_eq!(p.path(12), PathBuf::from("f0012.png"));
        let p = FramePattern::parse("f%d.PNG").unwrap();
        assert_eq!(p.path(12), PathBuf::from("f12.PNG"));
        let p = FramePattern::parse("still.png").unwrap();
        assert!(!p.is_sequence());
        assert_eq!(p.path(3), PathBuf::from("still.png"));
    }

    #[test]
    fn bad_patterns_say_why() {
        assert!(FramePattern::parse("out/shot.tif").unwrap_err().0.contains("`.tif`"));
        assert!(FramePattern::parse("out/shot").is_err());
        assert!(FramePattern::parse("a_##_#.png").is_err());
        assert!(FramePattern::parse("a_##_%02d.png").is_err());
    }
}
