//! Expected against actual pixels → a verdict: pure comparison (un-premultiplied, per-channel
//! tolerance, pixel allowance, SSIM via image-compare; linear-light floats for EXR goldens) and diff
//! images.

use crate::export::linear_premultiplied;
use image::{Rgba, RgbaImage};
use std::path::PathBuf;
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
            planes: linear_premultiplied(pixmap),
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
