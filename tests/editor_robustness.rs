//! The editor paths never panic, whatever the text: on truncated and byte-edited variants of every
//! scene and fixture, `syntax::format` either refuses (syntax errors) or gives text that formats to
//! itself, and the language server's index answers hover, definition, references and completion at
//! every offset sampled.

use inbetween::diag::FileId;
use inbetween::ide::Analysis;
use inbetween::syntax::format;
use std::path::Path;

/// Bytes that edits insert or replace with: the language's punctuation, comment starts, digits, and
/// letters of keywords and laws.
const ALPHABET: &[u8] = b"{}()#/,.-+0123456789 \n\"keyholdcelsmotha";

fn corpus() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for dir in ["scenes", "tests/bad", "tests/warn"] {
        for entry in std::fs::read_dir(root.join(dir)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "dope") {
                out.push((path.display().to_string(), std::fs::read_to_string(&path).unwrap()));
            }
        }
    }
    out.sort();
    out
}

fn exercise(name: &str, text: &str) {
    if let Ok(once) = format(FileId(0), text) {
        let twice = format(FileId(0), &once).unwrap_or_else(|e| panic!("{name}: formatted text fails: {e:?}"));
        assert_eq!(twice, once, "{name}: not idempotent on {text:?}");
    }
    let checked = inbetween::check(name, text);
    let analysis = Analysis::new(&checked.ast, checked.sheet.as_ref());
    let step = (text.len() / 40).max(1);
    for offset in (0..=text.len() + 1).step_by(step) {
        let _ = analysis.hover(offset);
        let _ = analysis.definition(offset);
        let _ = analysis.references(offset, true);
        let _ = analysis.completions(text, offset);
    }
}

#[test]
fn mutated_scenes_never_panic_the_formatter_or_the_index() {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        state.wrapping_mul(0x2545_f491_4f6c_dd1d)
    };
    for (name, text) in corpus() {
        exercise(&name, &text);
        let edits = if text.len() > 10_000 { 20 } else { 80 };
        for _ in 0..edits {
            let mut bytes = text.clone().into_bytes();
            let at = (next() % (bytes.len() as u64 + 1)) as usize;
            let b = ALPHABET[(next() % ALPHABET.len() as u64) as usize];
            match next() % 3 {
                0 => bytes.insert(at, b),
                1 if at < bytes.len() => {
                    bytes.remove(at);
                }
                _ if at < bytes.len() => bytes[at] = b,
                _ => bytes.push(b),
            }
            if let Ok(variant) = String::from_utf8(bytes) {
                exercise(&name, &variant);
            }
        }
        for cut in text.match_indices('\n').map(|(i, _)| i).step_by(11) {
            exercise(&name, &text[..cut]);
        }
    }
}
