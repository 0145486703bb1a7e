//! The editor files in `editors/`: the VS Code extension's JSON is valid and names the grammar and
//! the language configuration it ships, and the TextMate grammar passes its Node test
//! (`editors/vscode/test/grammar.test.js`: every scene tokenized with nothing unmatched, snapshot
//! lines scoped) when `node` and that folder's `node_modules` exist (`.ci/run` always runs it); both
//! editor grammars are what `inbetween::ide::highlight` makes from the vocabularies; the extension's
//! Preview command passes its Node test (`extension.test.js`, `vscode` stood in for) where node is.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn vscode() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("editors/vscode")
}

fn json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn the_extension_manifest_names_its_files() {
    let manifest = json(&vscode().join("package.json"));
    let language = &manifest["contributes"]["languages"][0];
    assert_eq!(language["id"], "dope");
    assert_eq!(language["extensions"][0], ".dope");
    let config = vscode().join(language["configuration"].as_str().unwrap());
    let config = json(&config);
    assert_eq!(config["comments"]["lineComment"], "#");
    assert_eq!(config["brackets"][0][0], "{");
    let grammar = &manifest["contributes"]["grammars"][0];
    assert_eq!(grammar["scopeName"], "source.dope");
    let grammar = json(&vscode().join(grammar["path"].as_str().unwrap()));
    assert_eq!(grammar["scopeName"], "source.dope");
    let main = manifest["main"].as_str().unwrap();
    let extension = std::fs::read_to_string(vscode().join(main)).unwrap();
    assert!(
        extension.contains("args: ['lsp']"),
        "the extension starts `inbetween lsp`"
    );
}

/// Runs `script` of `editors/vscode/test` with node and fails on its failure; false (skipped) without
/// node, or without that folder's `node_modules` when `modules` says it needs them.
fn node_test(script: &str, modules: bool) -> bool {
    let test = vscode().join("test");
    let has_node = Command::new("node")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_node || (modules && !test.join("node_modules/vscode-textmate").is_dir()) {
        eprintln!("skipped: needs node and `npm ci` in editors/vscode/test (.ci/run does both)");
        return false;
    }
    let o = Command::new("node").arg(script).current_dir(&test).output().unwrap();
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    true
}

#[test]
fn the_textmate_grammar_tokenizes_every_scene() {
    node_test("grammar.test.js", true);
}

/// The VS Code extension's Preview command and cursor notifications, `vscode` stood in for
/// (`editors/vscode/test/extension.test.js`, which needs only node).
#[test]
fn the_vscode_preview_command_asks_the_server_and_opens_the_page() {
    node_test("extension.test.js", false);
}

#[test]
fn the_editor_grammars_are_made_from_the_vocabularies() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (path, made) in [
        (
            "editors/vscode/syntaxes/dope.tmLanguage.json",
            inbetween::ide::highlight::textmate(),
        ),
        ("editors/vim/syntax/dope.vim", inbetween::ide::highlight::vim()),
    ] {
        let file = std::fs::read_to_string(root.join(path)).unwrap_or_else(|e| panic!("{path}: {e}"));
        assert!(
            file == made,
            "{path} is stale: run `cargo run --example editor_grammars` (its keywords and laws come from \
             src/syntax/vocabulary.rs and src/model/taper.rs)"
        );
    }
    // The JSON parses, and every keyword and law of the tables is coloured by one of its patterns.
    let grammar = json(&vscode().join("syntaxes/dope.tmLanguage.json"));
    let text = grammar.to_string();
    for k in inbetween::syntax::vocabulary::KEYWORDS {
        assert!(text.contains(k.word), "`{}` is not in the TextMate grammar", k.word);
    }
    for l in inbetween::model::taper::LAWS {
        assert!(text.contains(l.word), "`{}` is not in the TextMate grammar", l.word);
    }
}
