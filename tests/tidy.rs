//! Guards the architecture (see ARCHITECTURE.md): the stages' ranks — imports flow one way, between
//! stages and between the files of one folder — each outside crate in its stage, no function over 150
//! lines and no file over 900 (its unit tests aside), and each vocabulary (the laws, the keywords)
//! spelled only in its table. Walks every file under `src/`.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Each stage and the stages it may import, lowest first. `cli` (the binary: `main.rs` and `cli/`)
/// may use any of them.
const RANKS: [(&str, &[&str]); 11] = [
    ("diag", &[]),
    ("model", &["diag"]),
    // The parser reads the law table (`model::taper::LAWS`) to know a law's word.
    ("syntax", &["diag", "model"]),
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
    /// Every line before the unit-test module, comments included.
    body: Vec<String>,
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
            let body: Vec<String> = text
                .lines()
                .take_while(|l| *l != "#[cfg(test)]")
                .map(str::to_string)
                .collect();
            let code = without_raw_strings(&body.join("\n"))
                .lines()
                .filter(|l| !l.trim_start().starts_with("//"))
                .map(str::to_string)
                .collect();
            Source {
                path,
                stage,
                code,
                body,
            }
        })
        .collect()
}

/// The text with every raw string's content left out (`r#"…"#` becomes `r#""#`): a template's text
/// (an editor grammar's JSON) is data, not code.
fn without_raw_strings(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find("r#") {
        let hashes = rest[at + 1..].chars().take_while(|c| *c == '#').count();
        let open = at + 1 + hashes;
        if !rest[open..].starts_with('"') {
            out.push_str(&rest[..open]);
            rest = &rest[open..];
            continue;
        }
        let close = format!("\"{}", "#".repeat(hashes));
        out.push_str(&rest[..=open]);
        match rest[open + 1..].find(&close) {
            Some(end) => rest = &rest[open + 1 + end..],
            None => rest = "",
        }
    }
    out.push_str(rest);
    out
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
        set(&["cli", "export", "resolve"]),
        "JSON is an export format (eval, manifests), the CLI's logs, the language server's wire format (cli/lsp.rs) and Rhubarb's lip-sync files"
    );
    assert_eq!(
        users("serde"),
        [
            "cli/lsp.rs",
            "cli/render.rs",
            "cli/serve/cache.rs",
            "cli/serve/hit.rs",
            "cli/serve/http.rs",
            "cli/serve/live.rs",
            "cli/serve/xsheet.rs",
            "export/json.rs",
            "export/key.rs",
            "export/manifest.rs",
            "resolve/lipsync.rs"
        ],
        "serde in the CLI is the LSP transport, render's JSON log lines and what serve tells its page; in resolve, Rhubarb's JSON"
    );
    assert_eq!(
        users("symphonia::"),
        ["resolve/sound.rs"],
        "sound files are decoded where the scene's other files are read, in resolve"
    );
    assert_eq!(
        users("tiny_http"),
        ["cli/serve/http.rs", "cli/serve/mod.rs"],
        "HTTP is the server's: its answers and its listener"
    );
    assert_eq!(
        users("lsp_"),
        ["cli/lsp.rs"],
        "the protocol stays in the transport; `ide` answers in byte offsets"
    );
    assert_eq!(stages_using("glob::"), set(&["cli"]), "globs are a command-line matter");
    assert_eq!(
        users("usvg::"),
        ["resolve/artwork.rs", "resolve/svg.rs"],
        "SVG artwork is read where the scene's other files are, in resolve"
    );
    assert_eq!(
        users("roxmltree::"),
        ["resolve/svg.rs"],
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

/// Functions longer than `limit` lines, from their `fn` line to the `}` at its indentation, as
/// `(name, lines)`.
fn long_functions(lines: &[String], limit: usize) -> Vec<(String, usize)> {
    let mut found = Vec::new();
    for (k, line) in lines.iter().enumerate() {
        let trimmed = line.trim_start();
        let indent = &line[..line.len() - trimmed.len()];
        let rest = ["pub(crate) ", "pub(super) ", "pub ", "const ", "async ", "unsafe "]
            .iter()
            .fold(trimmed, |t, p| t.strip_prefix(p).unwrap_or(t));
        let Some(sig) = rest.strip_prefix("fn ") else { continue };
        if line.trim_end().ends_with(';') {
            continue;
        }
        let name: String = sig.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let close = format!("{indent}}}");
        if let Some(end) = lines[k + 1..].iter().position(|l| *l == close) {
            let length = end + 2;
            if length > limit {
                found.push((name, length));
            }
        }
    }
    found
}

#[test]
fn no_function_is_over_150_lines() {
    let mut long = Vec::new();
    for source in sources() {
        for (name, lines) in long_functions(&source.body, 150) {
            long.push(format!("{}:{name} ({lines} lines)", source.path));
        }
    }
    assert!(long.is_empty(), "functions over 150 lines: {long:?}");
}

#[test]
fn the_function_counter_counts() {
    let text: Vec<String> =
        "fn short() {\n    1\n}\n    pub(crate) fn long(x: u8) {\n        a\n        b\n    }\nfn declared();"
            .lines()
            .map(str::to_string)
            .collect();
    assert_eq!(long_functions(&text, 3), [("long".to_string(), 4)]);
    assert!(long_functions(&text, 4).is_empty());
}

#[test]
fn no_file_is_over_900_lines_without_its_unit_tests() {
    let long: Vec<String> = sources()
        .iter()
        .filter(|s| s.body.len() > 900)
        .map(|s| format!("{} ({} lines)", s.path, s.body.len()))
        .collect();
    assert!(long.is_empty(), "split these by concept: {long:?}");
}

/// The sibling files (not `mod.rs`) a file of a folder names: `super::x`, `use super::{x, y::Z}` or
/// `crate::folder::x`.
fn siblings_named(code: &str, folder: &str, siblings: &BTreeSet<String>) -> BTreeSet<String> {
    let mut named = BTreeSet::new();
    let module = format!("crate::{}::", folder.replace('/', "::"));
    for prefix in ["super::", module.as_str()] {
        for (at, _) in code.match_indices(prefix) {
            let rest = &code[at + prefix.len()..];
            let names: Vec<String> = if let Some(list) = rest.strip_prefix('{') {
                // The names at the list's own level: `{a, b::{C, D}, e}` → a, b, e.
                let (mut depth, mut names, mut word) = (0, Vec::new(), String::new());
                let mut fresh = true;
                for c in list.chars() {
                    if c.is_alphanumeric() || c == '_' {
                        if depth == 0 && fresh {
                            word.push(c);
                        }
                        continue;
                    }
                    if !word.is_empty() {
                        names.push(std::mem::take(&mut word));
                        fresh = false;
                    }
                    match c {
                        '{' => depth += 1,
                        '}' if depth == 0 => break,
                        '}' => depth -= 1,
                        ',' if depth == 0 => fresh = true,
                        _ => {}
                    }
                }
                names.extend((!word.is_empty()).then_some(word));
                names
            } else {
                vec![rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect()]
            };
            named.extend(names.into_iter().filter(|n| siblings.contains(n)));
        }
    }
    named
}

/// A circle in a graph of names, if there is one, as the names along it.
fn circle(edges: &std::collections::BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        at: &str,
        edges: &std::collections::BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(start) = path.iter().position(|p| p == at) {
            let mut found = path[start..].to_vec();
            found.push(at.to_string());
            return Some(found);
        }
        if !done.insert(at.to_string()) {
            return None;
        }
        path.push(at.to_string());
        for next in edges.get(at).into_iter().flatten() {
            if let Some(found) = visit(next, edges, path, done) {
                return Some(found);
            }
        }
        path.pop();
        None
    }
    let mut done = BTreeSet::new();
    edges.keys().find_map(|k| visit(k, edges, &mut Vec::new(), &mut done))
}

#[test]
fn the_files_of_a_folder_import_one_way() {
    let sources = sources();
    let folders: BTreeSet<String> = sources
        .iter()
        .filter_map(|s| s.path.rsplit_once('/').map(|(f, _)| f.to_string()))
        .collect();
    for folder in folders {
        let files: Vec<&Source> = sources
            .iter()
            .filter(|s| s.path.rsplit_once('/').is_some_and(|(f, _)| f == folder))
            .collect();
        let name = |s: &Source| s.path.rsplit('/').next().unwrap().trim_end_matches(".rs").to_string();
        let siblings: BTreeSet<String> = files.iter().map(|s| name(s)).filter(|n| n != "mod").collect();
        let edges = files
            .iter()
            .filter(|s| name(s) != "mod")
            .map(|s| {
                let mut named = siblings_named(&s.code.join("\n"), &folder, &siblings);
                named.remove(&name(s));
                (name(s), named)
            })
            .collect();
        assert_eq!(circle(&edges), None, "a circle between the files of src/{folder}/");
    }
}

#[test]
fn the_circle_finder_finds_circles() {
    let siblings = set(&["cel", "rig", "motion"]);
    let edges = [
        ("cel", "use super::rig::bind;"),
        ("rig", "use super::{Resolver, motion::{a, b}};"),
        ("motion", "let c = crate::resolve::cel::x();"),
    ]
    .into_iter()
    .map(|(n, code)| (n.to_string(), siblings_named(code, "resolve", &siblings)))
    .collect();
    assert_eq!(circle(&edges).map(|c| c.len()), Some(4), "{edges:?}");
    let one_way = [("cel", "use super::rig::bind;"), ("rig", "use super::Resolver;")]
        .into_iter()
        .map(|(n, code)| (n.to_string(), siblings_named(code, "resolve", &siblings)))
        .collect();
    assert_eq!(circle(&one_way), None);
}

/// The string literals of each `[…]` of the code, and of each line's `"a" | "b" | …` pattern.
fn literal_groups(code: &str) -> Vec<Vec<&str>> {
    let mut groups: Vec<Vec<&str>> = Vec::new();
    let mut open: Vec<usize> = Vec::new();
    for (at, c) in code.char_indices() {
        match c {
            '[' => open.push(at),
            ']' => {
                if let Some(start) = open.pop() {
                    groups.push(literals(&code[start..at]));
                }
            }
            _ => {}
        }
    }
    // `"a" | "b" | "c"`: literals with only a `|` between each and the next.
    for line in code.lines() {
        let pieces: Vec<&str> = line.split('"').collect();
        let mut chain: Vec<&str> = Vec::new();
        for (k, literal) in pieces.iter().enumerate().skip(1).step_by(2) {
            let joined = k >= 3 && pieces[k - 1].trim() == "|";
            if !joined && !chain.is_empty() {
                groups.push(std::mem::take(&mut chain));
            }
            chain.push(literal);
        }
        groups.push(chain);
    }
    groups
}

#[test]
fn the_list_finder_finds_lists() {
    let code =
        "const K: [&str; 3] = [\n    \"film\",\n    \"cel\",\n    \"key\",\n];\nmatch w { \"a\" | \"b\" | \"c\" => 1 }";
    let groups = literal_groups(code);
    assert!(groups.contains(&vec!["film", "cel", "key"]), "{groups:?}");
    assert!(groups.contains(&vec!["a", "b", "c"]), "{groups:?}");
    assert_eq!(literals(r#"x("linear", y) + "ease""#), ["linear", "ease"]);
}

/// The string literals of a line (no escapes inside: vocabulary words have none).
fn literals(line: &str) -> Vec<&str> {
    line.split('"').skip(1).step_by(2).collect()
}

#[test]
fn each_law_is_spelled_only_in_its_table() {
    let words: BTreeSet<&str> = inbetween::model::taper::LAWS.iter().map(|l| l.word).collect();
    for source in sources().iter().filter(|s| s.path != "model/taper.rs") {
        for line in &source.code {
            for literal in literals(line) {
                // `hold` is a keyword too (`hold 12`), a row of the keyword table.
                let keyword =
                    source.path == "syntax/vocabulary.rs" && inbetween::syntax::vocabulary::keyword(literal).is_some();
                assert!(
                    keyword || !words.contains(literal),
                    "{}: the law `{literal}` is spelled outside model/taper.rs: {line}",
                    source.path
                );
            }
        }
    }
}

#[test]
fn each_keyword_is_spelled_only_in_its_table() {
    let words: BTreeSet<&str> = inbetween::syntax::vocabulary::KEYWORDS
        .iter()
        .flat_map(|k| std::iter::once(k.word).chain(k.also.iter().copied()))
        .collect();
    for source in sources().iter().filter(|s| s.path != "syntax/vocabulary.rs") {
        let code = source.code.join("\n");
        // The parser, its error wording and the formatter take every keyword from the table.
        if source.stage == "syntax" {
            for literal in literals(&code) {
                assert!(
                    !words.contains(literal),
                    "{}: the keyword `{literal}` is spelled outside syntax/vocabulary.rs",
                    source.path
                );
            }
        }
        // Nowhere a second list of keywords: three in one `[…]` or joined by `|`.
        let groups = literal_groups(&code);
        for group in groups {
            let listed: Vec<&&str> = group.iter().filter(|l| words.contains(**l)).collect();
            assert!(
                listed.len() < 3,
                "{}: a list of keywords outside syntax/vocabulary.rs: {listed:?}",
                source.path
            );
        }
    }
}
