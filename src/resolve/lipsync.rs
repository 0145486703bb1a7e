//! `lipsync "line1.dat" at F { AI mouth_ai … rest mouth_rest }` in a cel: the phoneme file read through
//! the [`Project`] before names are resolved, and the statement replaced by keys of the cel (law `hold`),
//! one at each phoneme change, showing the drawing mapped to the phoneme. From then on they are keys like
//! any other: holds, skeleton control, plays, order and every check apply.
//!
//! Formats, told apart by their content:
//! - **Papagayo / Moho switch** (`.dat`): a first line `MohoSwitch1`, then `FRAME PHONEME` per line, the
//!   Preston Blair set (`AI E O U FV L MBP WQ etc rest`). Moho counts frames from 1, so the file's frame
//!   1 is the cel's frame `F` (and frame `n` is `F + n − 1`); the file's frames are the film's (make it
//!   at the film's rate).
//! - **Rhubarb Lip Sync** TSV (`SECONDS<TAB>SHAPE` per line) and JSON (`mouthCues`, each with `start`
//!   and `value`): mouth shapes `A`–`H` and `X`, at frame `F + round(seconds × fps)`, rounded half away
//!   from zero.
//!
//! Two changes that land on one frame keep the later; a change to the phoneme already shown is no
//! change. The phoneme file is added to the sources, so an error about one of its lines shows that line.

use super::files::Project;
use crate::diag::{Diagnostic, FileId, Sources, Span};
use crate::model::taper::{LAWS, LawForm};
use crate::model::{LipSync, MAX_FRAMES, Taper};
use crate::syntax::{CelAst, FilmStmt, Item, KeyAst, LawAst, LipsyncAst, SceneAst, Spanned, Time, TimelineStmt};
use std::collections::HashSet;

/// A phoneme change read from a file: its frame from the statement's `at`, the phoneme, and the line.
struct Mark {
    offset: u64,
    phoneme: String,
    line: Span,
}

/// What reading the lip-sync files gave besides the keys.
#[derive(Default)]
pub(super) struct Synced {
    /// The phonemes of each lip-synced cel.
    pub cels: Vec<LipSync>,
    /// The cels (by span) with a `lipsync` that failed (reported): that they have no keys is no news.
    pub failed: HashSet<Span>,
}

/// The scene with every `lipsync` replaced by its keys, the phonemes of each lip-synced cel, and the
/// errors and warnings found on the way.
pub(super) fn expand(
    project: &mut Project,
    sources: &mut Sources,
    mut ast: SceneAst,
) -> (SceneAst, Synced, Vec<Diagnostic>) {
    let (rate, frames) = film_timing(&ast);
    let mut diags = Vec::new();
    let mut synced = Synced::default();
    for item in &mut ast.items {
        let Item::Cel(cel) = item else { continue };
        if cel.lipsyncs.is_empty() {
            continue;
        }
        let mut marks: Vec<(u32, String)> = Vec::new();
        let lipsyncs = std::mem::take(&mut cel.lipsyncs);
        for l in lipsyncs.iter().rev() {
            let Some(read) = read(project, sources, l, rate, &mut diags) else {
                synced.failed.insert(cel.span);
                continue;
            };
            let kept = past_film(read, l, frames, &mut diags);
            let Some(keys) = keys(l, &kept, &mut diags) else {
                synced.failed.insert(cel.span);
                continue;
            };
            marks.extend(kept.iter().map(|m| ((l.at.value + m.offset) as u32, m.phoneme.clone())));
            insert(cel, l.index, keys);
        }
        cel.lipsyncs = lipsyncs;
        marks.sort_by_key(|m| m.0);
        synced.cels.push(LipSync {
            cel: cel.name.value.clone(),
            marks,
        });
    }
    (ast, synced, diags)
}

/// The film's rate (24 where it is missing or wrong: reported later) and its `frames`, if written.
fn film_timing(ast: &SceneAst) -> (f64, Option<u64>) {
    let mut rate = 24.0;
    let mut frames = None;
    let film = ast.items.iter().find_map(|i| match i {
        Item::Film(f) => Some(f),
        _ => None,
    });
    for stmt in film.iter().flat_map(|f| &f.stmts) {
        match stmt {
            FilmStmt::Rate(r) if r.value > 0.0 && r.value <= 1000.0 => rate = r.value,
            FilmStmt::Frames(n) if (1..=MAX_FRAMES).contains(&n.value) => frames = Some(n.value),
            _ => {}
        }
    }
    (rate, frames)
}

fn insert(cel: &mut CelAst, index: usize, keys: Vec<KeyAst>) {
    let at = index.min(cel.stmts.len());
    cel.stmts.splice(at..at, keys.into_iter().map(TimelineStmt::Key));
}

/// The phoneme changes of the file a `lipsync` names, in frame order (`None`: reported).
fn read(
    project: &mut Project,
    sources: &mut Sources,
    l: &LipsyncAst,
    rate: f64,
    diags: &mut Vec<Diagnostic>,
) -> Option<Vec<Mark>> {
    let located = project.locate(&l.path).map_err(|d| diags.push(d)).ok()?;
    let bytes = project.read(l.path.span, &located).map_err(|d| diags.push(d)).ok()?;
    let shown = located.shown.display().to_string();
    let Ok(text) = String::from_utf8(bytes) else {
        diags.push(
            Diagnostic::error(l.path.span, format!("`{shown}` is not a lip-sync file"))
                .with_label("it is not text")
                .with_hint(FORMATS),
        );
        return None;
    };
    let file = sources.add(shown.clone(), text.clone());
    let parsed = if text.trim_start().starts_with('{') {
        rhubarb_json(file, &text, rate)
    } else if text.lines().next().is_some_and(|l| l.trim() == "MohoSwitch1") {
        moho(file, &text)
    } else {
        rhubarb_tsv(file, &text, rate)
    };
    let mut marks = match parsed {
        Ok(marks) => marks,
        Err(Bad::Format) => {
            diags.push(
                Diagnostic::error(l.path.span, format!("`{shown}` is not a lip-sync file"))
                    .with_label("not a Moho switch file, nor Rhubarb's TSV or JSON")
                    .with_hint(FORMATS),
            );
            return None;
        }
        Err(Bad::Line(span, message)) => {
            diags.push(
                Diagnostic::error(span, message)
                    .with_label("this line")
                    .with_related(l.path.span, "read for this `lipsync`")
                    .with_hint(FORMATS),
            );
            return None;
        }
    };
    marks.sort_by_key(|m| m.offset);
    let mut changes: Vec<Mark> = Vec::new();
    for m in marks {
        if changes.last().is_some_and(|last| last.offset == m.offset) {
            changes.pop();
        }
        if changes.last().is_none_or(|last| last.phoneme != m.phoneme) {
            changes.push(m);
        }
    }
    Some(changes)
}

const FORMATS: &str = "a lip-sync file is a Papagayo/Moho switch file (`MohoSwitch1`, then `FRAME PHONEME` lines), or Rhubarb Lip Sync's TSV (`SECONDS<TAB>SHAPE` lines) or JSON (`--exportFormat json`)";

enum Bad {
    /// Not a lip-sync file at all.
    Format,
    /// A line that does not read: its span and what is wrong.
    Line(Span, String),
}

/// Each non-empty line of `text` after the first `skip`, with its span in `file`.
fn lines(file: FileId, text: &str, skip: usize) -> impl Iterator<Item = (usize, &str, Span)> {
    let mut at = 0;
    text.split_inclusive('\n').enumerate().filter_map(move |(n, raw)| {
        let start = at;
        at += raw.len();
        let line = raw.trim_end_matches(['\n', '\r']);
        let trimmed = line.trim();
        if n < skip || trimmed.is_empty() {
            return None;
        }
        let lead = line.len() - line.trim_start().len();
        Some((
            n + 1,
            trimmed,
            Span::new(file, start + lead, start + lead + trimmed.len()),
        ))
    })
}

fn moho(file: FileId, text: &str) -> Result<Vec<Mark>, Bad> {
    let mut marks = Vec::new();
    for (n, line, span) in lines(file, text, 1) {
        let mut words = line.split_whitespace();
        let (Some(frame), Some(phoneme), None) = (words.next(), words.next(), words.next()) else {
            return Err(Bad::Line(span, format!("line {n} is not `FRAME PHONEME`")));
        };
        let frame: u64 = frame
            .parse()
            .ok()
            .filter(|f| *f <= MAX_FRAMES)
            .ok_or_else(|| Bad::Line(span, format!("line {n} does not start with a frame number")))?;
        marks.push(Mark {
            offset: frame.saturating_sub(1),
            phoneme: phoneme.to_string(),
            line: span,
        });
    }
    Ok(marks)
}

/// Seconds at `rate` frames a second as a frame, rounded half away from zero (`None` out of range).
fn frame_of(seconds: f64, rate: f64) -> Option<u64> {
    let f = (seconds * rate).round();
    (seconds.is_finite() && seconds >= 0.0 && f < MAX_FRAMES as f64).then_some(f as u64)
}

fn rhubarb_tsv(file: FileId, text: &str, rate: f64) -> Result<Vec<Mark>, Bad> {
    let mut marks = Vec::new();
    for (n, line, span) in lines(file, text, 0) {
        let mut fields = line.split('\t');
        let (Some(seconds), Some(shape)) = (fields.next(), fields.next()) else {
            return Err(if marks.is_empty() {
                Bad::Format
            } else {
                Bad::Line(span, format!("line {n} is not `SECONDS<TAB>SHAPE`"))
            });
        };
        let offset = seconds.trim().parse::<f64>().ok().and_then(|s| frame_of(s, rate));
        let Some(offset) = offset else {
            return Err(if marks.is_empty() {
                Bad::Format
            } else {
                Bad::Line(span, format!("line {n} does not start with a time in seconds"))
            });
        };
        marks.push(Mark {
            offset,
            phoneme: shape.trim().to_string(),
            line: span,
        });
    }
    if marks.is_empty() {
        return Err(Bad::Format);
    }
    Ok(marks)
}

fn rhubarb_json(file: FileId, text: &str, rate: f64) -> Result<Vec<Mark>, Bad> {
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        let start: usize = text
            .split_inclusive('\n')
            .take(e.line().saturating_sub(1))
            .map(str::len)
            .sum();
        let at = (start + e.column().saturating_sub(1)).min(text.len());
        Bad::Line(Span::new(file, at, at), format!("the JSON does not read: {e}"))
    })?;
    let cues = value.get("mouthCues").and_then(|c| c.as_array()).ok_or(Bad::Format)?;
    // serde_json keeps no positions: the n-th cue is shown at the n-th `"start"` of the text.
    let mut starts = text.match_indices("\"start\"").map(|(i, _)| i);
    let mut marks = Vec::new();
    for (n, cue) in cues.iter().enumerate() {
        let at = starts.next().unwrap_or(0);
        let end = text[at..].find('\n').map_or(text.len(), |e| at + e);
        let span = Span::new(file, at, end.max(at));
        let seconds = cue.get("start").and_then(|s| s.as_f64());
        let shape = cue.get("value").and_then(|v| v.as_str());
        let (Some(offset), Some(shape)) = (seconds.and_then(|s| frame_of(s, rate)), shape) else {
            return Err(Bad::Line(
                span,
                format!("mouth cue {} has no `start` in seconds and `value`", n + 1),
            ));
        };
        marks.push(Mark {
            offset,
            phoneme: shape.to_string(),
            line: span,
        });
    }
    Ok(marks)
}

/// The changes inside the film (those past its written `frames` left out with a warning).
fn past_film(marks: Vec<Mark>, l: &LipsyncAst, frames: Option<u64>, diags: &mut Vec<Diagnostic>) -> Vec<Mark> {
    let Some(frames) = frames else { return marks };
    let (inside, past): (Vec<Mark>, Vec<Mark>) = marks.into_iter().partition(|m| l.at.value + m.offset < frames);
    if let Some(first) = past.first() {
        let n = past.len();
        diags.push(
            Diagnostic::warning(
                l.path.span,
                format!(
                    "{n} phoneme change{} of `{}` come{} after the film's end",
                    if n == 1 { "" } else { "s" },
                    l.path.value,
                    if n == 1 { "s" } else { "" }
                ),
            )
            .with_label(format!(
                "from frame {}; the film has frames 0 to {}",
                l.at.value + first.offset,
                frames - 1
            ))
            .with_related(first.line, "the first is here")
            .with_hint("they are left out; lengthen the film with `frames` to see them"),
        );
    }
    inside
}

/// The keys of a `lipsync`'s changes (`None`: a phoneme without a drawing: reported). A phoneme mapped
/// twice is reported, and its first drawing shown.
fn keys(l: &LipsyncAst, marks: &[Mark], diags: &mut Vec<Diagnostic>) -> Option<Vec<KeyAst>> {
    let mut ok = true;
    for (i, (p, _)) in l.map.iter().enumerate() {
        if let Some((first, _)) = l.map[..i].iter().find(|(q, _)| q.value == p.value) {
            diags.push(
                Diagnostic::error(p.span, format!("the phoneme `{}` is mapped twice", p.value))
                    .with_label("mapped again here")
                    .with_related(first.span, "first mapped here"),
            );
        }
    }
    let mapped: Vec<String> = l.map.iter().map(|(p, _)| format!("`{}`", p.value)).collect();
    let mut unmapped: Vec<&str> = Vec::new();
    let hold = LAWS
        .iter()
        .find(|law| law.form == LawForm::Word(Taper::Hold) && !law.alias)
        .map_or("", |law| law.word);
    let mut keys = Vec::new();
    for m in marks {
        let Some((_, drawing)) = l.map.iter().find(|(p, _)| p.value == m.phoneme) else {
            if !unmapped.contains(&m.phoneme.as_str()) {
                unmapped.push(&m.phoneme);
                let list = if mapped.is_empty() {
                    "it maps none".to_string()
                } else {
                    format!("it maps {}", mapped.join(", "))
                };
                diags.push(
                    Diagnostic::error(m.line, format!("the phoneme `{}` has no drawing", m.phoneme))
                        .with_label(format!("first at frame {}", l.at.value + m.offset))
                        .with_related(l.span, format!("this `lipsync` maps no `{}`: {list}", m.phoneme))
                        .with_hint(format!("add `{} DRAWING` to the `lipsync` block ({list})", m.phoneme)),
                );
            }
            ok = false;
            continue;
        };
        keys.push(KeyAst {
            span: m.line,
            time: Spanned {
                value: Time::At(l.at.value + m.offset),
                span: m.line,
            },
            drawing: drawing.clone(),
            laws: vec![Spanned {
                value: LawAst::Word(hold),
                span: m.line,
            }],
            rotates: Vec::new(),
            skeletons: Vec::new(),
        });
    }
    ok.then_some(keys)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rhubarb_seconds_round_half_away_from_zero() {
        assert_eq!(frame_of(0.0, 24.0), Some(0));
        assert_eq!(frame_of(0.27, 24.0), Some(6)); // 6.48
        assert_eq!(frame_of(0.0625, 24.0), Some(2)); // 1.5
        assert_eq!(frame_of(-1.0, 24.0), None);
    }

    #[test]
    fn moho_frames_count_from_one() {
        let marks = moho(FileId(0), "MohoSwitch1\n1 rest\n5 AI\n\n9 E\n").ok().unwrap();
        let got: Vec<(u64, &str)> = marks.iter().map(|m| (m.offset, m.phoneme.as_str())).collect();
        assert_eq!(got, [(0, "rest"), (4, "AI"), (8, "E")]);
        assert!(matches!(
            moho(FileId(0), "MohoSwitch1\n1 rest extra\n"),
            Err(Bad::Line(..))
        ));
    }

    #[test]
    fn rhubarb_tsv_and_json_give_the_same_frames() {
        let tsv = rhubarb_tsv(FileId(0), "0.00\tX\n0.27\tD\n0.5\tB\n", 24.0).ok().unwrap();
        let json = r#"{"metadata": {"duration": 1.0}, "mouthCues": [
            {"start": 0.00, "end": 0.27, "value": "X"},
            {"start": 0.27, "end": 0.50, "value": "D"},
            {"start": 0.50, "end": 1.00, "value": "B"}]}"#;
        let json = rhubarb_json(FileId(0), json, 24.0).ok().unwrap();
        let frames = |m: &[Mark]| m.iter().map(|m| (m.offset, m.phoneme.clone())).collect::<Vec<_>>();
        assert_eq!(frames(&tsv), frames(&json));
        assert_eq!(frames(&tsv)[1], (6, "D".to_string()));
        assert!(matches!(rhubarb_tsv(FileId(0), "hello\n", 24.0), Err(Bad::Format)));
    }
}
