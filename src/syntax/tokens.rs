//! The concrete syntax: a scene's tokens in source order, comments included, each marked where a
//! statement starts and ends. The AST drops layout; the formatter (`format`) and the comment list of
//! [`SceneAst`](super::SceneAst) need it, so they read the text through here.
//!
//! Tokens come from pest's parse tree (its leaves), so every context-dependent reading of the grammar
//! (`640x360` is `640 x 360` after `size`, `0x360` is `0` and the name `x360` after `key`) is pest's.
//! Text between leaves is whitespace, comments (the grammar's `COMMENT` rule) or the literal words of
//! non-atomic rules (`cubic-bezier`, `steps`).

use super::vocabulary::{is_statement, keyword_of};
use super::{DopeParser, Rule};
use pest::Parser;
use pest::iterators::Pair;

/// What a token is, as far as layout cares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TokenKind {
    /// A keyword, a name or a law (`key`, `arm_up`, `ease-in-out`, `cubic-bezier`).
    Word,
    /// A number as written (`-3.5`, `24`, `+12`).
    Number,
    /// `#c84`.
    Color,
    /// A quoted title or path, quotes included.
    Str,
    Open,
    Close,
    LParen,
    RParen,
    Comma,
    /// `# …` or `// …` to the end of the line (the line break excluded, trailing blanks dropped).
    Comment,
}

/// One token with its byte range.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Token {
    pub kind: TokenKind,
    pub start: usize,
    pub end: usize,
    /// Line breaks between the previous token (or comment) and this one.
    pub newlines_before: usize,
    /// The first token of a statement or an item (`key`, `stroke`, `cel`, …, and `plus` / `minus`
    /// inside a skeleton piece, which read best on their own lines).
    pub starts_statement: bool,
    /// The last token of a statement or an item.
    pub ends_statement: bool,
}

/// The tokens of a scene, or `None` when it does not parse (its diagnostics come from
/// [`parse`](super::parse)).
pub fn tokens(src: &str) -> Option<Vec<Token>> {
    let pairs = DopeParser::parse(Rule::scene, src).ok()?;
    let mut leaves = Vec::new();
    for pair in pairs {
        walk(pair, &mut leaves, &mut false);
    }
    // Weave the comments and literal words found between leaves in, in order.
    let mut out = Vec::with_capacity(leaves.len() * 2);
    let mut pos = 0;
    for leaf in leaves {
        let newlines = gap(src, pos, leaf.start, &mut out);
        pos = leaf.end;
        out.push(Token {
            newlines_before: newlines,
            ..leaf
        });
    }
    gap(src, pos, src.len(), &mut out);
    Some(out)
}

/// The comments of a scene as byte ranges, in order, for any text: outside a quoted title, `# ` (the
/// grammar's `COMMENT` rule) or `//` to the end of the line. Cheaper than [`tokens`], and defined
/// on text that does not parse.
pub fn comment_spans(src: &str) -> Vec<(usize, usize)> {
    let bytes = src.as_bytes();
    let mut found = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'"' => {
                i += 1;
                while i < bytes.len() && !matches!(bytes[i], b'"' | b'\n') {
                    i += 1;
                }
                i += 1;
            }
            b'#' if matches!(bytes.get(i + 1), None | Some(b' ' | b'\t' | b'#' | b'\r' | b'\n')) => {
                i = push_comment(src, i, &mut found)
            }
            b'/' if bytes.get(i + 1) == Some(&b'/') => i = push_comment(src, i, &mut found),
            _ => i += 1,
        }
    }
    found
}

fn push_comment(src: &str, start: usize, found: &mut Vec<(usize, usize)>) -> usize {
    let line_end = src[start..].find('\n').map_or(src.len(), |n| start + n);
    found.push((start, start + src[start..line_end].trim_end().len()));
    line_end
}

fn walk(pair: Pair<'_, Rule>, out: &mut Vec<Token>, mark: &mut bool) {
    let rule = pair.as_rule();
    if rule == Rule::EOI {
        return;
    }
    // A statement's rule, or a keyword that begins a line of its own (a skeleton piece's `plus`).
    let statement = is_statement(rule) || keyword_of(rule).is_some_and(|k| k.starts_line());
    if statement {
        *mark = true;
    }
    let leaf = matches!(rule, Rule::string | Rule::path | Rule::rel_time) || pair.clone().into_inner().next().is_none();
    if leaf {
        let span = pair.as_span();
        let kind = match rule {
            Rule::number | Rule::integer | Rule::rel_time => TokenKind::Number,
            Rule::color => TokenKind::Color,
            Rule::string | Rule::path => TokenKind::Str,
            Rule::open => TokenKind::Open,
            Rule::close => TokenKind::Close,
            Rule::lparen => TokenKind::LParen,
            Rule::rparen => TokenKind::RParen,
            Rule::comma => TokenKind::Comma,
            _ => TokenKind::Word,
        };
        out.push(Token {
            kind,
            start: span.start(),
            end: span.end(),
            newlines_before: 0,
            starts_statement: std::mem::take(mark),
            ends_statement: false,
        });
    } else {
        for inner in pair.into_inner() {
            walk(inner, out, mark);
        }
    }
    if is_statement(rule)
        && let Some(last) = out.last_mut()
    {
        last.ends_statement = true;
    }
}

/// Scans the text between two leaves: pushes its comments and literal words, returns the line breaks
/// after the last of them.
fn gap(src: &str, from: usize, to: usize, out: &mut Vec<Token>) -> usize {
    let bytes = src.as_bytes();
    let mut newlines = 0;
    let mut i = from;
    while i < to {
        match bytes[i] {
            b'\n' => {
                newlines += 1;
                i += 1;
            }
            b' ' | b'\t' | b'\r' => i += 1,
            b'#' if matches!(bytes.get(i + 1), None | Some(b' ' | b'\t' | b'#' | b'\r' | b'\n')) => {
                i = comment(src, i, to, newlines, out);
                newlines = 0;
            }
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                i = comment(src, i, to, newlines, out);
                newlines = 0;
            }
            _ => {
                let start = i;
                while i < to && !matches!(bytes[i], b' ' | b'\t' | b'\r' | b'\n') {
                    i += 1;
                }
                out.push(Token {
                    kind: TokenKind::Word,
                    start,
                    end: i,
                    newlines_before: newlines,
                    starts_statement: false,
                    ends_statement: false,
                });
                newlines = 0;
            }
        }
    }
    newlines
}

fn comment(src: &str, start: usize, to: usize, newlines: usize, out: &mut Vec<Token>) -> usize {
    let line_end = src[start..to].find('\n').map_or(to, |n| start + n);
    let end = start + src[start..line_end].trim_end().len();
    out.push(Token {
        kind: TokenKind::Comment,
        start,
        end,
        newlines_before: newlines,
        starts_statement: false,
        ends_statement: false,
    });
    line_end
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(src: &str) -> Vec<&str> {
        tokens(src).unwrap().iter().map(|t| &src[t.start..t.end]).collect()
    }

    #[test]
    fn comments_and_colours_are_told_apart() {
        let src = "# one\ndrawing a { stroke (0,0) (1,1) color #c84 # two\n} // three";
        let t = tokens(src).unwrap();
        let comments: Vec<&str> = t
            .iter()
            .filter(|t| t.kind == TokenKind::Comment)
            .map(|t| &src[t.start..t.end])
            .collect();
        assert_eq!(comments, ["# one", "# two", "// three"]);
        assert!(
            t.iter()
                .any(|t| t.kind == TokenKind::Color && &src[t.start..t.end] == "#c84")
        );
        let spans: Vec<(usize, usize)> = t
            .iter()
            .filter(|t| t.kind == TokenKind::Comment)
            .map(|t| (t.start, t.end))
            .collect();
        assert_eq!(comment_spans(src), spans);
        assert_eq!(comment_spans("film \"a # b // c\" { } # d"), [(22, 25)]);
    }

    #[test]
    fn context_dependent_words_are_pests() {
        assert_eq!(texts("film \"f\" { size 640x360 }")[4..7], ["640", "x", "360"]);
        assert_eq!(
            texts("cel c { key 0 a cubic-bezier(0, 0, 1, 1) steps(3) }")[6..8],
            ["cubic-bezier", "("]
        );
        assert!(tokens("cel c { key }").is_none());
    }

    #[test]
    fn statements_are_marked() {
        let src = "cel c { key 0 a hold 2 }";
        let t = tokens(src).unwrap();
        let starts: Vec<&str> = t
            .iter()
            .filter(|t| t.starts_statement)
            .map(|t| &src[t.start..t.end])
            .collect();
        let ends: Vec<&str> = t
            .iter()
            .filter(|t| t.ends_statement)
            .map(|t| &src[t.start..t.end])
            .collect();
        assert_eq!(starts, ["cel", "key", "hold"]);
        assert_eq!(ends, ["a", "2", "}"]);
    }
}
