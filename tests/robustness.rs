//! No input makes `inbetween::check` panic, and no sheet it returns makes `frame::frame` panic.
//!
//! The corpus is every scene in `scenes/`, `tests/bad/` and `tests/warn/`. Each is (a) truncated at
//! char boundaries and (b) edited at deterministic pseudo-random places, one byte inserted, deleted or
//! replaced (bytes from a small alphabet of the language's punctuation, digits and keyword letters).
//! Every variant that is valid UTF-8 is checked; its diagnostics must have spans inside the text and on
//! char boundaries, and must render; when it gives a sheet, its first, middle and last frames are composed.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// Single-byte edits per scene.
const EDITS: usize = 2000;
/// At most this many truncations per scene (all char boundaries for scenes up to this many bytes,
/// evenly spread ones beyond, plus every line end), so that the 35 kB reference scene stays quick.
const TRUNCATIONS: usize = 6000;
/// Bytes that edits insert or replace with.
const ALPHABET: &[u8] = b"{}()#,.-+0123456789 \n\"keyholdcel";

/// xorshift64*: tiny, deterministic, good enough to spread edits.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

fn corpus(dirs: &[&str]) -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<PathBuf> = Vec::new();
    for dir in dirs {
        let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
            continue;
        };
        files.extend(
            entries
                .map(|e| e.expect("readable entry").path())
                .filter(|p| p.extension().is_some_and(|e| e == "dope")),
        );
    }
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let name = p.strip_prefix(root).unwrap_or(&p).to_string_lossy().replace('\\', "/");
            let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{name}: {e}"));
            (name, text)
        })
        .collect()
}

/// Checks one text; returns a description of what went wrong, if anything did.
fn exercise(name: &str, text: &str) -> Option<String> {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let checked = inbetween::check(name, text);
        for d in &checked.diagnostics {
            for span in std::iter::once(&d.span).chain(d.related.iter().map(|(s, _)| s)) {
                let (start, end) = (span.start as usize, span.end as usize);
                if start > end || end > text.len() || !text.is_char_boundary(start) || !text.is_char_boundary(end) {
                    return Some(format!(
                        "bad span {start}..{end} (text is {} bytes) for {:?}",
                        text.len(),
                        d.message
                    ));
                }
            }
        }
        let _ = checked.sources.render(&checked.diagnostics, false);
        if let Some(sheet) = &checked.sheet {
            let last = sheet.film.frames.saturating_sub(1);
            for n in [0, last / 2, last] {
                let _ = inbetween::frame::frame(sheet, n);
            }
        }
        None
    }));
    match outcome {
        Ok(problem) => problem,
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            Some(format!("panicked: {message}"))
        }
    }
}

/// Runs every variant, collecting failures so that one run shows them all (the first few in full).
fn run(variants: impl Iterator<Item = (String, String, String)>) {
    let mut failures: Vec<String> = Vec::new();
    let mut count = 0usize;
    for (name, how, text) in variants {
        count += 1;
        if let Some(problem) = exercise(&name, &text) {
            failures.push(format!("{name} {how}: {problem}\n--- input ---\n{text}\n-------------"));
        }
    }
    assert!(count > 0, "no inputs");
    if !failures.is_empty() {
        let shown: Vec<&String> = failures.iter().take(5).collect();
        panic!(
            "{} of {count} inputs failed; the first {}:\n{}",
            failures.len(),
            shown.len(),
            shown.iter().map(|s| s.as_str()).collect::<Vec<_>>().join("\n")
        );
    }
}

/// Prefixes of a text at char boundaries: all of them for short texts, else an even spread plus every
/// line end (where items and statements end).
fn truncations((name, text): &(String, String)) -> impl Iterator<Item = (String, String, String)> + '_ {
    let boundaries: Vec<usize> = (0..=text.len()).filter(|&i| text.is_char_boundary(i)).collect();
    let step = boundaries.len().div_ceil(TRUNCATIONS).max(1);
    let mut cuts: Vec<usize> = boundaries.iter().copied().step_by(step).collect();
    cuts.extend(text.match_indices('\n').map(|(i, _)| i));
    cuts.push(text.len());
    cuts.sort_unstable();
    cuts.dedup();
    cuts.into_iter()
        .map(move |i| (name.clone(), format!("truncated at byte {i}"), text[..i].to_string()))
}

/// Deterministic single-byte edits of a text; variants that are not UTF-8 are skipped.
fn edits((name, text): &(String, String)) -> impl Iterator<Item = (String, String, String)> + '_ {
    // A seed per file, so that adding a file does not change the edits of the others.
    let seed = name.bytes().fold(0x9e37_79b9_7f4a_7c15_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    let mut rng = Rng(seed | 1);
    let bytes = text.as_bytes().to_vec();
    (0..EDITS).filter_map(move |_| {
        let mut edited = bytes.clone();
        let at = rng.below(edited.len() + 1);
        let byte = ALPHABET[rng.below(ALPHABET.len())];
        let how = match rng.below(3) {
            0 => {
                edited.insert(at, byte);
                format!("with {:?} inserted at byte {at}", byte as char)
            }
            1 if at < edited.len() => {
                edited.remove(at);
                format!("with byte {at} deleted")
            }
            _ if at < edited.len() => {
                edited[at] = byte;
                format!("with byte {at} replaced by {:?}", byte as char)
            }
            _ => {
                edited.push(byte);
                format!("with {:?} appended", byte as char)
            }
        };
        String::from_utf8(edited).ok().map(|t| (name.clone(), how, t))
    })
}

// Four tests, so that the harness runs them on separate threads.

#[test]
fn truncated_scenes_do_not_panic() {
    let corpus = corpus(&["scenes"]);
    run(corpus.iter().flat_map(truncations));
}

#[test]
fn truncated_test_scenes_do_not_panic() {
    let corpus = corpus(&["tests/bad", "tests/warn"]);
    run(corpus.iter().flat_map(truncations));
}

#[test]
fn edited_scenes_do_not_panic() {
    let corpus = corpus(&["scenes"]);
    run(corpus.iter().flat_map(edits));
}

#[test]
fn edited_test_scenes_do_not_panic() {
    let corpus = corpus(&["tests/bad", "tests/warn"]);
    run(corpus.iter().flat_map(edits));
}

#[test]
fn the_prng_is_deterministic() {
    let (mut a, mut b) = (Rng(7), Rng(7));
    let first: Vec<u64> = (0..4).map(|_| a.next()).collect();
    assert_eq!(first, (0..4).map(|_| b.next()).collect::<Vec<_>>());
    assert!(first.windows(2).all(|w| w[0] != w[1]));
}

#[path = "common/fuzz_pipeline.rs"]
mod fuzz_pipeline;

/// What the coverage-guided fuzzers (`fuzz/`, see docs/fuzzing.md) found, replayed through the very
/// pipeline their targets run: `parse_*` files through the parser target's, the others through the
/// render target's (which parses too). None may panic; each once crashed or ran past the campaign's
/// one-second limit.
#[test]
fn what_the_fuzzers_found_stays_fixed() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz");
    let mut found: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("tests/fuzz")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "dope"))
        .collect();
    found.sort();
    assert!(!found.is_empty(), "no regression scenes in tests/fuzz");
    for path in found {
        let bytes = std::fs::read(&path).expect("readable scene");
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let started = std::time::Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            fuzz_pipeline::parse(&bytes);
            if !name.starts_with("parse_") {
                fuzz_pipeline::render(&bytes);
            }
        }));
        assert!(outcome.is_ok(), "{name} panicked");
        eprintln!("{name}: {:.3} s", started.elapsed().as_secs_f64());
    }
}
