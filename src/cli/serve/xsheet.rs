//! The exposure sheet of a checked scene (`Sheet` + its sources → the page's JSON): for each cel, what
//! each frame exposes, as runs of frames that expose the same — a key with its law, a hold, the
//! in-betweens of two drawings, or the first or last image kept before the first key or after the last.

use inbetween::diag::Sources;
use inbetween::model::sound::sample_of_frame;
use inbetween::model::{Cel, Film, Key, Sheet, Soundtrack, Taper};
use serde::Serialize;

/// The page's exposure sheet: the film and one column per cel, bottom to top.
#[derive(Debug, Serialize)]
pub struct Xsheet {
    pub title: String,
    pub width: u32,
    pub height: u32,
    pub rate: f64,
    pub frames: u32,
    /// The film has an opaque background (a transparent film is drawn over a checkerboard).
    pub opaque: bool,
    pub cels: Vec<Column>,
    /// The dialogue, as `sheet --xsheet` shows it: the sound's loudness per frame and where each
    /// sound plays; `None` for a film without sound.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dialogue: Option<Dialogue>,
    /// Each lip-synced cel's phonemes: `(frame, phoneme)` at every change.
    pub phonemes: Vec<Phonemes>,
}

/// The film's sound, frame by frame.
#[derive(Debug, Serialize)]
pub struct Dialogue {
    /// The loudest sample of each frame, 0 to 1.
    pub peaks: Vec<f32>,
    /// Each `sound`: its name and the frames `start..end` it plays over.
    pub sounds: Vec<Said>,
}

#[derive(Debug, Serialize)]
pub struct Said {
    pub name: String,
    pub start: u32,
    pub end: u32,
}

#[derive(Debug, Serialize)]
pub struct Phonemes {
    pub cel: String,
    pub marks: Vec<(u32, String)>,
}

/// One cel's column: its frames as runs.
#[derive(Debug, Serialize)]
pub struct Column {
    pub name: String,
    pub level: u32,
    pub runs: Vec<Run>,
}

/// Frames `start..end` of a cel, which all expose the same thing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Run {
    pub start: u32,
    pub end: u32,
    pub kind: Kind,
    /// The drawing exposed (for in-betweens, the one they leave).
    pub drawing: String,
    /// In-betweens: the drawing they go to.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub to: Option<String>,
    /// A key's law to the next key (none on the last key), or the law of the in-betweens; at the end
    /// of a hold, the law that takes over from there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub law: Option<String>,
    /// A key brought by a `play`: the sequence's name.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub play: Option<String>,
}

/// What a run of frames exposes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// A key frame (one frame).
    Key,
    /// A held image: a `hold`, or a key whose law is `hold`, until the next key.
    Hold,
    /// In-betweens from one key's drawing to the next's.
    Tween,
    /// Before the first key or after the last: that key's image stays.
    Rest,
}

impl Xsheet {
    pub fn of(sheet: &Sheet, sources: &Sources) -> Xsheet {
        let film = &sheet.film;
        Xsheet {
            title: film.title.clone(),
            width: film.width,
            height: film.height,
            rate: film.rate,
            frames: film.frames,
            opaque: film.background.is_some_and(|c| c.a >= 1.0),
            cels: sheet
                .cels
                .iter()
                .map(|cel| Column {
                    name: cel.name.clone(),
                    level: cel.level,
                    runs: runs(cel, film.frames, sources),
                })
                .collect(),
            dialogue: sheet.sound.as_deref().map(|track| dialogue(film, track)),
            phonemes: sheet
                .lipsync
                .iter()
                .map(|l| Phonemes {
                    cel: l.cel.clone(),
                    marks: l.marks.clone(),
                })
                .collect(),
        }
    }
}

/// The sound's loudness per frame (its samples by `sample_of_frame`) and each sound's frames.
fn dialogue(film: &Film, track: &Soundtrack) -> Dialogue {
    let sample = |f: u32| sample_of_frame(u64::from(f), film.audio, film.rate);
    let peaks = (0..film.frames)
        .map(|f| track.peak(sample(f), sample(f + 1)).min(1.0))
        .collect();
    let sounds = track
        .sounds
        .iter()
        .map(|s| {
            // The first frame past the sound's last sample.
            let end = (s.span.1 as f64 * film.rate / f64::from(film.audio)).ceil();
            Said {
                name: s.name.clone(),
                start: s.at,
                end: (end.max(0.0) as u32).clamp(s.at, film.frames),
            }
        })
        .collect();
    Dialogue { peaks, sounds }
}

/// The source text of the statement that placed a key (itself, or a `play`), or nothing where it
/// is not in `sources`.
fn placed<'s>(sources: &'s Sources, key: &Key) -> &'s str {
    let span = key.placed;
    let text = sources.text(span.file);
    text.get(span.start as usize..span.end as usize).unwrap_or("")
}

/// A cel's frames `0..frames` as runs, in frame order.
fn runs(cel: &Cel, frames: u32, sources: &Sources) -> Vec<Run> {
    let keys = &cel.keys;
    let (Some(first), Some(last)) = (keys.first(), keys.last()) else {
        return Vec::new();
    };
    let run = |start: u32, end: u32, kind, drawing: &str| Run {
        start: start.min(frames),
        end: end.min(frames),
        kind,
        drawing: drawing.to_string(),
        to: None,
        law: None,
        play: None,
    };
    let mut out = vec![run(0, first.frame, Kind::Rest, &first.drawing_name)];
    for (i, key) in keys.iter().enumerate() {
        let next = keys.get(i + 1);
        let law = next.map(|_| key.taper.text());
        // A `hold` copies its key to the hold's end, the law before it now a hold: that key is the
        // held image's last frame, and the law it carries takes over from there. (A key after a key
        // of the same drawing whose law is a hold reads the same on paper.)
        let held = i > 0 && keys[i - 1].taper == Taper::Hold && keys[i - 1].drawing_name == key.drawing_name;
        let mut at = run(
            key.frame,
            key.frame + 1,
            if held { Kind::Hold } else { Kind::Key },
            &key.drawing_name,
        );
        at.law = law;
        if !held && key.placed != key.span {
            at.play = placed(sources, key).split_whitespace().nth(1).map(str::to_string);
        }
        out.push(at);
        if let Some(next) = next {
            let mut between = run(key.frame + 1, next.frame, Kind::Tween, &key.drawing_name);
            if key.taper == Taper::Hold {
                between.kind = Kind::Hold;
            } else {
                between.to = Some(next.drawing_name.clone());
                between.law = Some(key.taper.text());
            }
            out.push(between);
        }
    }
    out.push(run(last.frame + 1, frames, Kind::Rest, &last.drawing_name));
    out.retain(|r| r.start < r.end);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn xsheet(text: &str) -> Xsheet {
        let checked = inbetween::check("x.dope", text);
        let sheet = checked.sheet.expect("the scene checks");
        Xsheet::of(&sheet, &checked.sources)
    }

    fn line(r: &Run) -> String {
        let kind = format!("{:?}", r.kind).to_lowercase();
        let mut s = format!("{}..{} {kind} {}", r.start, r.end, r.drawing);
        for (word, v) in [("to", &r.to), ("law", &r.law), ("play", &r.play)] {
            if let Some(v) = v {
                s.push_str(&format!(" {word}={v}"));
            }
        }
        s
    }

    #[test]
    fn keys_holds_plays_and_rests() {
        let x = xsheet(
            "film \"f\" { size 64 x 48 frames 60 }\n\
             drawing a { stroke (1,1) (9,9) }\n drawing b { stroke (2,1) (9,19) }\n\
             sequence cycle length 8 { key 0 a  key 4 b }\n\
             cel c { key 2 a ease-in  key 10 b  hold 5  key 20 a  play cycle at 30 times 2 }\n",
        );
        assert_eq!((x.frames, x.width, x.height, x.opaque), (60, 64, 48, true));
        let lines: Vec<String> = x.cels[0].runs.iter().map(line).collect();
        assert_eq!(
            lines,
            [
                "0..2 rest a",
                "2..3 key a law=ease-in",
                "3..10 tween a to=b law=ease-in",
                "10..11 key b law=hold",
                "11..15 hold b",
                "15..16 hold b law=linear",
                "16..20 tween b to=a law=linear",
                "20..21 key a law=linear",
                "21..30 tween a to=a law=linear",
                "30..31 key a law=linear play=cycle",
                "31..34 tween a to=b law=linear",
                "34..35 key b law=linear play=cycle",
                "35..38 tween b to=a law=linear",
                "38..39 key a law=linear play=cycle",
                "39..42 tween a to=b law=linear",
                "42..43 key b play=cycle",
                "43..60 rest b",
            ]
        );
    }
}
