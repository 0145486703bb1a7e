//! `eval`'s JSON: a frame's evaluated geometry (the schema is in README.md, "inbetween eval"), written
//! with serde_json. Numbers are in frame pixels after the camera, printed in their shortest exact form
//! (`100`, not `100.0`).
//!
//! The layout keeps the document readable and diffable line by line: the top-level keys one per line,
//! each cel on its own line, and each cel's fills, strokes and skeleton on a line of their own.
//!
//! Also `check --message-format json`: one line of JSON per diagnostic, per file and a summary.

use crate::diag::{Diagnostic, Severity, Sources, Span};
use crate::frame::Frame;
use crate::model::{Piece, Sheet};
use serde::Serialize;
use serde_json::ser::Formatter;
use std::io;

#[derive(Serialize)]
struct Document<'a> {
    film: FilmJson<'a>,
    frame: u32,
    /// The frame's key as `render -o f_####.png` writes it with the default options.
    #[serde(skip_serializing_if = "Option::is_none")]
    key: Option<String>,
    background: Option<String>,
    /// The scene's `sound`s (left out when it has none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    sounds: Vec<SoundJson<'a>>,
    cels: Vec<CelJson<'a>>,
}

#[derive(Serialize)]
struct SoundJson<'a> {
    name: &'a str,
    file: &'a str,
    at: u32,
    gain: f64,
    /// Seconds of the file kept: from, to (`null`: its end).
    trim: (f64, Option<f64>),
    /// Where it lies in the film's mix, in samples at the film's audio rate: from, to.
    samples: (u64, u64),
}

/// Points as `[[x, y], …]`, serialised straight from the frame (a frame of millions of points is not
/// copied to be printed).
struct Points<'a>(&'a [glam::DVec2]);

impl Serialize for Points<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = serializer.serialize_seq(Some(self.0.len()))?;
        for p in self.0 {
            seq.serialize_element(&[p.x, p.y])?;
        }
        seq.end()
    }
}

#[derive(Serialize)]
struct FilmJson<'a> {
    title: &'a str,
    width: u32,
    height: u32,
    rate: f64,
    frames: u32,
}

#[derive(Serialize)]
struct CelJson<'a> {
    name: &'a str,
    level: u32,
    /// A lip-synced cel's phoneme at this frame (left out for other cels).
    #[serde(skip_serializing_if = "Option::is_none")]
    phoneme: Option<&'a str>,
    fills: Vec<FillJson<'a>>,
    strokes: Vec<StrokeJson<'a>>,
    skeleton: Option<SkeletonJson<'a>>,
}

#[derive(Serialize)]
struct FillJson<'a> {
    color: String,
    points: Points<'a>,
}

#[derive(Serialize)]
struct StrokeJson<'a> {
    closed: bool,
    width: f64,
    color: String,
    points: Points<'a>,
}

#[derive(Serialize)]
struct SkeletonJson<'a> {
    pieces: Vec<PieceJson<'a>>,
}

#[derive(Serialize)]
struct PieceJson<'a> {
    core: Points<'a>,
    plus: Points<'a>,
    minus: Points<'a>,
}

/// The evaluated geometry of a frame as JSON, ending in a newline.
pub fn frame_json(sheet: &Sheet, frame: &Frame) -> String {
    let mut out = Vec::new();
    write_frame_json(sheet, frame, None, &mut out).expect("writing to memory cannot fail");
    String::from_utf8(out).expect("serde_json writes UTF-8")
}

/// [`frame_json`] written to `out` as it is serialised (what `eval` prints: no copy of the frame's
/// points, no document in memory), with the frame's `key` when given.
pub fn write_frame_json(
    sheet: &Sheet,
    frame: &Frame,
    key: Option<&super::FrameKey>,
    mut out: impl io::Write,
) -> io::Result<()> {
    let f = &sheet.film;
    let hex = super::svg::hex;
    let document = Document {
        film: FilmJson {
            title: &f.title,
            width: f.width,
            height: f.height,
            rate: f.rate,
            frames: f.frames,
        },
        frame: frame.number,
        key: key.map(ToString::to_string),
        background: frame.background.map(hex),
        sounds: sheet
            .sound
            .iter()
            .flat_map(|t| &t.sounds)
            .map(|s| SoundJson {
                name: &s.name,
                file: &s.file,
                at: s.at,
                gain: s.gain,
                trim: s.trim,
                samples: s.span,
            })
            .collect(),
        cels: frame
            .planes
            .iter()
            .map(|plane| {
                let cel = &sheet.cels[plane.cel];
                CelJson {
                    name: &cel.name,
                    level: cel.level,
                    phoneme: sheet
                        .lipsync
                        .iter()
                        .find(|l| l.cel == cel.name)
                        .and_then(|l| l.phoneme_at(frame.number)),
                    fills: plane
                        .fills
                        .iter()
                        .map(|fl| FillJson {
                            color: hex(fl.color),
                            points: Points(&fl.points),
                        })
                        .collect(),
                    strokes: plane
                        .strokes
                        .iter()
                        .map(|s| StrokeJson {
                            closed: s.closed,
                            width: s.width,
                            color: hex(s.color),
                            points: Points(&s.points),
                        })
                        .collect(),
                    skeleton: plane.skeleton.as_ref().map(|sk| SkeletonJson {
                        pieces: sk
                            .pieces
                            .iter()
                            .map(|p: &Piece| PieceJson {
                                core: Points(&p.core),
                                plus: Points(&p.plus),
                                minus: Points(&p.minus),
                            })
                            .collect(),
                    }),
                }
            })
            .collect(),
    };
    let mut serializer = serde_json::Serializer::with_formatter(&mut out, Layout::default());
    document.serialize(&mut serializer).map_err(io::Error::other)?;
    out.write_all(b"\n")
}

/// The layout described in the module docs, with numbers in Rust's shortest round-trip form.
#[derive(Default)]
struct Layout {
    /// Open containers: whether each is an array, and how many entries it has so far.
    open: Vec<(bool, usize)>,
}

impl Layout {
    fn depth(&self) -> usize {
        self.open.len()
    }

    fn separator<W: ?Sized + io::Write>(&mut self, writer: &mut W) -> io::Result<()> {
        let depth = self.depth();
        let (is_array, count) = self.open.last_mut().expect("inside a container");
        let index = *count;
        *count += 1;
        let text = match (depth, *is_array, index) {
            // Top-level keys, one per line.
            (1, false, 0) => "\n  ",
            (1, false, _) => ",\n  ",
            // A top-level array (the cels): one entry per line.
            (2, true, 0) => "\n    ",
            (2, true, _) => ",\n    ",
            // A cel: name and level on its first line, then a line per member.
            (3, false, 0) => "",
            (3, false, 1) => ", ",
            (3, false, _) => ",\n     ",
            (_, _, 0) => "",
            _ => ", ",
        };
        writer.write_all(text.as_bytes())
    }
}

impl Formatter for Layout {
    fn write_f64<W: ?Sized + io::Write>(&mut self, writer: &mut W, value: f64) -> io::Result<()> {
        write!(writer, "{value}")
    }

    fn begin_array<W: ?Sized + io::Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.open.push((true, 0));
        writer.write_all(b"[")
    }

    fn end_array<W: ?Sized + io::Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.open.pop();
        writer.write_all(if self.depth() == 1 { b"\n  ]" } else { b"]" })
    }

    fn begin_array_value<W: ?Sized + io::Write>(&mut self, writer: &mut W, _first: bool) -> io::Result<()> {
        self.separator(writer)
    }

    fn begin_object<W: ?Sized + io::Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.open.push((false, 0));
        writer.write_all(b"{")
    }

    fn end_object<W: ?Sized + io::Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.open.pop();
        writer.write_all(if self.depth() == 0 { b"\n}" } else { b"}" })
    }

    fn begin_object_key<W: ?Sized + io::Write>(&mut self, writer: &mut W, _first: bool) -> io::Result<()> {
        self.separator(writer)
    }

    fn begin_object_value<W: ?Sized + io::Write>(&mut self, writer: &mut W) -> io::Result<()> {
        writer.write_all(b": ")
    }
}

/// Where a span is, for `check --message-format json`: 1-based lines and columns (in characters) and
/// byte offsets.
#[derive(Serialize)]
struct Place<'a> {
    file: &'a str,
    line: usize,
    column: usize,
    end_line: usize,
    end_column: usize,
    byte_start: u32,
    byte_end: u32,
}

fn place(sources: &Sources, span: Span) -> Place<'_> {
    let (line, column) = sources.line_column(span.file, span.start as usize);
    let (end_line, end_column) = sources.line_column(span.file, span.end as usize);
    Place {
        file: sources.name(span.file),
        line,
        column,
        end_line,
        end_column,
        byte_start: span.start,
        byte_end: span.end,
    }
}

#[derive(Serialize)]
struct LabelJson<'a> {
    primary: bool,
    message: &'a str,
    #[serde(flatten)]
    place: Place<'a>,
}

#[derive(Serialize)]
struct DiagnosticJson<'a> {
    #[serde(rename = "type")]
    kind: &'static str,
    severity: &'static str,
    message: &'a str,
    #[serde(flatten)]
    place: Place<'a>,
    labels: Vec<LabelJson<'a>>,
    hints: &'a [String],
}

/// One diagnostic as one line of JSON (the schema is in README.md, "Machine-readable diagnostics").
pub fn diagnostic_json(sources: &Sources, d: &Diagnostic) -> String {
    let mut labels = vec![LabelJson {
        primary: true,
        message: &d.label,
        place: place(sources, d.span),
    }];
    labels.extend(d.related.iter().map(|(span, message)| LabelJson {
        primary: false,
        message,
        place: place(sources, *span),
    }));
    let json = DiagnosticJson {
        kind: "diagnostic",
        severity: match d.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        },
        message: &d.message,
        place: place(sources, d.span),
        labels,
        hints: &d.hints,
    };
    serde_json::to_string(&json).expect("plain data serialises")
}

/// How checking one file of `check` went.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FileStatus {
    /// No errors (warnings allowed).
    Ok,
    /// The scene has errors.
    Errors,
    /// No errors, but warnings, which `--deny-warnings` makes fail.
    Denied,
    /// The file could not be read.
    Unreadable,
}

#[derive(Serialize)]
struct FileJson<'a> {
    #[serde(rename = "type")]
    kind: &'static str,
    file: &'a str,
    status: FileStatus,
    errors: usize,
    warnings: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    message: Option<&'a str>,
    /// A file without a `film` header, checked on its own.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    fragment: bool,
    /// For a fragment: the scenes of the same run that include it.
    #[serde(skip_serializing_if = "Option::is_none")]
    included_by: Option<&'a [String]>,
}

/// The line of JSON that ends one file's diagnostics.
pub fn file_json(file: &str, status: FileStatus, errors: usize, warnings: usize, message: Option<&str>) -> String {
    file_line(file, status, (errors, warnings), message, None)
}

/// [`file_json`] for a fragment (a file without a `film` header): `"fragment": true` and the scenes
/// of the run that include it, `"included_by"` (perhaps none).
pub fn fragment_json(file: &str, status: FileStatus, errors: usize, warnings: usize, included_by: &[String]) -> String {
    file_line(file, status, (errors, warnings), None, Some(included_by))
}

fn file_line(
    file: &str,
    status: FileStatus,
    (errors, warnings): (usize, usize),
    message: Option<&str>,
    included_by: Option<&[String]>,
) -> String {
    let json = FileJson {
        kind: "file",
        file,
        status,
        errors,
        warnings,
        message,
        fragment: included_by.is_some(),
        included_by,
    };
    serde_json::to_string(&json).expect("plain data serialises")
}

#[derive(Serialize)]
struct SummaryJson {
    #[serde(rename = "type")]
    kind: &'static str,
    files: usize,
    ok: usize,
    failed: usize,
    errors: usize,
    warnings: usize,
}

/// The last line of `check --message-format json`: totals over every file.
pub fn summary_json(files: usize, ok: usize, errors: usize, warnings: usize) -> String {
    let json = SummaryJson {
        kind: "summary",
        files,
        ok,
        failed: files - ok,
        errors,
        warnings,
    };
    serde_json::to_string(&json).expect("plain data serialises")
}
