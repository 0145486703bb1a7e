//! The vello_cpu backend against tiny-skia, the reference: every golden frame (each scene's `verify`
//! frames) drawn by both, plus the looks the goldens do not cover (lines pass, a `--cels` subset with
//! occluders and skeleton overlays, a transparent background) on the reference film and two_cels. The
//! differences are bounded (largest channel difference, pixels beyond 8 and 32 levels, SSIM of luma in
//! 8×8 windows) and printed: `cargo test --test raster_fidelity -- --nocapture` gives the README's
//! numbers. Then `verify --raster tiny-skia` with the README's tolerance passes on every golden (the
//! goldens are vello's, the default backend's).

use inbetween::batch::{self, Look, VerifyJob};
use inbetween::paint::{Pass, Raster};
use inbetween::verify::{self, Allowance, Tolerance};
use std::path::PathBuf;

/// The tolerance the reference backend's (tiny-skia's) frames meet against the goldens, which the
/// default backend (vello) makes (README, "Rasterisers").
const BACKEND_TOLERANCE: Tolerance = Tolerance {
    channel: 8,
    max_diff_pixels: Allowance::Percent(1.5),
    min_ssim: Some(0.99),
    epsilon: 0.002,
};

/// Bounds every frame keeps: largest channel difference, share of pixels beyond 8 and beyond 32 levels
/// (percent), and the lowest SSIM.
/// Measured (README): at most 84 levels, 1.05% beyond 8, 0.059% beyond 32, SSIM at least 0.9985.
const MAX_CHANNEL: u8 = 96;
const MAX_BEYOND_8: f64 = 1.5;
const MAX_BEYOND_32: f64 = 0.1;
const MIN_SSIM: f64 = 0.995;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scenes() -> Vec<(String, inbetween::model::Sheet)> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root().join("scenes"))
        .expect("scenes/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "dope"))
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            // Through the file loader: a scene may include files and import SVG beside it.
            let sheet = inbetween::check_file(&inbetween::FileLoader, &p)
                .expect("readable scene")
                .sheet
                .expect("valid scene");
            (name, sheet)
        })
        .collect()
}

/// How two premultiplied frames differ.
#[derive(Debug, Clone, Copy)]
struct Stats {
    max: u8,
    beyond_8: u64,
    beyond_32: u64,
    pixels: u64,
    ssim: f64,
}

impl Stats {
    fn percent(&self, n: u64) -> f64 {
        100.0 * n as f64 / self.pixels as f64
    }
}

fn compare(a: &tiny_skia::Pixmap, b: &tiny_skia::Pixmap) -> Stats {
    assert_eq!((a.width(), a.height()), (b.width(), b.height()));
    let (mut max, mut beyond_8, mut beyond_32) = (0u8, 0, 0);
    for (p, q) in a.data().chunks_exact(4).zip(b.data().chunks_exact(4)) {
        let d = p.iter().zip(q).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
        max = max.max(d);
        beyond_8 += u64::from(d > 8);
        beyond_32 += u64::from(d > 32);
    }
    Stats {
        max,
        beyond_8,
        beyond_32,
        pixels: u64::from(a.width()) * u64::from(a.height()),
        ssim: ssim_luma(a, b),
    }
}

/// Rec. 601 luma of a premultiplied pixel (its colour over black), 0-255.
fn luma(p: &[u8]) -> f64 {
    0.299 * f64::from(p[0]) + 0.587 * f64::from(p[1]) + 0.114 * f64::from(p[2])
}

/// Mean SSIM of luma over non-overlapping 8×8 windows (the last partial row and column of windows are
/// left out), with the usual constants for 8-bit values.
fn ssim_luma(a: &tiny_skia::Pixmap, b: &tiny_skia::Pixmap) -> f64 {
    const C1: f64 = (0.01 * 255.0) * (0.01 * 255.0);
    const C2: f64 = (0.03 * 255.0) * (0.03 * 255.0);
    let (w, h) = (a.width() as usize, a.height() as usize);
    let (da, db) = (a.data(), b.data());
    let (mut sum, mut windows) = (0.0, 0usize);
    for wy in 0..h / 8 {
        for wx in 0..w / 8 {
            let (mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for y in wy * 8..wy * 8 + 8 {
                for x in wx * 8..wx * 8 + 8 {
                    let i = (y * w + x) * 4;
                    let (p, q) = (luma(&da[i..i + 4]), luma(&db[i..i + 4]));
                    sx += p;
                    sy += q;
                    sxx += p * p;
                    syy += q * q;
                    sxy += p * q;
                }
            }
            let n = 64.0;
            let (mx, my) = (sx / n, sy / n);
            let (vx, vy, cov) = (sxx / n - mx * mx, syy / n - my * my, sxy / n - mx * my);
            sum += ((2.0 * mx * my + C1) * (2.0 * cov + C2)) / ((mx * mx + my * my + C1) * (vx + vy + C2));
            windows += 1;
        }
    }
    if windows == 0 { 1.0 } else { sum / windows as f64 }
}

#[test]
fn the_ssim_of_the_test_is_one_for_equal_frames_and_less_for_different_ones() {
    let mut a = tiny_skia::Pixmap::new(32, 32).unwrap();
    a.fill(tiny_skia::Color::WHITE);
    let mut b = a.clone();
    assert!((ssim_luma(&a, &b) - 1.0).abs() < 1e-12);
    for (i, p) in b.data_mut().chunks_exact_mut(4).enumerate() {
        if i % 3 == 0 {
            p[..3].fill(0);
        }
    }
    assert!(ssim_luma(&a, &b) < 0.5);
}

#[test]
fn vello_draws_every_golden_frame_within_the_bounds_of_tiny_skia() {
    let mut worst: Option<(String, Stats)> = None;
    let mut failures = Vec::new();
    let mut check = |label: String, reference: &tiny_skia::Pixmap, vello: &tiny_skia::Pixmap| {
        let s = compare(reference, vello);
        println!(
            "{label:<32} max {:>3}  >8 {:>6} ({:.3}%)  >32 {:>5} ({:.3}%)  ssim {:.5}",
            s.max,
            s.beyond_8,
            s.percent(s.beyond_8),
            s.beyond_32,
            s.percent(s.beyond_32),
            s.ssim
        );
        if s.max > MAX_CHANNEL
            || s.percent(s.beyond_8) > MAX_BEYOND_8
            || s.percent(s.beyond_32) > MAX_BEYOND_32
            || s.ssim < MIN_SSIM
        {
            failures.push(format!("{label}: {s:?}"));
        }
        if worst.as_ref().is_none_or(|(_, w)| s.ssim < w.ssim) {
            worst = Some((label, s));
        }
    };
    for (name, sheet) in scenes() {
        let mut looks = vec![("composite", Look::default())];
        if name == "reference" || name == "two_cels" || name.starts_with("limb") {
            looks.extend([
                (
                    "lines",
                    Look {
                        pass: Pass::Lines,
                        ..Look::default()
                    },
                ),
                (
                    "surfaces",
                    Look {
                        pass: Pass::Surfaces,
                        ..Look::default()
                    },
                ),
                (
                    "cels+occluders+skeletons",
                    Look {
                        cels: Some(vec![sheet.cels.len() - 1]),
                        show_skeletons: true,
                        ..Look::default()
                    },
                ),
                (
                    "transparent",
                    Look {
                        transparent: true,
                        ..Look::default()
                    },
                ),
            ]);
        }
        for &frame in &sheet.film.verify {
            for (look_name, look) in &looks {
                let reference = batch::frame_pixmap_with(
                    &sheet,
                    frame,
                    &Look {
                        raster: Raster::TinySkia,
                        ..look.clone()
                    },
                );
                let vello = batch::frame_pixmap_with(
                    &sheet,
                    frame,
                    &Look {
                        raster: Raster::Vello,
                        ..look.clone()
                    },
                );
                check(format!("{name} {frame} {look_name}"), &reference, &vello);
            }
        }
    }
    if let Some((label, s)) = &worst {
        println!("lowest SSIM: {label}: {s:?}");
    }
    assert!(failures.is_empty(), "beyond the bounds:\n{}", failures.join("\n"));
}

#[test]
fn tiny_skia_passes_verify_against_the_vello_goldens_with_the_stated_tolerance() {
    let diff = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for (name, sheet) in scenes() {
        let job = VerifyJob {
            sheet: &sheet,
            scene: &name,
            frames: sheet.film.verify.clone(),
            frames_from_scene: true,
            golden: &root().join("golden"),
            diff_dir: diff.path(),
            tolerance: BACKEND_TOLERANCE,
            update: false,
            exr: false,
            threads: None,
            raster: Raster::TinySkia,
        };
        for r in batch::verify(&job).expect("verify") {
            if !r.verdict.passed() {
                failures.push(verify::describe(&r));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
