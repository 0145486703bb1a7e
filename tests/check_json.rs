//! `check` over several files and globs, and `--message-format json`: one object per diagnostic with
//! its places, one per file, a summary last; the exit status is the worst file's.

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

fn check(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .arg("check")
        .args(args)
        .output()
        .unwrap()
}

fn lines(o: &Output) -> Vec<Value> {
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect()
}

const GOOD: &str = "film \"f\" { size 64 x 48 frames 2 }\ndrawing d { stroke (0,0) (9,9) }\ncel c { key 0 d }\n";
const BAD: &str = "film \"f\" { size 64 x 48 frames 2 }\ndrawing arm_up { stroke (0,0) (9,9) }\n\
    cel c { key 0 arm_upp }\n";

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn json_reports_every_diagnostic_with_places_labels_and_hints() {
    let dir = tempfile::tempdir().unwrap();
    let good = write(dir.path(), "good.dope", GOOD);
    let bad = write(dir.path(), "bad.dope", BAD);
    let o = check(&["--message-format", "json", &good, &bad]);
    assert_eq!(o.status.code(), Some(1));
    assert!(o.stderr.is_empty(), "json goes to stdout only");
    let lines = lines(&o);
    let kinds: Vec<&str> = lines.iter().map(|l| l["type"].as_str().unwrap()).collect();
    assert_eq!(kinds.first(), Some(&"file"));
    assert_eq!(kinds.last(), Some(&"summary"));
    assert_eq!(lines[0]["status"], "ok");
    let diagnostics: Vec<&Value> = lines.iter().filter(|l| l["type"] == "diagnostic").collect();
    let unknown = diagnostics
        .iter()
        .find(|d| d["message"].as_str().unwrap().contains("arm_upp"))
        .expect("the unknown drawing");
    assert_eq!(unknown["severity"], "error");
    assert_eq!(unknown["file"], bad.as_str());
    assert_eq!(
        (unknown["line"].as_u64(), unknown["column"].as_u64()),
        (Some(3), Some(15))
    );
    assert_eq!(
        (unknown["end_line"].as_u64(), unknown["end_column"].as_u64()),
        (Some(3), Some(22))
    );
    let start = BAD.find("arm_upp").unwrap() as u64;
    assert_eq!(unknown["byte_start"].as_u64(), Some(start));
    assert_eq!(unknown["byte_end"].as_u64(), Some(start + 7));
    assert_eq!(unknown["labels"][0]["primary"], true);
    assert_eq!(unknown["labels"][0]["line"], 3);
    assert!(unknown["hints"][0].as_str().unwrap().contains("arm_up"), "{unknown}");
    let file = lines
        .iter()
        .find(|l| l["type"] == "file" && l["file"] == bad.as_str())
        .unwrap();
    assert_eq!(file["status"], "errors");
    let summary = lines.last().unwrap();
    assert_eq!(summary["files"], 2);
    assert_eq!(summary["ok"], 1);
    assert_eq!(summary["failed"], 1);
    assert_eq!(summary["errors"], file["errors"]);
}

#[test]
fn several_files_and_globs_are_each_reported() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "a.dope", GOOD);
    write(dir.path(), "b.dope", GOOD);
    let pattern = dir.path().join("*.dope");
    let o = check(&[pattern.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(out.lines().count(), 2, "{out}");
    assert!(out.contains("a.dope: ok") && out.contains("b.dope: ok"), "{out}");

    let bad = write(dir.path(), "bad.dope", BAD);
    let missing = dir.path().join("missing.dope");
    let o = check(&[&bad, missing.to_str().unwrap(), pattern.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "an unreadable file is bad usage, and outranks errors"
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.dope: ") && err.contains("cannot read"), "{err}");
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).lines().count(),
        2,
        "the good files still report"
    );

    let o = check(&["--message-format", "json", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let lines = lines(&o);
    assert_eq!(lines[0]["status"], "unreadable");
    assert!(lines[0]["message"].as_str().unwrap().contains("cannot read"));

    let o = check(&[dir.path().join("*.none").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no file matches"));
}

#[test]
fn a_glob_that_matches_nothing_is_a_file_object_and_the_others_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let good = write(dir.path(), "good.dope", GOOD);
    let none = dir.path().join("nomatch/*.dope");
    let o = check(&["--message-format", "json", &good, none.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "as for an unreadable file");
    assert!(
        o.stderr.is_empty(),
        "json goes to stdout only: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let folder = dir.path().display().to_string();
    let out = String::from_utf8_lossy(&o.stdout).replace(&folder, "[DIR]");
    insta::assert_snapshot!("glob_matching_nothing_json", out);
    let lines = lines(&o);
    assert_eq!(lines.len(), 3, "{lines:?}");
    assert_eq!(lines[1]["file"], none.to_str().unwrap());

    // For people the same: said on stderr, and the good file still checked.
    let o = check(&[none.to_str().unwrap(), &good]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stdout).contains("good.dope: ok"));
    insta::assert_snapshot!(
        "glob_matching_nothing_human",
        String::from_utf8_lossy(&o.stderr).replace(&folder, "[DIR]")
    );
}
