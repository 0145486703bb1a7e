//! Spans and diagnostics: every user error, from any stage, is a [`Diagnostic`] pointing into a source file.
//!
//! Stages build diagnostics; only the CLI decides where they are printed. Rendering uses
//! codespan-reporting, which shows `file:line:col`, the source line and a caret under the span.

use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label};
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term::{self, termcolor};

/// Which loaded source a span points into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct FileId(pub u32);

/// A byte range in one source file. Small and `Copy`, so every AST node and resolved item can keep one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Span {
    pub file: FileId,
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub fn new(file: FileId, start: usize, end: usize) -> Self {
        Span {
            file,
            start: start as u32,
            end: end as u32,
        }
    }

    /// The smallest span covering both.
    pub fn join(self, other: Span) -> Span {
        Span {
            file: self.file,
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

/// One message for the user: what is wrong, where, and what would be right.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub span: Span,
    /// Lowercase, no trailing period, names in backticks.
    pub message: String,
    /// Short text under the caret of the primary span.
    pub label: String,
    /// Other places that explain the error (the earlier definition of a duplicate, the other key drawing).
    pub related: Vec<(Span, String)>,
    pub hints: Vec<String>,
}

impl Diagnostic {
    pub fn error(span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            span,
            message: message.into(),
            label: String::new(),
            related: Vec::new(),
            hints: Vec::new(),
        }
    }

    pub fn warning(span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(span, message)
        }
    }

    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = label.into();
        self
    }

    pub fn with_related(mut self, span: Span, label: impl Into<String>) -> Self {
        self.related.push((span, label.into()));
        self
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hints.push(hint.into());
        self
    }

    /// In-place forms of the builders, for diagnostics already pushed onto a list.
    pub fn label(&mut self, label: impl Into<String>) -> &mut Self {
        self.label = label.into();
        self
    }

    pub fn related_to(&mut self, span: Span, label: impl Into<String>) -> &mut Self {
        self.related.push((span, label.into()));
        self
    }

    pub fn hint(&mut self, hint: impl Into<String>) -> &mut Self {
        self.hints.push(hint.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// The source files of a scene, kept so diagnostics can quote them.
pub struct Sources {
    files: SimpleFiles<String, String>,
    /// Each file's line starts, built once: placing many diagnostics in one file stays linear.
    lines: Vec<LineIndex>,
}

impl Default for Sources {
    fn default() -> Self {
        Sources {
            files: SimpleFiles::new(),
            lines: Vec::new(),
        }
    }
}

impl Sources {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn add(&mut self, name: impl Into<String>, text: impl Into<String>) -> FileId {
        let text = text.into();
        self.lines.push(LineIndex::new(&text));
        FileId(self.files.add(name.into(), text) as u32)
    }

    /// 1-based line and column (in characters) of a byte offset in a file, as
    /// [`LineIndex::line_column`] gives them.
    pub fn line_column(&self, id: FileId, offset: usize) -> (usize, usize) {
        match self.lines.get(id.0 as usize) {
            Some(index) => index.line_column(self.text(id), offset),
            None => (1, 1),
        }
    }

    /// The name a file was added under (its path as given).
    pub fn name(&self, id: FileId) -> &str {
        self.files.get(id.0 as usize).map(|f| f.name().as_str()).unwrap_or("")
    }

    pub fn text(&self, id: FileId) -> &str {
        self.files.get(id.0 as usize).map(|f| f.source().as_str()).unwrap_or("")
    }

    /// Every file's text, in the order they were added.
    pub fn texts(&self) -> impl Iterator<Item = &str> {
        (0..).map_while(|i| self.files.get(i).ok().map(|f| f.source().as_str()))
    }

    /// Renders diagnostics as text, with ANSI colours when `color` is set.
    pub fn render(&self, diagnostics: &[Diagnostic], color: bool) -> String {
        let mut buffer = if color {
            termcolor::Buffer::ansi()
        } else {
            termcolor::Buffer::no_color()
        };
        self.emit(&mut buffer, diagnostics);
        String::from_utf8_lossy(buffer.as_slice()).into_owned()
    }

    /// Writes diagnostics to a terminal stream (colour decided by the stream).
    pub fn emit(&self, writer: &mut dyn termcolor::WriteColor, diagnostics: &[Diagnostic]) {
        let config = term::Config::default();
        for d in diagnostics {
            let cs = match d.severity {
                Severity::Error => CsDiagnostic::error(),
                Severity::Warning => CsDiagnostic::warning(),
            };
            let mut labels = vec![
                Label::primary(d.span.file.0 as usize, d.span.start as usize..d.span.end as usize)
                    .with_message(d.label.clone()),
            ];
            for (span, text) in &d.related {
                labels.push(
                    Label::secondary(span.file.0 as usize, span.start as usize..span.end as usize)
                        .with_message(text.clone()),
                );
            }
            let cs = cs
                .with_message(d.message.clone())
                .with_labels(labels)
                .with_notes(d.hints.iter().map(|h| format!("hint: {h}")).collect());
            // Writing to an in-memory buffer or stderr: a failure here has nowhere better to be reported.
            let _ = term::emit(writer, &config, &self.files, &cs);
        }
    }
}

/// Line starts of a text, to turn byte offsets into positions and back: 1-based lines and columns in
/// characters for people and JSON (`check --message-format json`), 0-based lines and UTF-16 columns
/// for editors (the Language Server Protocol's default).
#[derive(Debug, Clone)]
pub struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    pub fn new(text: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { starts }
    }

    /// The 0-based line of a byte offset and the byte offset of that line's start.
    fn line_of(&self, offset: usize) -> (usize, usize) {
        let line = self.starts.partition_point(|&s| s <= offset).saturating_sub(1);
        (line, self.starts[line])
    }

    /// 1-based line and column (in characters) of a byte offset; offsets past the end or inside a
    /// character are clamped to it.
    pub fn line_column(&self, text: &str, offset: usize) -> (usize, usize) {
        let offset = floor_char_boundary(text, offset);
        let (line, start) = self.line_of(offset);
        (line + 1, text[start..offset].chars().count() + 1)
    }

    /// 0-based line and UTF-16 column of a byte offset.
    pub fn utf16_position(&self, text: &str, offset: usize) -> (u32, u32) {
        let offset = floor_char_boundary(text, offset);
        let (line, start) = self.line_of(offset);
        let column: usize = text[start..offset].chars().map(char::len_utf16).sum();
        (line as u32, column as u32)
    }

    /// The byte offset of a 0-based line and UTF-16 column; past a line's end is its end, past the
    /// last line is the end of the text.
    pub fn utf16_offset(&self, text: &str, line: u32, column: u32) -> usize {
        let Some(&start) = self.starts.get(line as usize) else {
            return text.len();
        };
        let end = self.starts.get(line as usize + 1).map_or(text.len(), |&e| e - 1);
        let mut units = 0;
        for (i, c) in text[start..end].char_indices() {
            if units >= column as usize {
                return start + i;
            }
            units += c.len_utf16();
        }
        end
    }
}

fn floor_char_boundary(text: &str, offset: usize) -> usize {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

/// Counts errors (not warnings) in a list.
/// `1 bone`, `3 bones`: a count and its noun, for every message that counts (diagnostics, hover,
/// the command line's summaries).
pub fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}

pub fn error_count(diagnostics: &[Diagnostic]) -> usize {
    diagnostics.iter().filter(|d| d.is_error()).count()
}

/// Levenshtein distance, for "did you mean" hints.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_edits() {
        assert_eq!(edit_distance("arm_up", "arm_upp"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "key"), 3);
    }

    #[test]
    fn line_index_counts_characters_and_utf16_units() {
        let text = "ab\nκ𝄞x\n";
        let index = LineIndex::new(text);
        assert_eq!(index.line_column(text, 0), (1, 1));
        assert_eq!(index.line_column(text, 3), (2, 1));
        let x = text.find('x').unwrap();
        assert_eq!(index.line_column(text, x), (2, 3));
        assert_eq!(index.utf16_position(text, x), (1, 3));
        assert_eq!(index.utf16_offset(text, 1, 3), x);
        assert_eq!(index.utf16_offset(text, 0, 99), 2);
        assert_eq!(index.utf16_offset(text, 9, 0), text.len());
    }
}
