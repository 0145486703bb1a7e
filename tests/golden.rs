//! Scenes → pixels against `golden/`: every scene in `scenes/` renders the frames its `verify` names and
//! each is compared with `golden/<scene>/<frame>.png`.
//!
//! Each channel may differ by 1 after un-premultiplying; no pixel may differ more. A failing frame writes
//! `expected | diff | actual` to `target/golden-diff/<scene>_<frame>.png`. A scene without `verify`
//! frames, a missing golden and a golden that no scene verifies all fail.
//! `INBETWEEN_BLESS=1 cargo test --release --test golden` rewrites the references (look at them!).

use image::RgbaImage;
use inbetween::export::{self, PngCompression};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

const TOLERANCE: u8 = 1;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scenes() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("scenes"))
        .expect("scenes/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "dope"))
        .collect();
    v.sort();
    v
}

/// A rendered frame as straight-alpha RGBA.
fn render(sheet: &inbetween::sheet::Sheet, frame: u32) -> RgbaImage {
    let pixmap = inbetween::batch::frame_pixmap(sheet, frame);
    let mut img = RgbaImage::new(pixmap.width(), pixmap.height());
    for (dst, src) in img.pixels_mut().zip(pixmap.pixels()) {
        let c = src.demultiply();
        *dst = image::Rgba([c.red(), c.green(), c.blue(), c.alpha()]);
    }
    img
}

fn encode(img: &RgbaImage) -> Vec<u8> {
    let pixmap = tiny_skia_from(img);
    let mut out = Vec::new();
    export::encode_png(&pixmap, PngCompression::Best, &mut out).expect("encode golden");
    out
}

fn tiny_skia_from(img: &RgbaImage) -> tiny_skia::Pixmap {
    let mut p = tiny_skia::Pixmap::new(img.width(), img.height()).expect("size");
    for (dst, src) in p.pixels_mut().iter_mut().zip(img.pixels()) {
        let [r, g, b, a] = src.0;
        *dst = tiny_skia::ColorU8::from_rgba(r, g, b, a).premultiply();
    }
    p
}

/// Compares two images; `None` when they match within the tolerance, else (differing pixels, largest
/// channel difference).
fn compare(expected: &RgbaImage, actual: &RgbaImage) -> Option<(usize, u8)> {
    let mut count = 0;
    let mut worst = 0;
    for (e, a) in expected.pixels().zip(actual.pixels()) {
        let d = e.0.iter().zip(a.0).map(|(x, y)| x.abs_diff(y)).max().unwrap_or(0);
        if d > TOLERANCE {
            count += 1;
            worst = worst.max(d);
        }
    }
    (count > 0).then_some((count, worst))
}

fn write_diff(path: &Path, expected: &RgbaImage, actual: &RgbaImage) {
    let (w, h) = (expected.width(), expected.height());
    let mut sheet = RgbaImage::new(w * 3, h);
    for (x, y, p) in expected.enumerate_pixels() {
        sheet.put_pixel(x, y, *p);
        let a = actual.get_pixel(x, y);
        let d = p.0.iter().zip(a.0).map(|(u, v)| u.abs_diff(v)).max().unwrap_or(0);
        let shade = if d > TOLERANCE {
            image::Rgba([255, 0, 0, 255])
        } else {
            image::Rgba([d * 60, d * 60, d * 60, 255])
        };
        sheet.put_pixel(x + w, y, shade);
        sheet.put_pixel(x + 2 * w, y, *a);
    }
    std::fs::create_dir_all(path.parent().expect("has parent")).expect("create diff folder");
    sheet.save(path).expect("write diff image");
}

#[test]
fn every_scene_matches_its_golden_frames() {
    let bless = std::env::var_os("INBETWEEN_BLESS").is_some();
    let mut failures = Vec::new();
    let mut expected_files = BTreeSet::new();
    let scenes = scenes();
    assert!(scenes.len() >= 5, "scenes/ should hold the example films");
    for path in scenes {
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .expect("utf-8 name")
            .to_string();
        let text = std::fs::read_to_string(&path).expect("readable scene");
        let checked = inbetween::check(&format!("scenes/{name}.dope"), &text);
        let Some(sheet) = checked.sheet else {
            failures.push(format!(
                "{name}: invalid scene\n{}",
                checked.sources.render(&checked.diagnostics, false)
            ));
            continue;
        };
        if sheet.film.verify.is_empty() {
            failures.push(format!("{name}: no `verify` frames in its film header"));
        }
        for &frame in &sheet.film.verify {
            let golden = root().join("golden").join(&name).join(format!("{frame:04}.png"));
            expected_files.insert(golden.clone());
            let actual = render(&sheet, frame);
            if bless {
                std::fs::create_dir_all(golden.parent().expect("parent")).expect("create golden folder");
                let bytes = encode(&actual);
                let changed = std::fs::read(&golden).ok().map(|old| {
                    image::load_from_memory(&old)
                        .map(|i| compare(&i.to_rgba8(), &actual).is_some())
                        .unwrap_or(true)
                });
                if changed != Some(false) {
                    export::write_file(&golden, &bytes).expect("write golden");
                    eprintln!("blessed {}", golden.display());
                }
                continue;
            }
            let expected = match image::open(&golden) {
                Ok(i) => i.to_rgba8(),
                Err(e) => {
                    failures.push(format!(
                        "{name} frame {frame}: missing golden {} ({e})",
                        golden.display()
                    ));
                    continue;
                }
            };
            if expected.dimensions() != actual.dimensions() {
                failures.push(format!(
                    "{name} frame {frame}: size {:?} differs from the golden's {:?}",
                    actual.dimensions(),
                    expected.dimensions()
                ));
                continue;
            }
            if let Some((count, worst)) = compare(&expected, &actual) {
                let diff = root().join("target/golden-diff").join(format!("{name}_{frame:04}.png"));
                write_diff(&diff, &expected, &actual);
                failures.push(format!(
                    "{name} frame {frame}: {count} pixels differ (largest channel difference {worst}); see {}",
                    diff.display()
                ));
            }
        }
    }
    // Every golden belongs to a scene's verified frame.
    if let Ok(dirs) = std::fs::read_dir(root().join("golden")) {
        for dir in dirs.flatten() {
            for file in std::fs::read_dir(dir.path()).into_iter().flatten().flatten() {
                if !expected_files.contains(&file.path()) {
                    failures.push(format!("stale golden {}: no scene verifies it", file.path().display()));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} golden failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
