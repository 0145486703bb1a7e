//! `inbetween fmt`: the canonical layout is kept by every scene, is idempotent on every scene and
//! fixture that parses, and never changes what a scene means (every frame's `eval --json` is equal);
//! `fmt --check` lists what would change and exits 1.

use inbetween::diag::FileId;
use inbetween::syntax::{TokenKind, format, tokens};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn dope_files(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .expect("folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "dope"))
        .collect();
    files.sort();
    files
}

/// Every frame of a scene as `eval --json` prints it.
fn eval_all(name: &str, text: &str) -> Vec<String> {
    // Read as the file `name` (relative to the package root, the tests' folder), so includes resolve.
    let checked = inbetween::check_source(&inbetween::FileLoader, std::path::Path::new(name), text, &[])
        .expect("no folders to allow");
    let sheet = checked
        .sheet
        .unwrap_or_else(|| panic!("{name}: {}", checked.sources.render(&checked.diagnostics, false)));
    let options = inbetween::frame::Options {
        cull: false,
        skeletons: true,
        only: None,
        occlusion: true,
    };
    (0..sheet.film.frames)
        .map(|f| inbetween::export::frame_json(&sheet, &inbetween::frame::frame_with(&sheet, f, options)))
        .collect()
}

/// The same tokens with other whitespace: single spaces, line breaks and indentation by turns (a
/// comment still ends its line), so the formatter has work to do.
fn scrambled(text: &str) -> String {
    let mut out = String::new();
    for (i, t) in tokens(text).expect("parses").iter().enumerate() {
        out.push_str(&text[t.start..t.end]);
        out.push_str(if t.kind == TokenKind::Comment {
            "\n"
        } else {
            [" ", "\n", "  \t", " ", "\n\n      ", " "][i % 6]
        });
    }
    out
}

#[test]
fn every_scene_is_formatted() {
    for path in dope_files("scenes") {
        let text = std::fs::read_to_string(&path).unwrap();
        let formatted = format(FileId(0), &text).expect("scenes parse");
        assert!(
            formatted == text,
            "{} is not formatted: run `inbetween fmt {}`",
            path.display(),
            path.display()
        );
    }
}

#[test]
fn formatting_is_idempotent_on_every_scene_and_fixture_that_parses() {
    let mut formatted_some = 0;
    for dir in ["scenes", "tests/bad", "tests/warn"] {
        for path in dope_files(dir) {
            let text = std::fs::read_to_string(&path).unwrap();
            for variant in [
                text.clone(),
                tokens(&text).map(|_| scrambled(&text)).unwrap_or_default(),
            ] {
                let Ok(once) = format(FileId(0), &variant) else {
                    continue;
                };
                formatted_some += 1;
                let twice = format(FileId(0), &once).expect("formatted text parses");
                assert_eq!(twice, once, "{}: fmt(fmt(x)) != fmt(x)", path.display());
            }
        }
    }
    assert!(formatted_some > 40, "only {formatted_some} texts parsed");
}

#[test]
fn formatting_keeps_every_comment() {
    for path in dope_files("scenes") {
        let text = std::fs::read_to_string(&path).unwrap();
        let comments = |t: &str| -> Vec<String> {
            inbetween::syntax::comment_spans(t)
                .into_iter()
                .map(|(s, e)| t[s..e].to_string())
                .collect()
        };
        let formatted = format(FileId(0), &scrambled(&text)).unwrap();
        assert_eq!(comments(&formatted), comments(&text), "{}", path.display());
    }
}

#[test]
fn a_formatted_scene_evaluates_identically_on_every_frame() {
    for path in dope_files("scenes") {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        let messy = scrambled(&text);
        let formatted = format(FileId(0), &messy).unwrap();
        let expected = eval_all(&name, &text);
        assert_eq!(
            eval_all(&name, &messy),
            expected,
            "{name}: scrambling changed the scene"
        );
        assert_eq!(
            eval_all(&name, &formatted),
            expected,
            "{name}: formatting changed the scene"
        );
    }
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_inbetween"))
}

#[test]
fn fmt_rewrites_files_and_check_lists_those_that_would_change() {
    let dir = tempfile::tempdir().unwrap();
    let messy = dir.path().join("messy.dope");
    let tidy = dir.path().join("tidy.dope");
    let broken = dir.path().join("broken.dope");
    let scene = "film \"f\" { size 64 x 48 frames 2 }  # header\ncel c { key 0 d }\ndrawing d { stroke (0,0) (9,9) }\n";
    std::fs::write(&messy, scene).unwrap();
    std::fs::write(&tidy, format(FileId(0), scene).unwrap()).unwrap();
    std::fs::write(&broken, "cel c { key }\n").unwrap();

    let o = bin().arg("fmt").arg("--check").arg(&messy).arg(&tidy).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), messy.display().to_string());
    assert_eq!(
        std::fs::read_to_string(&messy).unwrap(),
        scene,
        "--check changes nothing"
    );

    let pattern = dir.path().join("*y.dope");
    let o = bin().arg("fmt").arg(pattern.to_str().unwrap()).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read_to_string(&messy).unwrap(),
        std::fs::read_to_string(&tidy).unwrap()
    );
    let o = bin().arg("fmt").arg("--check").arg(&messy).output().unwrap();
    assert_eq!(o.status.code(), Some(0));

    let o = bin().arg("fmt").arg(&broken).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("broken.dope:1:13") && err.contains("not formatted"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&broken).unwrap(), "cel c { key }\n");

    let o = bin().arg("fmt").arg(dir.path().join("none.dope")).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = bin()
        .arg("fmt")
        .arg(dir.path().join("*.nothing").to_str().unwrap())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no file matches"));
}
