//! Guards the architecture's boundaries (see ARCHITECTURE.md): each outside crate stays in its stage.

use std::path::PathBuf;

fn sources() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut v: Vec<(String, String)> = std::fs::read_dir(&dir)
        .expect("src/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Files whose code (comments aside) mentions `needle`.
fn users(needle: &str) -> Vec<String> {
    sources()
        .into_iter()
        .filter(|(_, text)| {
            text.lines()
                .any(|l| !l.trim_start().starts_with("//") && l.contains(needle))
        })
        .map(|(name, _)| name)
        .collect()
}

#[test]
fn each_outside_crate_stays_in_its_stage() {
    assert_eq!(users("pest"), ["syntax.rs"], "only syntax knows pest");
    assert_eq!(users("rayon"), ["batch.rs"], "only batch knows rayon");
    assert_eq!(
        users("tiny_skia::"),
        [
            "animate.rs",
            "batch.rs",
            "export.rs",
            "overview.rs",
            "raster.rs",
            "verify.rs"
        ],
        "pixels live in raster, overview, animate, export, verify and batch"
    );
    assert_eq!(
        users("codespan_reporting"),
        ["diag.rs", "main.rs"],
        "only diag renders and the CLI prints"
    );
    assert_eq!(users("indicatif"), ["main.rs"], "only the CLI draws progress");
    assert_eq!(
        users("image::"),
        ["animate.rs", "batch.rs", "verify.rs"],
        "image encodes GIF previews and decodes goldens"
    );
}

#[test]
fn only_export_writes_files() {
    for needle in [
        "fs::write",
        "File::create",
        "create_dir",
        "fs::rename",
        "fs::remove_file",
        "OpenOptions",
        ".save(",
    ] {
        let found = users(needle);
        assert!(
            found.iter().all(|f| f == "export.rs"),
            "{needle} outside export: {found:?}"
        );
    }
}

#[test]
fn no_debugging_leftovers() {
    for needle in ["dbg!(", "todo!(", "unimplemented!(", "println!(\"DEBUG"] {
        let found = users(needle);
        assert!(found.is_empty(), "{needle} in {found:?}");
    }
}

#[test]
fn every_module_says_what_it_is_for() {
    for (name, text) in sources() {
        assert!(text.starts_with("//!"), "{name} starts with a `//!` module doc");
    }
}
