//! Writes the editor grammars from the language's vocabularies (`inbetween::ide::highlight`):
//! `editors/vscode/syntaxes/dope.tmLanguage.json` and `editors/vim/syntax/dope.vim`.
//!
//! `cargo run --example editor_grammars` after adding a keyword or a law; `-- --check` only says
//! whether the files are current (exit 1 when one is stale). `tests/editors.rs` fails on a stale file.

use inbetween::ide::highlight;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let check = std::env::args().any(|a| a == "--check");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files = [
        ("editors/vscode/syntaxes/dope.tmLanguage.json", highlight::textmate()),
        ("editors/vim/syntax/dope.vim", highlight::vim()),
    ];
    let mut stale = false;
    for (path, text) in files {
        let file = root.join(path);
        if std::fs::read_to_string(&file).is_ok_and(|old| old == text) {
            println!("{path}: current");
        } else if check {
            println!("{path}: stale (run `cargo run --example editor_grammars`)");
            stale = true;
        } else if let Err(e) = std::fs::write(&file, text) {
            eprintln!("{path}: {e}");
            return ExitCode::FAILURE;
        } else {
            println!("{path}: written");
        }
    }
    if stale { ExitCode::FAILURE } else { ExitCode::SUCCESS }
}
