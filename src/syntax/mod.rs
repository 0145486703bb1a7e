//! Source text → AST with spans ([`parse`]). The only module that knows pest: pest types never leave it.
//! `ast` holds the types, `lower` turns pest pairs into them, `describe` words pest's errors for people,
//! `vocabulary` is the table of keywords every reader of the language takes its words from.
//!
//! Parsing recovers at top-level items (`film`, `drawing`, `sequence`, `cel`, `camera`): after an error
//! it resumes at the next line that starts an item, so one run reports every broken block. The AST keeps
//! repeated attributes (two `width`s on a stroke) as lists; `sheet` decides what is an error.

mod ast;
mod describe;
mod format;
mod lower;
mod tokens;
pub mod vocabulary;

pub use ast::*;
pub use format::format;
pub use tokens::{Token, TokenKind, comment_spans, tokens};

use crate::diag::{Diagnostic, FileId, Span};
use describe::syntax_error;
use lower::Builder;
use pest::Parser;
use pest::error::InputLocation;

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/dope.pest"]
pub(crate) struct DopeParser;

/// The largest number a scene may write (coordinates, moves, angles): beyond it geometry would leave
/// the range where rasterising and in-betweening stay exact.
pub const MAX_NUMBER: f64 = 1_000_000.0;

/// Parses a whole scene. Returns every syntax error found, resuming at the next top-level item after each.
pub fn parse(file: FileId, src: &str) -> Result<SceneAst, Vec<Diagnostic>> {
    let (ast, errors) = parse_partial(file, src);
    if errors.is_empty() { Ok(ast) } else { Err(errors) }
}

/// Parses a whole scene, keeping the items that parsed even when others did not (what an editor
/// shows while a line is half typed), with every syntax error.
pub fn parse_partial(file: FileId, src: &str) -> (SceneAst, Vec<Diagnostic>) {
    let mut items = Vec::new();
    let mut errors = Vec::new();
    let mut pos = skip_trivia(src, 0);
    while pos < src.len() {
        match DopeParser::parse(Rule::item_alone, &src[pos..]) {
            Ok(mut pairs) => {
                let alone = pairs.next().expect("item_alone always yields its pair");
                let end = pos + alone.as_span().end();
                let mut builder = Builder {
                    file,
                    base: pos,
                    errors: &mut errors,
                };
                if let Some(item) = alone.into_inner().next() {
                    items.push(builder.item(item));
                }
                pos = skip_trivia(src, end);
            }
            Err(err) => {
                let at = match err.location {
                    InputLocation::Pos(p) => pos + p,
                    InputLocation::Span((s, _)) => pos + s,
                };
                errors.push(syntax_error(file, src, at, &err.variant));
                match resume_point(src, pos, at) {
                    Some(next) => pos = next,
                    None => break,
                }
            }
        }
    }
    let comments = tokens::comment_spans(src)
        .into_iter()
        .map(|(start, end)| Spanned {
            value: src[start..end].to_string(),
            span: Span::new(file, start, end),
        })
        .collect();
    (SceneAst { items, comments }, errors)
}

/// Skips whitespace and comments, with the grammar's comment rule.
fn skip_trivia(src: &str, mut pos: usize) -> usize {
    let bytes = src.as_bytes();
    while pos < bytes.len() {
        match bytes[pos] {
            b' ' | b'\t' | b'\r' | b'\n' => pos += 1,
            b'#' if matches!(bytes.get(pos + 1), None | Some(b' ' | b'\t' | b'#' | b'\r' | b'\n')) => {
                pos = line_end(src, pos)
            }
            b'/' if bytes.get(pos + 1) == Some(&b'/') => pos = line_end(src, pos),
            _ => break,
        }
    }
    pos
}

fn line_end(src: &str, pos: usize) -> usize {
    src[pos..].find('\n').map_or(src.len(), |i| pos + i)
}

/// The start of the first line at or after the error's line (and after the failed item's start) that
/// begins with a top-level keyword.
fn resume_point(src: &str, item_start: usize, error_at: usize) -> Option<usize> {
    let mut line_start = src[..error_at.min(src.len())].rfind('\n').map_or(0, |i| i + 1);
    while line_start < src.len() {
        let rest = &src[line_start..];
        let trimmed = rest.trim_start_matches([' ', '\t']);
        let word_at = line_start + (rest.len() - trimmed.len());
        if word_at > item_start
            && vocabulary::item_words().any(|kw| {
                trimmed.starts_with(kw)
                    && !trimmed[kw.len()..].starts_with(|c: char| c.is_ascii_alphanumeric() || c == '_')
            })
        {
            return Some(word_at);
        }
        line_start = line_end(src, line_start) + 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::lower::trim_trivia_end;
    use super::*;

    fn ok(src: &str) -> SceneAst {
        parse(FileId(0), src).unwrap_or_else(|e| panic!("{e:#?}"))
    }

    #[test]
    fn hash_colour_is_not_a_comment() {
        let ast = ok("# a comment\ndrawing a { stroke (0,0) (1,1) color #222 # trailing\n}");
        let Item::Drawing(d) = &ast.items[0] else { panic!() };
        let DrawingStmt::Stroke(s) = &d.stmts[0] else { panic!() };
        assert_eq!(s.colors[0].value, "#222");
        assert_eq!(s.points.len(), 2);
    }

    #[test]
    fn hold_law_and_hold_statement_are_told_apart() {
        let ast = ok("cel c { key 0 a hold key 10 b hold 5 key +3 a }");
        let Item::Cel(c) = &ast.items[0] else { panic!() };
        assert_eq!(c.stmts.len(), 4);
        let TimelineStmt::Key(k) = &c.stmts[0] else { panic!() };
        assert_eq!(k.laws[0].value, LawAst::Word("hold"));
        assert!(matches!(c.stmts[2], TimelineStmt::Hold { .. }));
        let TimelineStmt::Key(k) = &c.stmts[3] else { panic!() };
        assert_eq!(k.time.value, Time::After(3));
    }

    #[test]
    fn size_reads_with_and_without_spaces() {
        for src in ["film \"f\" { size 640 x 360 }", "film \"f\" { size 640x360 }"] {
            let ast = ok(src);
            let Item::Film(f) = &ast.items[0] else { panic!() };
            let FilmStmt::Size { width, height, .. } = &f.stmts[0] else {
                panic!()
            };
            assert_eq!((width.value, height.value), (640, 360));
        }
    }

    #[test]
    fn recovery_reports_each_broken_item() {
        let errors = parse(
            FileId(0),
            "cel a { key x }\ndrawing b { stroke (1,) }\ncel c { key 0 d }\n",
        )
        .unwrap_err();
        assert_eq!(errors.len(), 2, "{errors:#?}");
    }

    #[test]
    fn spans_end_at_the_last_token() {
        assert_eq!(trim_trivia_end("key 0 a   # note\n  // more\n  "), "key 0 a");
        assert_eq!(trim_trivia_end("film \"a # b\" { }"), "film \"a # b\" { }");
        assert_eq!(trim_trivia_end("stroke (1,2) color #222 "), "stroke (1,2) color #222");
        let ast = ok("cel c { key 0 a   # why\n}");
        let Item::Cel(c) = &ast.items[0] else { panic!() };
        let TimelineStmt::Key(k) = &c.stmts[0] else { panic!() };
        assert_eq!((k.span.start, k.span.end), (8, 15));
    }

    #[test]
    fn long_and_non_ascii_tokens_are_quoted_safely() {
        let long = format!("cel c {{ key 0 a {}é }}", "é".repeat(30));
        assert!(parse(FileId(0), &long).is_err());
        assert!(parse(FileId(0), "cel c { ключ 0 a }").is_err());
    }

    #[test]
    fn every_law_of_the_table_parses_to_its_row() {
        use crate::model::taper::LAWS;
        for row in LAWS {
            let ast = ok(&format!("cel c {{ key 0 d {} key 4 d }}", row.example));
            let Item::Cel(cel) = &ast.items[0] else { panic!() };
            let TimelineStmt::Key(key) = &cel.stmts[0] else {
                panic!()
            };
            assert_eq!(key.laws[0].value.word(), row.word, "{}", row.example);
            assert!(key.laws[0].value.taper().is_some(), "{}", row.example);
        }
        // The grammar's law words are exactly the table's words without parameters.
        let grammar = include_str!("../../grammar/dope.pest");
        let rule = |name: &str| {
            let line = grammar.lines().find(|l| l.starts_with(name)).expect("rule in grammar");
            // The words: the literals before the first `~` (what follows is the lookahead).
            let words = line.split('~').next().unwrap_or(line);
            words
                .split('"')
                .skip(1)
                .step_by(2)
                .map(str::to_string)
                .collect::<Vec<_>>()
        };
        let mut words = rule("law_word ");
        words.extend(rule("law_hold "));
        words.sort();
        let mut rows: Vec<String> = LAWS
            .iter()
            .filter(|l| !l.takes_params())
            .map(|l| l.word.to_string())
            .collect();
        rows.sort();
        assert_eq!(words, rows);
        for row in LAWS.iter().filter(|l| l.takes_params()) {
            assert_eq!(
                rule(&format!("law_{} ", row.word.split('-').next().unwrap()))[0],
                row.word
            );
        }
    }

    #[test]
    fn numbers_glued_to_names_are_rejected() {
        assert!(parse(FileId(0), "cel a { key 12abc d }").is_err());
    }
}
