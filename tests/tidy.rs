//! Guards the architecture (see ARCHITECTURE.md): the stages' ranks — imports flow one way — and each
//! outside crate in its stage. Walks every file under `src/`.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Each stage and the stages it may import, lowest first. `cli` (the binary: `main.rs` and `cli/`)
/// may use any of them.
const RANKS: [(&str, &[&str]); 11] = [
    ("diag", &[]),
    ("model", &["diag"]),
    ("syntax", &["diag"]),
    ("geom", &["diag", "model"]),
    ("resolve", &["diag", "model", "geom", "syntax"]),
    ("frame", &["diag", "model", "geom"]),
    ("paint", &["diag", "model", "geom", "frame"]),
    ("export", &["diag", "model", "geom", "frame", "paint"]),
    ("verify", &["diag", "model", "frame", "paint", "export"]),
    ("batch", &["diag", "model", "frame", "paint", "export", "verify"]),
    ("ide", &["diag", "model", "syntax", "resolve"]),
];

struct Source {
    /// Path under `src/`, with `/` separators.
    path: String,
    /// The stage it belongs to: its first path component (`main.rs` belongs to `cli`).
    stage: String,
    /// Code lines, comments and the unit-test module left out.
    code: Vec<String>,
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable folder") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            walk(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn sources() -> Vec<Source> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&root, &mut files);
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let path = p.strip_prefix(&root).unwrap().to_string_lossy().replace('\\', "/");
            let first = path.split('/').next().unwrap().trim_end_matches(".rs").to_string();
            let stage = if first == "main" { "cli".to_string() } else { first };
            let text = std::fs::read_to_string(&p).unwrap();
            let code = text
                .lines()
                .take_while(|l| *l != "#[cfg(test)]")
                .filter(|l| !l.trim_start().starts_with("//"))
                .map(str::to_string)
                .collect();
            Source { path, stage, code }
        })
        .collect()
}

/// The stages a file names through `crate::` (the library) or `inbetween::` (the binary).
fn imports(source: &Source) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    for line in &source.code {
        for prefix in ["crate::", "inbetween::"] {
            for (at, _) in line.match_indices(prefix) {
                let rest = &line[at + prefix.len()..];
                let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                if RANKS.iter().any(|(stage, _)| *stage == name) {
                    found.insert(name);
                }
            }
            // `use crate::{a, b}` and `use inbetween::{a, b}`.
            if let Some(at) = line.find(&format!("{prefix}{{")) {
                let list = &line[at + prefix.len() + 1..];
                for name in list.split(|c: char| !(c.is_alphanumeric() || c == '_')) {
                    if RANKS.iter().any(|(stage, _)| *stage == name) {
                        found.insert(name.to_string());
                    }
                }
            }
        }
    }
    found
}

/// Files whose code mentions `needle`.
fn users(needle: &str) -> Vec<String> {
    sources()
        .into_iter()
        .filter(|s| s.code.iter().any(|l| l.contains(needle)))
        .map(|s| s.path)
        .collect()
}

/// The stages whose files mention `needle`.
fn stages_using(needle: &str) -> BTreeSet<String> {
    sources()
        .into_iter()
        .filter(|s| s.code.iter().any(|l| l.contains(needle)))
        .map(|s| s.stage)
        .collect()
}

fn set(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| s.to_string()).collect()
}

#[test]
fn every_stage_imports_only_stages_below_it() {
    let mut seen = BTreeSet::new();
    for source in sources() {
        seen.insert(source.stage.clone());
        if source.stage == "cli" || source.stage == "lib" {
            continue;
        }
        let allowed = RANKS
            .iter()
            .find(|(stage, _)| *stage == source.stage)
            .unwrap_or_else(|| panic!("{} is in no stage of RANKS", source.path))
            .1;
        for import in imports(&source) {
            assert!(
                import == source.stage || allowed.contains(&import.as_str()),
                "{} ({}) imports `{import}`, which is not below it",
                source.path,
                source.stage
            );
        }
    }
    for (stage, _) in RANKS {
        assert!(seen.contains(stage), "no files for the stage `{stage}`");
    }
}

#[test]
fn the_ranks_the_issue_names_hold() {
    let of = |stage: &str| -> BTreeSet<String> {
        sources()
            .iter()
            .filter(|s| s.stage == stage)
            .flat_map(imports)
            .filter(|i| i != stage)
            .collect()
    };
    assert_eq!(of("model"), set(&["diag"]), "model imports only diag");
    for stage in ["frame", "paint"] {
        let i = of(stage);
        assert!(!i.contains("resolve") && !i.contains("syntax"), "{stage} imports {i:?}");
    }
    let r = of("resolve");
    assert!(!r.contains("batch") && !r.contains("export"), "resolve imports {r:?}");
}

#[test]
fn each_outside_crate_stays_in_its_stage() {
    assert_eq!(stages_using("pest"), set(&["syntax"]), "only syntax knows pest");
    assert_eq!(stages_using("rayon"), set(&["batch"]), "only batch knows rayon");
    assert_eq!(
        stages_using("tiny_skia::"),
        set(&["batch", "export", "paint", "verify"]),
        "pixels live in paint, export, verify and batch"
    );
    assert_eq!(
        stages_using("vello_cpu"),
        set(&["paint"]),
        "the second rasteriser is paint's alone"
    );
    assert_eq!(
        stages_using("codespan_reporting"),
        set(&["cli", "diag"]),
        "only diag renders and the CLI prints"
    );
    assert_eq!(stages_using("indicatif"), set(&["cli"]), "only the CLI draws progress");
    assert_eq!(
        stages_using("image::"),
        set(&["export", "verify"]),
        "image encodes GIF previews and decodes goldens"
    );
    assert_eq!(
        stages_using("serde"),
        set(&["cli", "export"]),
        "JSON is an export format (eval, manifests), the CLI's logs and the language server's wire format (cli/lsp.rs)"
    );
    assert_eq!(
        users("serde"),
        ["cli/lsp.rs", "cli/render.rs", "export/json.rs", "export/manifest.rs"],
        "serde in the CLI is the LSP transport and render's JSON log lines"
    );
    assert_eq!(
        users("lsp_"),
        ["cli/lsp.rs"],
        "the protocol stays in the transport; `ide` answers in byte offsets"
    );
    assert_eq!(stages_using("glob::"), set(&["cli"]), "globs are a command-line matter");
    assert_eq!(
        users("usvg::"),
        ["resolve/artwork.rs"],
        "SVG artwork is read where the scene's other files are, in resolve"
    );
    assert_eq!(
        users("roxmltree::"),
        ["resolve/artwork.rs"],
        "the SVG's XML, for layers and labels"
    );
    assert_eq!(stages_using("sha2::"), set(&["export"]), "export hashes what it writes");
    assert_eq!(
        stages_using("signal_hook"),
        set(&["cli"]),
        "signals are the process's, so the CLI's"
    );
    let model_crates: BTreeSet<String> = sources()
        .iter()
        .filter(|s| s.stage == "model")
        .flat_map(|s| s.code.clone())
        .filter_map(|l| l.trim_start().strip_prefix("use ").map(str::to_string))
        .map(|u| u.split("::").next().unwrap_or("").to_string())
        .collect();
    assert!(
        model_crates
            .iter()
            .all(|c| ["crate", "super", "glam", "std"].contains(&c.as_str())),
        "model uses only diag, glam and std: {model_crates:?}"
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
        let found = stages_using(needle);
        assert!(
            found.iter().all(|f| f == "export"),
            "{needle} outside export: {:?}",
            users(needle)
        );
    }
}

#[test]
fn main_is_tens_of_lines() {
    let main = sources()
        .into_iter()
        .find(|s| s.path == "main.rs")
        .expect("src/main.rs");
    assert!(main.code.len() < 40, "main.rs has {} lines of code", main.code.len());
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
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&root, &mut files);
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with("//!"),
            "{} starts with a `//!` module doc",
            path.display()
        );
    }
}
