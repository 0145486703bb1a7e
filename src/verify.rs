//! Rendered frames against golden references → verdicts, diff images and reports (`inbetween verify`).
//!
//! Golden verification is deterministic by construction: frames are byte-reproducible, so the default
//! tolerance only absorbs rounding (each channel may differ by 1 after un-premultiplying alpha). A
//! failing frame gets an `expected | diff | actual` image; a run can also write a self-contained HTML
//! report and JUnit XML. Comparison is pure; `batch` renders the frames and `export` writes the files.

use crate::diag::edit_distance;
use base64::Engine;
use image::{Rgba, RgbaImage};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use tiny_skia::Pixmap;

/// How much a frame may differ from its golden and still pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// The largest per-channel difference (0-255) that does not count a pixel as differing.
    pub channel: u8,
    /// How many differing pixels are allowed.
    pub max_diff_pixels: Allowance,
    /// With a value, a frame whose pixels differ still passes when its SSIM (structural similarity,
    /// 1 = identical) is at least this: a perceptual measure for rigs whose anti-aliasing may change.
    pub min_ssim: Option<f64>,
    /// For EXR goldens: the largest difference of a linear-light sample that still counts as equal.
    pub epsilon: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance {
            channel: 1,
            max_diff_pixels: Allowance::Pixels(0),
            epsilon: 0.002,
            min_ssim: None,
        }
    }
}

/// A number of differing pixels allowed: absolute, or a percentage of the frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Allowance {
    Pixels(u64),
    Percent(f64),
}

impl Allowance {
    /// Parses `N` or `P%`.
    pub fn parse(text: &str) -> Result<Allowance, String> {
        if let Some(p) = text.strip_suffix('%') {
            match p.trim().parse::<f64>() {
                Ok(v) if (0.0..=100.0).contains(&v) => Ok(Allowance::Percent(v)),
                _ => Err(format!("`{text}` is not a percentage from 0% to 100%")),
            }
        } else {
            text.trim()
                .parse::<u64>()
                .map(Allowance::Pixels)
                .map_err(|_| format!("`{text}` is not a pixel count or a percentage like `0.5%`"))
        }
    }

    fn allows(self, differing: u64, total: u64) -> bool {
        match self {
            Allowance::Pixels(n) => differing <= n,
            Allowance::Percent(p) => (differing as f64) <= p / 100.0 * total as f64,
        }
    }
}

/// How two same-sized images differ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Difference {
    /// Pixels with some channel differing by more than the tolerance.
    pub pixels: u64,
    /// The largest channel difference anywhere.
    pub largest: u8,
    pub total: u64,
    /// For EXR goldens: the largest difference of a linear-light sample (`largest` is it in 8-bit steps).
    pub linear: Option<f64>,
}

/// Compares two same-sized straight-alpha images channel by channel.
pub fn difference(expected: &RgbaImage, actual: &RgbaImage, channel: u8) -> Difference {
    let mut pixels = 0;
    let mut largest = 0;
    for (e, a) in expected.pixels().zip(actual.pixels()) {
        let d = e.0.iter().zip(a.0).map(|(x, y)| x.abs_diff(y)).max().unwrap_or(0);
        largest = largest.max(d);
        if d > channel {
            pixels += 1;
        }
    }
    Difference {
        pixels,
        largest,
        total: u64::from(expected.width()) * u64::from(expected.height()),
        linear: None,
    }
}

/// A frame in linear light with premultiplied alpha, as an EXR holds it: four planes R, G, B, A.
#[derive(Debug, Clone, PartialEq)]
pub struct Linear {
    pub width: u32,
    pub height: u32,
    pub planes: [Vec<f32>; 4],
}

impl Linear {
    pub fn from_pixmap(pixmap: &Pixmap) -> Linear {
        Linear {
            width: pixmap.width(),
            height: pixmap.height(),
            planes: crate::export::linear_premultiplied(pixmap),
        }
    }

    /// Back to 8-bit straight sRGB, for diff images and reports.
    pub fn to_image(&self) -> RgbaImage {
        let encode = |v: f32| {
            let v = f64::from(v.clamp(0.0, 1.0));
            let s = if v <= 0.0031308 {
                v * 12.92
            } else {
                1.055 * v.powf(1.0 / 2.4) - 0.055
            };
            (s * 255.0).round() as u8
        };
        let [r, g, b, a] = &self.planes;
        RgbaImage::from_fn(self.width, self.height, |x, y| {
            let i = (y * self.width + x) as usize;
            let alpha = a[i];
            let straight = |v: f32| if alpha > 0.0 { encode(v / alpha) } else { 0 };
            Rgba([
                straight(r[i]),
                straight(g[i]),
                straight(b[i]),
                (alpha.clamp(0.0, 1.0) * 255.0).round() as u8,
            ])
        })
    }
}

/// Reads the `R G B A` channels of an EXR golden (its first layer) as floats.
pub fn read_exr(path: &Path) -> std::result::Result<Linear, String> {
    use exr::prelude::read_all_flat_layers_from_file;
    let image = read_all_flat_layers_from_file(path).map_err(|e| e.to_string())?;
    let layer = image.layer_data.first().ok_or("the file has no layer")?;
    let plane = |name: &str| -> std::result::Result<Vec<f32>, String> {
        layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name == *name)
            .map(|c| c.sample_data.values_as_f32().collect())
            .ok_or_else(|| format!("the file has no `{name}` channel"))
    };
    let size = layer.size;
    Ok(Linear {
        width: size.0 as u32,
        height: size.1 as u32,
        planes: [plane("R")?, plane("G")?, plane("B")?, plane("A")?],
    })
}

/// Decides a frame against an EXR golden: samples (linear light) differing by more than `epsilon` count
/// their pixel as differing.
pub fn judge_linear(expected: &Linear, actual: &Linear, tolerance: &Tolerance) -> Verdict {
    if (expected.width, expected.height) != (actual.width, actual.height) {
        return Verdict::SizeChanged {
            expected: (expected.width, expected.height),
            actual: (actual.width, actual.height),
        };
    }
    let n = (expected.width * expected.height) as usize;
    let mut pixels = 0;
    let mut worst = 0.0f64;
    for i in 0..n {
        let d = (0..4)
            .map(|c| f64::from((expected.planes[c][i] - actual.planes[c][i]).abs()))
            .fold(0.0, f64::max);
        worst = worst.max(d);
        if d > tolerance.epsilon {
            pixels += 1;
        }
    }
    let difference = Difference {
        pixels,
        largest: (worst * 255.0).round().min(255.0) as u8,
        total: n as u64,
        linear: Some(worst),
    };
    if tolerance.max_diff_pixels.allows(pixels, n as u64) {
        Verdict::Pass { difference, ssim: None }
    } else {
        Verdict::Fail {
            difference,
            ssim: None,
            diff: PathBuf::new(),
        }
    }
}

/// Structural similarity of the colour channels (the minimum over R, G, B), 1 for identical images.
pub fn ssim(expected: &RgbaImage, actual: &RgbaImage) -> f64 {
    let rgb = |i: &RgbaImage| image::DynamicImage::ImageRgba8(i.clone()).to_rgb8();
    image_compare::rgb_similarity_structure(&image_compare::Algorithm::MSSIMSimple, &rgb(expected), &rgb(actual))
        .map_or(0.0, |s| s.score)
}

/// What became of one verified frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Within the tolerance (`difference` says by how much it still differs, if at all).
    Pass { difference: Difference, ssim: Option<f64> },
    /// Beyond the tolerance; the diff image was written to `diff`.
    Fail {
        difference: Difference,
        ssim: Option<f64>,
        diff: PathBuf,
    },
    /// The frame's size is not the golden's.
    SizeChanged { expected: (u32, u32), actual: (u32, u32) },
    /// There is no golden for this frame.
    Missing,
    /// The golden exists but cannot be decoded.
    Unreadable(String),
    /// A golden no verified frame uses (found when the frames come from the scene's `verify`).
    Stale,
    /// `--update`: the golden was written (it was missing, or it differed).
    Updated { was: Option<Difference> },
    /// `--update`: a stale golden was removed.
    Removed,
}

impl Verdict {
    pub fn passed(&self) -> bool {
        matches!(self, Verdict::Pass { .. } | Verdict::Updated { .. } | Verdict::Removed)
    }
}

/// One frame's result.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameResult {
    pub scene: String,
    /// `None` for a stale golden that belongs to no frame.
    pub frame: Option<u32>,
    pub golden: PathBuf,
    pub verdict: Verdict,
    /// The expected, diff and actual images as PNG, for reports (failing frames only).
    pub images: Option<[Vec<u8>; 3]>,
}

/// The golden of a frame: `DIR/<scene>/<frame, 4 digits>.png`.
pub fn golden_path(dir: &Path, scene: &str, frame: u32) -> PathBuf {
    dir.join(scene).join(format!("{frame:04}.png"))
}

/// The EXR golden of a frame: `DIR/<scene>/<frame, 4 digits>.exr`, compared as floats.
pub fn golden_exr_path(dir: &Path, scene: &str, frame: u32) -> PathBuf {
    dir.join(scene).join(format!("{frame:04}.exr"))
}

/// A premultiplied pixmap as a straight-alpha image.
pub fn straight(pixmap: &Pixmap) -> RgbaImage {
    let mut img = RgbaImage::new(pixmap.width(), pixmap.height());
    for (dst, src) in img.pixels_mut().zip(pixmap.pixels()) {
        let c = src.demultiply();
        *dst = Rgba([c.red(), c.green(), c.blue(), c.alpha()]);
    }
    img
}

/// `expected | diff | actual` side by side: in the diff, pixels beyond the tolerance are red, the
/// others the expected image faded.
pub fn diff_image(expected: &RgbaImage, actual: &RgbaImage, channel: u8) -> RgbaImage {
    let (w, h) = expected.dimensions();
    let mut out = RgbaImage::from_pixel(w * 3, h, Rgba([0, 0, 0, 255]));
    for (x, y, e) in expected.enumerate_pixels() {
        let a = actual.get_pixel(x, y);
        out.put_pixel(x, y, *e);
        out.put_pixel(x + 2 * w, y, *a);
        let d = e.0.iter().zip(a.0).map(|(p, q)| p.abs_diff(q)).max().unwrap_or(0);
        let shade = if d > channel {
            Rgba([255, 0, 0, 255])
        } else {
            let luma = (u16::from(e.0[0]) + u16::from(e.0[1]) + u16::from(e.0[2])) / 3;
            let faded = (255 - (255 - luma) / 4) as u8;
            Rgba([faded, faded, faded, 255])
        };
        out.put_pixel(x + w, y, shade);
    }
    out
}

/// Encodes an image as PNG (the smallest the encoder makes: references are committed).
pub fn png_bytes(img: &RgbaImage) -> Vec<u8> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, img.width(), img.height());
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::High);
    // Writing to memory: an error here is a bug in the encoder's use, not a user error.
    let mut writer = encoder.write_header().expect("PNG header to memory");
    writer.write_image_data(img.as_raw()).expect("PNG data to memory");
    writer.finish().expect("PNG end to memory");
    out
}

/// Decides a frame against its decoded golden. Returns the verdict without the diff path filled in
/// (the caller writes the diff image and sets it).
pub fn judge(expected: &RgbaImage, actual: &RgbaImage, tolerance: &Tolerance) -> Verdict {
    if expected.dimensions() != actual.dimensions() {
        return Verdict::SizeChanged {
            expected: expected.dimensions(),
            actual: actual.dimensions(),
        };
    }
    let difference = difference(expected, actual, tolerance.channel);
    if tolerance.max_diff_pixels.allows(difference.pixels, difference.total) {
        return Verdict::Pass { difference, ssim: None };
    }
    let score = ssim(expected, actual);
    if tolerance.min_ssim.is_some_and(|min| score >= min) {
        return Verdict::Pass {
            difference,
            ssim: Some(score),
        };
    }
    Verdict::Fail {
        difference,
        ssim: Some(score),
        diff: PathBuf::new(),
    }
}

/// The line printed for a result.
pub fn describe(r: &FrameResult) -> String {
    let at = match r.frame {
        Some(f) => format!("{} frame {f}", r.scene),
        None => r.scene.clone(),
    };
    let golden = r.golden.display();
    match &r.verdict {
        Verdict::Pass { difference, ssim } => {
            let mut s = format!("pass     {at}");
            if difference.pixels > 0 {
                let _ = write!(s, " ({}, within the allowance", pixels_differ(difference.pixels));
                if let Some(v) = ssim {
                    let _ = write!(s, "; ssim {v:.5}");
                }
                s.push(')');
            }
            s
        }
        Verdict::Fail { difference, ssim, diff } => format!(
            "FAIL     {at}: {} (largest {}{}); diff written to {}",
            pixels_differ(difference.pixels),
            difference
                .linear
                .map_or(format!("channel difference {}", difference.largest), |v| format!(
                    "linear difference {v:.5}"
                )),
            ssim.map_or(String::new(), |v| format!(", ssim {v:.5}")),
            diff.display()
        ),
        Verdict::SizeChanged { expected, actual } => format!(
            "FAIL     {at}: the frame is {} x {} but the golden {golden} is {} x {}",
            actual.0, actual.1, expected.0, expected.1
        ),
        Verdict::Missing => format!("FAIL     {at}: no golden at {golden} (bless it with --update)"),
        Verdict::Unreadable(e) => format!("FAIL     {at}: cannot read the golden {golden}: {e}"),
        Verdict::Stale => format!("FAIL     {at}: the golden {golden} is verified by no frame of the scene"),
        Verdict::Updated { was: None } => format!("new      {at}: wrote {golden}"),
        Verdict::Updated { was: Some(d) } => {
            format!(
                "updated  {at}: {} (largest channel difference {}); wrote {golden}",
                pixels_differ(d.pixels),
                d.largest
            )
        }
        Verdict::Removed => format!("removed  {at}: {golden} was verified by no frame"),
    }
}

fn pixels_differ(n: u64) -> String {
    if n == 1 {
        "1 pixel differs".into()
    } else {
        format!("{n} pixels differ")
    }
}

/// Counts of a run.
pub fn summary(results: &[FrameResult]) -> String {
    let failed = results.iter().filter(|r| !r.verdict.passed()).count();
    let updated = results
        .iter()
        .filter(|r| matches!(r.verdict, Verdict::Updated { .. } | Verdict::Removed))
        .count();
    let passed = results.len() - failed - updated;
    let mut s = format!("{passed} passed, {failed} failed");
    if updated > 0 {
        let _ = write!(s, ", {updated} updated");
    }
    s
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// A self-contained HTML page: a summary table and, for each failing frame, expected | diff | actual.
pub fn html_report(results: &[FrameResult]) -> String {
    let b64 = |png: &[u8]| base64::engine::general_purpose::STANDARD.encode(png);
    let mut h = String::from(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>inbetween verify</title>\n<style>\
         body{font:14px system-ui,sans-serif;margin:2em;color:#222}table{border-collapse:collapse}\
         td,th{border:1px solid #ccc;padding:4px 8px;text-align:left}.fail{color:#b00;font-weight:bold}\
         .pass{color:#070}figure{margin:1em 0}img{max-width:100%;image-rendering:pixelated;border:1px solid #ccc}\
         </style></head><body>\n<h1>inbetween verify</h1>\n",
    );
    let _ = writeln!(
        h,
        "<p>{}</p>\n<table><tr><th>scene</th><th>frame</th><th>result</th><th>details</th></tr>",
        escape(&summary(results))
    );
    for r in results {
        let class = if r.verdict.passed() { "pass" } else { "fail" };
        let word = if r.verdict.passed() { "pass" } else { "fail" };
        let frame = r.frame.map_or("—".to_string(), |f| f.to_string());
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{frame}</td><td class=\"{class}\">{word}</td><td>{}</td></tr>",
            escape(&r.scene),
            escape(&describe(r))
        );
    }
    h.push_str("</table>\n");
    for r in results.iter().filter(|r| !r.verdict.passed()) {
        if let (Some(frame), Some([expected, diff, actual])) = (r.frame, &r.images) {
            let _ = writeln!(
                h,
                "<h2 id=\"{0}-{frame}\">{0} frame {frame}</h2>\n<p>{1}</p>\n<figure><img alt=\"expected | diff | actual\" \
                 src=\"data:image/png;base64,{2}\"><figcaption>expected | diff | actual</figcaption></figure>",
                escape(&r.scene),
                escape(&describe(r)),
                b64(diff)
            );
            let _ = writeln!(
                h,
                "<details><summary>expected and actual alone</summary><img alt=\"expected\" src=\"data:image/png;base64,{}\"> \
                 <img alt=\"actual\" src=\"data:image/png;base64,{}\"></details>",
                b64(expected),
                b64(actual)
            );
        }
    }
    h.push_str("</body></html>\n");
    h
}

/// JUnit XML: one test suite per scene, one test case per frame.
pub fn junit(results: &[FrameResult]) -> String {
    let mut scenes: Vec<&str> = results.iter().map(|r| r.scene.as_str()).collect();
    scenes.dedup();
    let failures = results.iter().filter(|r| !r.verdict.passed()).count();
    let mut x = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"inbetween verify\" tests=\"{}\" failures=\"{failures}\">\n",
        results.len()
    );
    for scene in scenes {
        let cases: Vec<&FrameResult> = results.iter().filter(|r| r.scene == scene).collect();
        let failed = cases.iter().filter(|r| !r.verdict.passed()).count();
        let _ = writeln!(
            x,
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{failed}\">",
            escape(scene),
            cases.len()
        );
        for r in cases {
            let name = r
                .frame
                .map_or_else(|| format!("golden {}", r.golden.display()), |f| format!("frame {f}"));
            let _ = write!(
                x,
                "    <testcase classname=\"{}\" name=\"{}\"",
                escape(scene),
                escape(&name)
            );
            if r.verdict.passed() {
                x.push_str("/>\n");
            } else {
                let _ = writeln!(
                    x,
                    ">\n      <failure message=\"{}\"/>\n    </testcase>",
                    escape(&describe(r))
                );
            }
        }
        x.push_str("  </testsuite>\n");
    }
    x.push_str("</testsuites>\n");
    x
}

/// Files in a scene's golden folder that no frame in `frames` uses.
pub fn stale_goldens(dir: &Path, scene: &str, frames: &[u32]) -> Vec<PathBuf> {
    let mut stale: Vec<PathBuf> = std::fs::read_dir(dir.join(scene))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            !frames
                .iter()
                .any(|&f| golden_path(dir, scene, f) == *p || golden_exr_path(dir, scene, f) == *p)
        })
        .collect();
    stale.sort();
    stale
}

/// "Did you mean" for a scene folder name (a renamed scene leaves its goldens under the old name).
pub fn similar_folder(dir: &Path, scene: &str) -> Option<String> {
    std::fs::read_dir(dir)
        .ok()?
        .flatten()
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| n != scene && edit_distance(n, scene) <= 2)
        .min()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(w: u32, h: u32, v: u8) -> RgbaImage {
        RgbaImage::from_pixel(w, h, Rgba([v, v, v, 255]))
    }

    #[test]
    fn one_level_passes_at_the_default_tolerance() {
        let t = Tolerance::default();
        assert!(judge(&solid(8, 8, 100), &solid(8, 8, 101), &t).passed());
        assert!(!judge(&solid(8, 8, 100), &solid(8, 8, 102), &t).passed());
    }

    #[test]
    fn allowances_count_pixels_or_percent() {
        let mut actual = solid(10, 10, 0);
        actual.put_pixel(0, 0, Rgba([255, 255, 255, 255]));
        let expected = solid(10, 10, 0);
        let with = |a| Tolerance {
            max_diff_pixels: a,
            ..Tolerance::default()
        };
        assert!(judge(&expected, &actual, &with(Allowance::Pixels(1))).passed());
        assert!(judge(&expected, &actual, &with(Allowance::Percent(1.0))).passed());
        assert!(!judge(&expected, &actual, &with(Allowance::Percent(0.5))).passed());
        assert_eq!(Allowance::parse("0.5%"), Ok(Allowance::Percent(0.5)));
        assert_eq!(Allowance::parse("12"), Ok(Allowance::Pixels(12)));
        assert!(Allowance::parse("120%").is_err());
        assert!(Allowance::parse("x").is_err());
    }

    #[test]
    fn sizes_must_match() {
        let v = judge(&solid(8, 8, 0), &solid(8, 9, 0), &Tolerance::default());
        assert_eq!(
            v,
            Verdict::SizeChanged {
                expected: (8, 8),
                actual: (8, 9)
            }
        );
    }

    #[test]
    fn ssim_can_pass_a_frame_whose_pixels_differ() {
        let expected = RgbaImage::from_fn(32, 32, |x, y| Rgba([((x * 8) % 256) as u8, (y * 8) as u8, 90, 255]));
        let mut actual = expected.clone();
        actual.put_pixel(3, 3, Rgba([0, 0, 0, 255]));
        let strict = Tolerance::default();
        assert!(!judge(&expected, &actual, &strict).passed());
        let perceptual = Tolerance {
            min_ssim: Some(0.9),
            ..strict
        };
        assert!(judge(&expected, &actual, &perceptual).passed());
        assert!(ssim(&expected, &expected) > 0.9999);
    }

    #[test]
    fn reports_name_failures() {
        let fail = FrameResult {
            scene: "ball<1>".into(),
            frame: Some(3),
            golden: PathBuf::from("golden/ball/0003.png"),
            verdict: Verdict::Missing,
            images: None,
        };
        let pass = FrameResult {
            frame: Some(4),
            verdict: Verdict::Pass {
                difference: Difference {
                    pixels: 0,
                    largest: 0,
                    total: 1,
                    linear: None,
                },
                ssim: None,
            },
            ..fail.clone()
        };
        let x = junit(&[fail.clone(), pass.clone()]);
        assert!(x.contains("tests=\"2\" failures=\"1\""));
        assert!(x.contains("name=\"ball&lt;1&gt;\""));
        let h = html_report(&[fail, pass]);
        assert!(h.contains("1 passed, 1 failed"));
        assert!(h.contains("no golden at golden/ball/0003.png"));
    }
}
