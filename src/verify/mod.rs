//! Rendered frames against golden references → verdicts, diff images and reports (`inbetween verify`).
//!
//! Golden verification is deterministic by construction: frames are byte-reproducible, so the default
//! tolerance only absorbs rounding (each channel may differ by 1 after un-premultiplying alpha). A
//! failing frame gets an `expected | diff | actual` image; a run can also write a self-contained HTML
//! report and JUnit XML. Comparison is pure (`judge`); `golden` is the one flow that reads, judges and (re)writes a golden
//! for PNG and EXR alike; `report` words the results. `batch` renders the frames; `export` writes files.

mod golden;
mod judge;
mod report;

pub use golden::{
    VerifyJob, change_of, check_frame, golden_exr_path, golden_path, read_exr, similar_folder, stale_goldens,
};
pub use judge::{
    Allowance, Difference, Linear, Tolerance, Verdict, diff_image, difference, judge, judge_linear, ssim, straight,
};
pub use report::{describe, html_report, junit, summary};

use crate::export::{PngCompression, encode_rgba};
use image::RgbaImage;
use std::path::PathBuf;

/// Why a frame differs from its golden, told by the key the golden was blessed with
/// (`GOLDEN/<scene>/keys.json`); a golden without a recorded key is judged without one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Change {
    /// The frame's key is not the golden's: what the frame shows changed (re-bless if intended).
    Scene,
    /// The same key as the golden's, other pixels: the renderer changed — a regression, unless
    /// `export::OUTPUT_VERSION` is raised with the change.
    Renderer,
    /// The goldens were blessed by another output version of the renderer (`was`).
    Output { was: u32 },
}

/// One frame's result.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameResult {
    pub scene: String,
    /// `None` for a stale golden that belongs to no frame.
    pub frame: Option<u32>,
    pub golden: PathBuf,
    pub verdict: Verdict,
    /// For a frame that differs from its golden: why, when the golden's key is recorded.
    pub change: Option<Change>,
    /// The expected, diff and actual images as PNG, for reports (failing frames only).
    pub images: Option<[Vec<u8>; 3]>,
}

/// Encodes an image as PNG (the smallest the encoder makes: references are committed).
pub fn png_bytes(img: &RgbaImage) -> Vec<u8> {
    let mut out = Vec::new();
    // Writing to memory: an error here is a bug in the encoder's use, not a user error.
    encode_rgba(img.width(), img.height(), img.as_raw(), PngCompression::Best, &mut out).expect("PNG to memory");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgba;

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
            change: None,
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
