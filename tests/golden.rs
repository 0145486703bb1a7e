//! Scenes → pixels against `golden/`, through the same code path as `inbetween verify`: every scene in
//! `scenes/` renders the frames its `verify` names and each is compared with `golden/<scene>/<frame>.png`
//! (each channel may differ by 1 after un-premultiplying). A failing frame writes `expected | diff |
//! actual` to `target/golden-diff/<scene>/<frame>.png`. A scene without `verify` frames, a missing
//! golden, a golden that no frame verifies and a golden folder without a scene all fail.
//! `INBETWEEN_BLESS=1 cargo test --release --test golden` rewrites the references (look at them!).

use inbetween::batch::{self, VerifyJob};
use inbetween::verify::{self, Tolerance};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_scene_matches_its_golden_frames() {
    let bless = std::env::var_os("INBETWEEN_BLESS").is_some_and(|v| v != "0");
    let golden = root().join("golden");
    let diff_dir = root().join("target/golden-diff");
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(root().join("scenes"))
        .expect("scenes/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "dope"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 5, "scenes/ holds the example films");
    let mut failures = Vec::new();
    let mut names = Vec::new();
    for path in scenes {
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .expect("utf-8 name")
            .to_string();
        // Through the file loader: a scene may include files and import SVG artwork beside it.
        let scene = PathBuf::from(format!("scenes/{name}.dope"));
        let checked = inbetween::check_file(&inbetween::FileLoader, &scene).expect("readable scene");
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
        let job = VerifyJob {
            sheet: &sheet,
            scene: &name,
            frames: sheet.film.verify.clone(),
            frames_from_scene: true,
            golden: &golden,
            diff_dir: &diff_dir,
            tolerance: Tolerance::default(),
            update: bless,
            exr: false,
            threads: None,
            raster: Default::default(),
        };
        for r in batch::verify(&job).expect("verify writes its diff images") {
            if bless {
                eprintln!("{}", verify::describe(&r));
            }
            if !r.verdict.passed() {
                failures.push(verify::describe(&r));
            }
        }
        names.push(name);
    }
    for dir in std::fs::read_dir(&golden).expect("golden/ exists").flatten() {
        let folder = dir.file_name().to_string_lossy().into_owned();
        // `golden/sheets/` holds the onion and contact sheets of tests/previews.rs.
        if !names.contains(&folder) && folder != "sheets" {
            failures.push(format!(
                "golden/{folder}: no scene `scenes/{folder}.dope` verifies these references"
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} golden failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
