//! Diagnostics, data-driven: every scene in `tests/bad/` must fail to check and every scene in
//! `tests/warn/` must check with warnings only; the rendered diagnostics of each are snapshots in
//! `tests/snapshots/` (`INSTA_UPDATE=always cargo test --release --test diagnostics` rewrites them: read
//! every changed one).
//!
//! Each scene starts with a `# ` comment saying what it checks. Scenes are checked under the name
//! `tests/<dir>/<file>` so that snapshots do not depend on where the repository lives.

use inbetween::diag::{Diagnostic, Severity, error_count};
use std::path::Path;

/// The errors that `tests/bad/many_errors.dope` holds, each independent of the others.
const MANY_ERRORS: usize = 8;
/// The broken blocks of `tests/bad/many_syntax_errors.dope`: parsing recovers after each.
const MANY_SYNTAX_ERRORS: usize = 2;

/// Reads a scene and checks it under its stable relative name.
fn check(dir: &str, path: &Path) -> (String, inbetween::Checked) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let file = path.file_name().expect("a file name").to_string_lossy();
    let name = format!("tests/{dir}/{file}");
    assert!(
        text.starts_with("# "),
        "{name} should start with a `# ` comment saying what it checks"
    );
    // Through the file loader, as the CLI reads it: fixtures include files and import SVG beside them.
    let checked =
        inbetween::check_source(&inbetween::FileLoader, Path::new(&name), &text, &[]).expect("no folders to allow");
    (name, checked)
}

/// What every message must look like: lowercase start, no trailing period, a span inside the file.
fn assert_well_formed(name: &str, sources: &inbetween::diag::Sources, diagnostics: &[Diagnostic]) {
    for d in diagnostics {
        let first = d.message.chars().next().expect("a message is not empty");
        assert!(
            !first.is_uppercase(),
            "{name}: message should start lowercase: {:?}",
            d.message
        );
        assert!(
            !d.message.ends_with('.'),
            "{name}: message should not end with a period: {:?}",
            d.message
        );
        for span in std::iter::once(&d.span).chain(d.related.iter().map(|(s, _)| s)) {
            let text_len = sources.text(span.file).len();
            assert!(
                span.start <= span.end && span.end as usize <= text_len,
                "{name}: span {span:?} outside the file ({text_len} bytes): {:?}",
                d.message
            );
        }
    }
}

#[test]
fn bad_scenes_report_errors() {
    insta::glob!("bad/*.dope", |path| {
        let (name, checked) = check("bad", path);
        let rendered = checked.sources.render(&checked.diagnostics, false);
        let errors = error_count(&checked.diagnostics);
        assert!(errors >= 1, "{name} should have errors:\n{rendered}");
        assert!(checked.sheet.is_none(), "{name} has errors but still gave a sheet");
        assert_well_formed(&name, &checked.sources, &checked.diagnostics);
        if name.ends_with("/many_errors.dope") {
            assert!(
                errors >= MANY_ERRORS,
                "{name}: {errors} errors reported, {MANY_ERRORS} expected:\n{rendered}"
            );
        }
        if name.ends_with("/many_syntax_errors.dope") {
            assert!(
                errors >= MANY_SYNTAX_ERRORS,
                "{name}: {errors} errors reported, {MANY_SYNTAX_ERRORS} expected:\n{rendered}"
            );
        }
        insta::assert_snapshot!(rendered);
    });
}

#[test]
fn warned_scenes_still_check() {
    insta::glob!("warn/*.dope", |path| {
        let (name, checked) = check("warn", path);
        let rendered = checked.sources.render(&checked.diagnostics, false);
        assert_eq!(
            error_count(&checked.diagnostics),
            0,
            "{name} should have no errors:\n{rendered}"
        );
        let warnings = checked
            .diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Warning)
            .count();
        assert!(warnings >= 1, "{name} should have a warning");
        assert!(checked.sheet.is_some(), "{name} has no errors but gave no sheet");
        assert_well_formed(&name, &checked.sources, &checked.diagnostics);
        insta::assert_snapshot!(rendered);
    });
}

/// Every scene of the two folders is picked up: the globs above would silently pass on an empty folder.
#[test]
fn the_folders_hold_scenes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    for (dir, at_least) in [("bad", 40), ("warn", 2)] {
        let count = std::fs::read_dir(root.join(dir))
            .unwrap_or_else(|e| panic!("tests/{dir}: {e}"))
            .filter(|e| {
                e.as_ref()
                    .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "dope"))
            })
            .count();
        assert!(
            count >= at_least,
            "tests/{dir} holds {count} scenes, expected at least {at_least}"
        );
    }
}

#[test]
fn a_scene_that_is_not_utf8_is_an_error_at_its_first_bad_byte() {
    let mut loader = inbetween::MemoryLoader::default();
    let path = std::path::PathBuf::from("latin1.dope");
    loader
        .files
        .insert(path.clone(), b"film \"t\" { size 8 x 8 }\n# caf\xe9 au lait\n".to_vec());
    let checked = inbetween::check_file(&loader, &path).expect("read");
    assert!(checked.sheet.is_none());
    insta::assert_snapshot!(checked.sources.render(&checked.diagnostics, false));
    // A UTF-8 byte-order mark is no error, and columns count from after it.
    loader
        .files
        .insert(path.clone(), b"\xef\xbb\xbffilm \"t\" { size 8 x 8 }\n".to_vec());
    let checked = inbetween::check_file(&loader, &path).expect("read");
    assert!(checked.diagnostics.is_empty() && checked.sheet.is_some());
}

/// Points written out count against the limit on a drawing's points as much as points spliced in by
/// `use`: a drawing of 1,000,001 written points is an error at its name (the scene is 18 MB, so it is
/// made here rather than kept in `tests/bad/`).
#[test]
fn a_drawing_written_past_the_points_limit_is_an_error() {
    let mut text = String::from("film \"t\" { size 64 x 64 frames 2 }\ndrawing huge {\n  stroke");
    for i in 0..=inbetween::model::MAX_DRAWING_POINTS {
        text.push_str(&format!(" ({}, {})", i % 64, (i / 64) % 64));
    }
    text.push_str("\n}\ncel c { key 0 huge }\n");
    let checked = inbetween::check("huge.dope", &text);
    assert!(checked.sheet.is_none(), "a sheet past the limit");
    let rendered = checked.sources.render(&checked.diagnostics, false);
    let first = rendered.lines().take(6).collect::<Vec<_>>().join("\n");
    insta::assert_snapshot!(first);
}
