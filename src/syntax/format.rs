//! The canonical layout of a scene (`inbetween fmt`, and formatting in the language server).
//!
//! Works on the token stream of [`tokens`](super::tokens), so it only moves whitespace: every token is
//! written as it was (numbers as written), and a formatted scene parses to the same AST. The rules:
//! - one statement per line, two spaces per block level; `{` ends its line, `}` starts one (`} smooth`
//!   after an inline pose keeps its law), an empty block is `{}`;
//! - inside a statement, one space between tokens, points as `(x, y)`, `cubic-bezier(…)` and `steps(n)`
//!   glued; a line break the author put inside a statement (between points of a long stroke, say) is
//!   kept as a continuation line, indented four more;
//! - the key statements of a block align their time and name columns, and `core`, `plus` and `minus`
//!   align their points;
//! - comments stay where they were: a comment after code stays after that code (consecutive lines'
//!   trailing comments align), a comment on its own line stays on its own line; at most one blank line
//!   is kept where the author left blank lines between statements.
//!
//! Idempotent (`format(format(x)) == format(x)`): every decision depends on tokens and on whether line
//! breaks were there, never on how many spaces were.

use super::tokens::{Token, TokenKind, tokens};
use super::vocabulary::{KEYWORDS, Layout, keyword};
use crate::diag::{Diagnostic, FileId, Span};
use crate::model::taper::{Law, law};

/// Formats scene text. A scene with syntax errors is not formatted: its diagnostics are returned.
pub fn format(file: FileId, src: &str) -> Result<String, Vec<Diagnostic>> {
    super::parse(file, src)?;
    let tokens = tokens(src).ok_or_else(|| {
        // parse() and the whole-scene rule accept the same texts; this only guards that promise.
        vec![Diagnostic::error(
            Span::new(file, 0, 0),
            "the scene cannot be formatted",
        )]
    })?;
    Ok(layout(src, &tokens))
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LineKind {
    Key,
    Piece,
    Other,
}

#[derive(Debug)]
struct Line {
    indent: usize,
    /// Space-separated columns; each is tokens glued without spaces (`(90, 140)` is one column).
    parts: Vec<String>,
    comment: Option<String>,
    blank_before: bool,
    kind: LineKind,
    /// The block the line's statement belongs to (alignment is per block).
    block: usize,
}

impl Line {
    fn new(indent: usize, blank_before: bool, block: usize) -> Self {
        Line {
            indent,
            parts: Vec::new(),
            comment: None,
            blank_before,
            kind: LineKind::Other,
            block,
        }
    }
}

/// Whether `text` goes right after the previous token without a space.
fn glued(prev: Option<(TokenKind, &str)>, kind: TokenKind) -> bool {
    match (prev, kind) {
        (_, TokenKind::RParen | TokenKind::Comma) => true,
        (Some((TokenKind::LParen, _)), _) => true,
        (Some((TokenKind::Word, w)), TokenKind::LParen) => law(w).is_some_and(Law::takes_params),
        _ => false,
    }
}

fn layout(src: &str, tokens: &[Token]) -> String {
    let mut lines: Vec<Line> = Vec::new();
    let mut cur: Option<Line> = None;
    let mut depth = 0usize;
    // Per block level: whether a statement there has started and not ended (continuations indent).
    let mut open = vec![false];
    let mut blocks = vec![0usize];
    let mut next_block = 1;
    let mut first_in_block = true;
    let mut paren = 0usize;
    let mut prev: Option<(TokenKind, &str)> = None;

    fn flush(cur: &mut Option<Line>, lines: &mut Vec<Line>) {
        if let Some(line) = cur.take() {
            lines.push(line);
        }
    }

    for token in tokens {
        let text = &src[token.start..token.end];
        let block = *blocks.last().unwrap_or(&0);
        let blank = token.newlines_before >= 2 && !first_in_block && !lines.is_empty();
        let continuation = depth * 2 + 4;
        match token.kind {
            TokenKind::Comment => {
                if token.newlines_before == 0 && prev.is_some() {
                    // After code on the same line: it stays there, and ends that line.
                    match cur.as_mut() {
                        Some(line) => line.comment = Some(text.to_string()),
                        None => {
                            if let Some(line) = lines.last_mut() {
                                line.comment = Some(text.to_string());
                            }
                        }
                    }
                    flush(&mut cur, &mut lines);
                } else {
                    flush(&mut cur, &mut lines);
                    let indent = if open[depth] { continuation } else { depth * 2 };
                    let mut line = Line::new(indent, blank, block);
                    line.comment = Some(text.to_string());
                    lines.push(line);
                }
            }
            TokenKind::Open => {
                let line = cur.get_or_insert_with(|| Line::new(continuation, false, block));
                line.parts.push(text.to_string());
                flush(&mut cur, &mut lines);
                depth += 1;
                open.push(false);
                blocks.push(next_block);
                next_block += 1;
                first_in_block = true;
                paren = 0;
                prev = Some((token.kind, text));
                continue;
            }
            TokenKind::Close => {
                flush(&mut cur, &mut lines);
                depth = depth.saturating_sub(1);
                open.pop();
                blocks.pop();
                if open.is_empty() {
                    open.push(false);
                }
                let outer = *blocks.last().unwrap_or(&0);
                let empty_block = prev.is_some_and(|(k, _)| k == TokenKind::Open);
                let brace = lines
                    .last_mut()
                    .and_then(|l| l.parts.last_mut())
                    .filter(|_| empty_block);
                if let Some(part) = brace {
                    part.push('}');
                } else {
                    let mut line = Line::new(depth * 2, false, outer);
                    line.parts.push(text.to_string());
                    cur = Some(line);
                }
                if token.ends_statement {
                    open[depth] = false;
                }
            }
            _ => {
                if token.starts_statement {
                    flush(&mut cur, &mut lines);
                    let mut line = Line::new(depth * 2, blank, block);
                    line.kind = match keyword(text).map(|k| k.layout) {
                        Some(Layout::Key) => LineKind::Key,
                        Some(Layout::Piece) => LineKind::Piece,
                        _ => LineKind::Other,
                    };
                    cur = Some(line);
                    open[depth] = true;
                } else if cur.is_some()
                    && token.newlines_before > 0
                    && paren == 0
                    && !matches!(token.kind, TokenKind::RParen | TokenKind::Comma)
                {
                    // The author broke the statement here: keep the break.
                    flush(&mut cur, &mut lines);
                }
                let glue = !token.starts_statement && glued(prev, token.kind);
                let line = cur.get_or_insert_with(|| Line::new(continuation, false, block));
                // `(x, y)`: the space after a comma stays inside the column.
                let after_comma = paren > 0 && prev.is_some_and(|(k, _)| k == TokenKind::Comma);
                match line.parts.last_mut() {
                    Some(part) if after_comma => {
                        part.push(' ');
                        part.push_str(text);
                    }
                    Some(part) if glue => part.push_str(text),
                    _ => line.parts.push(text.to_string()),
                }
                match token.kind {
                    TokenKind::LParen => paren += 1,
                    TokenKind::RParen => paren = paren.saturating_sub(1),
                    _ => {}
                }
                if token.ends_statement {
                    open[depth] = false;
                }
            }
        }
        first_in_block = false;
        prev = Some((token.kind, text));
    }
    flush(&mut cur, &mut lines);
    render(&mut lines)
}

/// Pads the aligned columns and writes the lines out.
fn render(lines: &mut [Line]) -> String {
    use std::collections::HashMap;
    // Key statements: the time column and the name column, per block.
    let mut widths: HashMap<usize, (usize, usize)> = HashMap::new();
    for line in lines.iter().filter(|l| l.kind == LineKind::Key) {
        let w = widths.entry(line.block).or_default();
        if line.parts.len() >= 3 {
            w.0 = w.0.max(line.parts[1].chars().count());
        }
        if line.parts.len() >= 3 && line.parts[2] != "{" {
            w.1 = w.1.max(line.parts[2].chars().count());
        }
    }
    // A piece's points start after its longest keyword (`minus`).
    let piece_width = KEYWORDS
        .iter()
        .filter(|k| k.layout == Layout::Piece)
        .map(|k| k.word.len())
        .max()
        .unwrap_or(0);
    for line in lines.iter_mut() {
        match line.kind {
            LineKind::Key => {
                let (time, name) = widths[&line.block];
                let len = line.parts.len();
                if len >= 3 {
                    pad(&mut line.parts[1], time);
                }
                if len >= 4 && line.parts[2] != "{" {
                    pad(&mut line.parts[2], name);
                }
            }
            LineKind::Piece if line.parts.len() >= 2 => pad(&mut line.parts[0], piece_width),
            _ => {}
        }
    }
    let code: Vec<String> = lines
        .iter()
        .map(|l| {
            let mut s = " ".repeat(l.indent);
            s.push_str(&l.parts.join(" "));
            s
        })
        .collect();
    // Trailing comments of consecutive lines share a column, two spaces past the longest code.
    let mut column = vec![0; lines.len()];
    let mut i = 0;
    while i < lines.len() {
        let trailing = |j: usize| lines[j].comment.is_some() && !lines[j].parts.is_empty();
        if !trailing(i) {
            i += 1;
            continue;
        }
        let mut j = i + 1;
        while j < lines.len() && trailing(j) && !lines[j].blank_before {
            j += 1;
        }
        let width = (i..j).map(|k| code[k].chars().count()).max().unwrap_or(0) + 2;
        column[i..j].fill(width);
        i = j;
    }
    let mut out = String::new();
    for (k, line) in lines.iter().enumerate() {
        if line.blank_before {
            out.push('\n');
        }
        out.push_str(&code[k]);
        if let Some(comment) = &line.comment {
            if !line.parts.is_empty() {
                let have = code[k].chars().count();
                out.push_str(&" ".repeat(column[k].saturating_sub(have)));
            }
            out.push_str(comment);
        }
        out.push('\n');
    }
    out
}

fn pad(part: &mut String, width: usize) {
    let have = part.chars().count();
    part.push_str(&" ".repeat(width.saturating_sub(have)));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmt(src: &str) -> String {
        format(FileId(0), src).unwrap_or_else(|e| panic!("{e:#?}"))
    }

    #[test]
    fn lays_out_blocks_and_aligns_keys() {
        let src = "film \"f\" { size 64 x 48  rate 24 }\ncel arm level 2 { key 0 arm_up ease-in-out\n  key 24 arm_down linear hold 12 key +6 a rotate 30 about (1,2) }\n";
        assert_eq!(
            fmt(src),
            "film \"f\" {\n  size 64 x 48\n  rate 24\n}\ncel arm level 2 {\n  key 0  arm_up   ease-in-out\n  \
             key 24 arm_down linear\n  hold 12\n  key +6 a        rotate 30 about (1, 2)\n}\n"
        );
    }

    #[test]
    fn keeps_comments_where_they_were() {
        let src = "# head\n\n\ndrawing a { # after the brace\n  stroke (0,0)\n  (1,1) color #c84   # trailing\n  // own line\n  fill (0,0) (1,0) (1,1) }\n";
        assert_eq!(
            fmt(src),
            "# head\n\ndrawing a {  # after the brace\n  stroke (0, 0)\n      (1, 1) color #c84  # trailing\n  \
             // own line\n  fill (0, 0) (1, 0) (1, 1)\n}\n"
        );
    }

    #[test]
    fn inline_poses_laws_and_empty_blocks() {
        let src = "control c { key 0 { core (0,0) (1,1) plus (0,1) (1,2) minus (0,-1) (1,0) } smooth key 9 s cubic-bezier(0.25, 0.1, 0.25, 1) }\ncel e {}";
        assert_eq!(
            fmt(src),
            "control c {\n  key 0 {\n    core  (0, 0) (1, 1)\n    plus  (0, 1) (1, 2)\n    minus (0, -1) (1, 0)\n  } smooth\n  \
             key 9 s cubic-bezier(0.25, 0.1, 0.25, 1)\n}\ncel e {}\n"
        );
    }

    #[test]
    fn is_idempotent_on_awkward_text() {
        for src in [
            "cel c # a\n{ key 0 # b\n a # c\n linear # d\n hold 2 }",
            "film \"a # b\" { size 640x360 } camera { key 0 pan 1 key 9 zoom 2 }",
            "cel c { key 0x360 }",
            "drawing a { stroke (0,\n 0) (1,1) }\n\n\n// end",
        ] {
            let once = fmt(src);
            assert_eq!(fmt(&once), once, "{src:?}");
        }
    }

    #[test]
    fn refuses_text_that_does_not_parse() {
        assert!(format(FileId(0), "cel c { key }").is_err());
    }
}
