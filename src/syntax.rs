//! Source text → AST with spans. The only module that knows pest: pest types never leave it.
//!
//! Parsing recovers at top-level items (`film`, `drawing`, `sequence`, `cel`, `camera`): after an error
//! it resumes at the next line that starts an item, so one run reports every broken block. The AST keeps
//! repeated attributes (two `width`s on a stroke) as lists; `sheet` decides what is an error.

use crate::diag::{Diagnostic, FileId, Span, edit_distance};
use glam::DVec2;
use pest::Parser;
use pest::error::{ErrorVariant, InputLocation};
use pest::iterators::Pair;

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/dope.pest"]
struct DopeParser;

/// The largest number a scene may write (coordinates, moves, angles): beyond it geometry would leave
/// the range where rasterising and in-betweening stay exact.
pub const MAX_NUMBER: f64 = 1_000_000.0;

/// A value and where it was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Spanned<T> {
    pub value: T,
    pub span: Span,
}

/// A parsed scene file, items in source order.
#[derive(Debug, Clone, Default)]
pub struct SceneAst {
    pub items: Vec<Item>,
}

#[derive(Debug, Clone)]
pub enum Item {
    Film(FilmAst),
    Drawing(DrawingAst),
    Sequence(SequenceAst),
    Skeleton(SkeletonAst),
    Control(ControlAst),
    Cel(CelAst),
    Camera(CameraAst),
}

#[derive(Debug, Clone)]
pub struct FilmAst {
    pub span: Span,
    pub title: Spanned<String>,
    pub stmts: Vec<FilmStmt>,
}

#[derive(Debug, Clone)]
pub enum FilmStmt {
    Size {
        span: Span,
        width: Spanned<u64>,
        height: Spanned<u64>,
    },
    Rate(Spanned<f64>),
    Frames(Spanned<u64>),
    /// `None` is a transparent background.
    Background(Spanned<Option<String>>),
    Verify {
        span: Span,
        frames: Vec<Spanned<u64>>,
    },
}

#[derive(Debug, Clone)]
pub struct DrawingAst {
    pub span: Span,
    pub name: Spanned<String>,
    pub stmts: Vec<DrawingStmt>,
}

#[derive(Debug, Clone)]
pub enum DrawingStmt {
    Pen {
        span: Span,
        widths: Vec<Spanned<f64>>,
        colors: Vec<Spanned<String>>,
    },
    Stroke(StrokeAst),
    Fill(FillAst),
    Use {
        span: Span,
        name: Spanned<String>,
        translate: Option<Spanned<DVec2>>,
    },
}

#[derive(Debug, Clone)]
pub struct StrokeAst {
    pub span: Span,
    pub closed: bool,
    pub points: Vec<Spanned<DVec2>>,
    pub widths: Vec<Spanned<f64>>,
    pub colors: Vec<Spanned<String>>,
}

#[derive(Debug, Clone)]
pub struct FillAst {
    pub span: Span,
    pub points: Vec<Spanned<DVec2>>,
    pub color: Option<Spanned<String>>,
}

/// When a key happens: an absolute frame, or a count of frames after the timeline's cursor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Time {
    At(u64),
    After(u64),
}

#[derive(Debug, Clone, PartialEq)]
pub enum LawAst {
    Linear,
    Ease,
    EaseIn,
    EaseOut,
    EaseInOut,
    CubicBezier([Spanned<f64>; 4]),
    Steps(Spanned<u64>),
    Hold,
    Constant,
    Smooth,
}

#[derive(Debug, Clone)]
pub struct RotateAst {
    pub span: Span,
    pub degrees: Spanned<f64>,
    pub about: Option<Spanned<DVec2>>,
}

#[derive(Debug, Clone)]
pub struct KeyAst {
    pub span: Span,
    pub time: Spanned<Time>,
    pub drawing: Spanned<String>,
    pub laws: Vec<Spanned<LawAst>>,
    pub rotates: Vec<RotateAst>,
    /// `skeleton name`: the key drawing's own reference skeleton.
    pub skeletons: Vec<Spanned<String>>,
}

#[derive(Debug, Clone)]
pub enum TimelineStmt {
    Key(KeyAst),
    Hold {
        span: Span,
        frames: Spanned<u64>,
    },
    Play {
        span: Span,
        name: Spanned<String>,
        at: Option<Spanned<u64>>,
        times: Option<Spanned<u64>>,
    },
}

#[derive(Debug, Clone)]
pub struct SequenceAst {
    pub span: Span,
    pub name: Spanned<String>,
    pub length: Option<Spanned<u64>>,
    pub stmts: Vec<TimelineStmt>,
}

#[derive(Debug, Clone)]
pub struct CelAst {
    pub span: Span,
    pub name: Spanned<String>,
    /// Repeated options are kept so `sheet` can report them.
    pub levels: Vec<Spanned<u64>>,
    pub skeletons: Vec<Spanned<String>>,
    pub controls: Vec<Spanned<String>>,
    pub stmts: Vec<TimelineStmt>,
}

/// One `core … plus … minus …` triple of a skeleton.
#[derive(Debug, Clone)]
pub struct PieceAst {
    pub span: Span,
    pub core: Vec<Spanned<DVec2>>,
    pub plus: Vec<Spanned<DVec2>>,
    pub minus: Vec<Spanned<DVec2>>,
}

#[derive(Debug, Clone)]
pub struct SkeletonAst {
    pub span: Span,
    pub name: Spanned<String>,
    pub pieces: Vec<PieceAst>,
}

/// A control frame's pose: a named skeleton, or one written in place.
#[derive(Debug, Clone)]
pub enum PoseAst {
    Named(Spanned<String>),
    Inline { span: Span, pieces: Vec<PieceAst> },
}

#[derive(Debug, Clone)]
pub enum ControlStmt {
    Key {
        span: Span,
        time: Spanned<Time>,
        pose: PoseAst,
        laws: Vec<Spanned<LawAst>>,
    },
    Hold {
        span: Span,
        frames: Spanned<u64>,
    },
}

#[derive(Debug, Clone)]
pub struct ControlAst {
    pub span: Span,
    pub name: Spanned<String>,
    pub stmts: Vec<ControlStmt>,
    /// Camera blocks on the skeleton (one is allowed; `sheet` reports more).
    pub cameras: Vec<CameraAst>,
}

#[derive(Debug, Clone)]
pub struct CameraKeyAst {
    pub span: Span,
    pub time: Spanned<Time>,
    pub pans: Vec<Spanned<f64>>,
    pub tilts: Vec<Spanned<f64>>,
    pub zooms: Vec<Spanned<f64>>,
    pub rotates: Vec<Spanned<f64>>,
    pub laws: Vec<Spanned<LawAst>>,
}

#[derive(Debug, Clone)]
pub enum CameraStmt {
    Key(CameraKeyAst),
    Hold { span: Span, frames: Spanned<u64> },
}

#[derive(Debug, Clone)]
pub struct CameraAst {
    pub span: Span,
    /// The pivot of a control sequence's camera (`camera about (x, y)`); the film's camera has none.
    pub about: Option<Spanned<DVec2>>,
    pub stmts: Vec<CameraStmt>,
}

/// Parses a whole scene. Returns every syntax error found, resuming at the next top-level item after each.
pub fn parse(file: FileId, src: &str) -> Result<SceneAst, Vec<Diagnostic>> {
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
    if errors.is_empty() {
        Ok(SceneAst { items })
    } else {
        Err(errors)
    }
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

const ITEM_KEYWORDS: [&str; 7] = ["film", "drawing", "skeleton", "control", "sequence", "cel", "camera"];

/// The start of the first line at or after the error's line (and after the failed item's start) that
/// begins with a top-level keyword.
fn resume_point(src: &str, item_start: usize, error_at: usize) -> Option<usize> {
    let mut line_start = src[..error_at.min(src.len())].rfind('\n').map_or(0, |i| i + 1);
    while line_start < src.len() {
        let rest = &src[line_start..];
        let trimmed = rest.trim_start_matches([' ', '\t']);
        let word_at = line_start + (rest.len() - trimmed.len());
        if word_at > item_start
            && ITEM_KEYWORDS.iter().any(|kw| {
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

fn syntax_error(file: FileId, src: &str, at: usize, variant: &ErrorVariant<Rule>) -> Diagnostic {
    let found = found_token(src, at);
    let end = if at >= src.len() { at } else { at + found.len().max(1) };
    let span = Span::new(file, at, end.min(src.len()));
    let expected = match variant {
        ErrorVariant::ParsingError { positives, .. } => {
            let mut words: Vec<&str> = Vec::new();
            for rule in positives {
                let w = describe(*rule);
                if !words.contains(&w) {
                    words.push(w);
                }
            }
            // The closing brace reads best last: "expected `key`, `hold` or `}`".
            words.sort_by_key(|w| *w == describe(Rule::close));
            words
        }
        ErrorVariant::CustomError { message } => vec![message.as_str()],
    };
    let at_end = at >= src.len();
    let shown = if at_end {
        "the end of the file".to_string()
    } else {
        format!("`{found}`")
    };
    // An unterminated title: the string rule fails at its opening quote.
    if found.starts_with('"') && expected.contains(&describe(Rule::string)) {
        return Diagnostic::error(span, "the title is missing its closing `\"`")
            .with_label("this title")
            .with_hint("a title is written on one line: `film \"my film\" { ... }`");
    }
    let message = if expected.is_empty() {
        format!("unexpected {shown}")
    } else {
        format!("expected {}, found {shown}", or_list(&expected))
    };
    let mut d = Diagnostic::error(span, message).with_label(if expected.is_empty() {
        "not understood here".to_string()
    } else {
        format!("expected {}", or_list(&expected))
    });
    let starts_item = ITEM_KEYWORDS.contains(&found);
    if at_end || (starts_item && expected.contains(&describe(Rule::close))) {
        d = d.with_hint("the block before may be missing its closing `}`");
    }
    const LAWS: [&str; 9] = [
        "linear",
        "ease-in",
        "ease-out",
        "ease-in-out",
        "ease",
        "steps",
        "hold",
        "constant",
        "smooth",
    ];
    let laws = if expected.contains(&describe(Rule::law)) {
        &LAWS[..]
    } else {
        &[]
    };
    let items = if expected.contains(&describe(Rule::item_alone)) {
        &ITEM_KEYWORDS[..]
    } else {
        &[]
    };
    // "Did you mean": only for a misspelt word, never for punctuation or a keyword in the wrong place.
    let word = found.len() >= 2 && found.chars().all(|c| c.is_ascii_alphabetic() || c == '-') && !starts_item;
    let keyword = expected
        .iter()
        .filter_map(|w| w.strip_prefix('`').and_then(|w| w.strip_suffix('`')))
        .chain(laws.iter().copied())
        .chain(items.iter().copied())
        .filter(|w| w.len() >= 2 && w.chars().all(|c| c.is_ascii_lowercase() || c == '-'))
        .filter(|w| word && edit_distance(w, found) <= (w.len().min(found.len()) / 2).clamp(1, 2))
        .min_by_key(|w| edit_distance(w, found));
    if !found.is_ascii() {
        d = d.with_hint(
            "names are ASCII letters, digits and `_` (not starting with a digit); titles in quotes may hold any text",
        );
    }
    if found.starts_with('#') && !expected.contains(&describe(Rule::color)) {
        d = d.with_hint(
            "a comment starts with `# ` (a hash and a space) or `//`; `#` directly followed by hex digits is a colour",
        );
    }
    if let Some(k) = keyword {
        d = d.with_hint(format!("did you mean `{k}`?"));
    }
    if !at_end && expected.contains(&describe(Rule::law)) {
        d = d.with_hint(
            "the laws are `linear`, `ease-in`, `ease-out`, `ease-in-out`, `ease`, `cubic-bezier(x1, y1, x2, y2)`, `steps(n)`, `hold` and `smooth`",
        );
    }
    d
}

/// The word or character at a position, for quoting in an error.
fn found_token(src: &str, at: usize) -> &str {
    if at >= src.len() {
        return "";
    }
    let rest = &src[at..];
    let word = rest
        .char_indices()
        .find(|&(_, c)| !(c.is_alphanumeric() || c == '_' || c == '-' || c == '.' || c == '#'))
        .map_or(rest.len(), |(i, _)| i);
    if word == 0 {
        return &rest[..rest.chars().next().map_or(0, char::len_utf8)];
    }
    let mut end = word.min(40);
    while !rest.is_char_boundary(end) {
        end -= 1;
    }
    &rest[..end]
}

fn or_list(words: &[&str]) -> String {
    match words {
        [] => String::new(),
        [one] => one.to_string(),
        [init @ .., last] => format!("{} or {}", init.join(", "), last),
    }
}

/// Human wording of each rule that can appear in "expected ..." (keep in step with `grammar/dope.pest`).
fn describe(rule: Rule) -> &'static str {
    match rule {
        Rule::film => "a `film \"title\" { ... }` header",
        Rule::drawing => "a `drawing name { ... }`",
        Rule::sequence => "a `sequence name { ... }`",
        Rule::cel => "a `cel name { ... }`",
        Rule::camera => "a `camera { ... }`",
        Rule::EOI => "the end of the file",
        Rule::ident => "a name like `arm_up`",
        Rule::number => "a number",
        Rule::integer => "a whole number",
        Rule::string => "a title in double quotes",
        Rule::color => "a colour like `#c84` or `#f6f1e7`",
        Rule::point => "a point like `(120, 40)`",
        Rule::size_stmt => "`size W x H`",
        Rule::rate_stmt => "`rate FPS`",
        Rule::frames_stmt => "`frames N`",
        Rule::background_stmt => "`background #rrggbb`",
        Rule::verify_stmt => "`verify FRAME...`",
        Rule::pen_stmt => "`pen width W color #rgb`",
        Rule::stroke => "a `stroke (x, y) (x, y) ...`",
        Rule::closed => "`closed`",
        Rule::fill => "a `fill (x, y) (x, y) (x, y) ...`",
        Rule::width_attr => "`width W`",
        Rule::color_attr => "`color #rgb`",
        Rule::use_stmt => "`use drawing_name`",
        Rule::key_stmt => "a key frame like `key 12 arm_up`",
        Rule::rel_time => "a frame count like `+12`",
        Rule::rotate => "`rotate DEGREES [about (x, y)]`",
        Rule::hold_stmt => "`hold N`",
        Rule::play_stmt => "`play sequence_name`",
        Rule::law
        | Rule::law_linear
        | Rule::law_ease
        | Rule::law_ease_in
        | Rule::law_ease_out
        | Rule::law_ease_in_out
        | Rule::law_cubic
        | Rule::law_steps
        | Rule::law_hold
        | Rule::law_constant
        | Rule::law_smooth => "an interpolation law",
        Rule::camera_key => "a camera key like `key 24 pan 100 zoom 1.5`",
        Rule::cam_pan => "`pan X`",
        Rule::cam_tilt => "`tilt Y`",
        Rule::cam_zoom => "`zoom Z`",
        Rule::cam_rotate => "`rotate DEGREES`",
        Rule::kw_film => "`film`",
        Rule::kw_size => "`size`",
        Rule::kw_x => "`x`",
        Rule::kw_rate => "`rate`",
        Rule::kw_frames => "`frames`",
        Rule::kw_background => "`background`",
        Rule::kw_none => "`none`",
        Rule::kw_transparent => "`transparent`",
        Rule::kw_verify => "`verify`",
        Rule::kw_drawing => "`drawing`",
        Rule::kw_pen => "`pen`",
        Rule::kw_stroke => "`stroke`",
        Rule::kw_closed => "`closed`",
        Rule::kw_fill => "`fill`",
        Rule::kw_width => "`width`",
        Rule::kw_color => "`color`",
        Rule::kw_use => "`use`",
        Rule::kw_translate => "`translate`",
        Rule::kw_key => "`key`",
        Rule::kw_rotate => "`rotate`",
        Rule::kw_about => "`about`",
        Rule::kw_hold => "`hold`",
        Rule::kw_play => "`play`",
        Rule::kw_at => "`at`",
        Rule::kw_times => "`times`",
        Rule::kw_sequence => "`sequence`",
        Rule::kw_length => "`length`",
        Rule::kw_cel => "`cel`",
        Rule::kw_level => "`level`",
        Rule::kw_camera => "`camera`",
        Rule::kw_pan => "`pan`",
        Rule::kw_tilt => "`tilt`",
        Rule::kw_zoom => "`zoom`",
        Rule::item_alone => "a `film`, `drawing`, `skeleton`, `control`, `sequence`, `cel` or `camera` block",
        Rule::skeleton => "a `skeleton name { core ... plus ... minus ... }`",
        Rule::control => "a `control name { key F pose ... }`",
        Rule::skeleton_piece => "a skeleton piece `core (x, y)... plus (x, y)... minus (x, y)...`",
        Rule::control_key => "a control frame like `key 12 arm_pose`",
        Rule::inline_skeleton => "a pose `{ core ... plus ... minus ... }`",
        Rule::key_skeleton => "`skeleton name`",
        Rule::cel_level => "`level N`",
        Rule::cel_skeleton => "`skeleton name`",
        Rule::cel_control => "`control name`",
        Rule::control_camera => "a `camera { key ... }` on the skeleton",
        Rule::kw_skeleton => "`skeleton`",
        Rule::kw_control => "`control`",
        Rule::kw_core => "`core`",
        Rule::kw_plus => "`plus`",
        Rule::kw_minus => "`minus`",
        Rule::open => "`{`",
        Rule::lparen => "`(`",
        Rule::rparen => "`)`",
        Rule::comma => "`,`",
        Rule::close => "`}`",
        _ => "more",
    }
}

/// A long number shortened for quoting: its first digits and an ellipsis.
fn abbreviate(text: &str) -> String {
    if text.len() > 24 {
        format!("{}… ({} digits)", &text[..16], text.len())
    } else {
        text.to_string()
    }
}

/// Text without its trailing whitespace and comments. A `#` or `//` inside a quoted title is not a comment.
fn trim_trivia_end(text: &str) -> &str {
    let mut t = text.trim_end();
    loop {
        let line_start = t.rfind('\n').map_or(0, |i| i + 1);
        let line = &t[line_start..];
        let mut in_string = false;
        let mut cut = None;
        let bytes = line.as_bytes();
        for (i, &b) in bytes.iter().enumerate() {
            match b {
                b'"' => in_string = !in_string,
                b'#' if !in_string && matches!(bytes.get(i + 1), None | Some(b' ' | b'\t' | b'#' | b'\r')) => {
                    cut = Some(i);
                    break;
                }
                b'/' if !in_string && bytes.get(i + 1) == Some(&b'/') => {
                    cut = Some(i);
                    break;
                }
                _ => {}
            }
        }
        match cut {
            Some(i) => t = t[..line_start + i].trim_end(),
            None => return t,
        }
    }
}

/// The parts of a block, without its braces.
fn block(pair: Pair<'_, Rule>) -> impl Iterator<Item = Pair<'_, Rule>> {
    pair.into_inner()
        .filter(|p| !matches!(p.as_rule(), Rule::open | Rule::close))
}

/// Turns pest pairs into AST nodes; positions are offset by `base` because each item is parsed alone.
struct Builder<'e> {
    file: FileId,
    base: usize,
    errors: &'e mut Vec<Diagnostic>,
}

impl Builder<'_> {
    /// A pair's span without the whitespace and comments pest keeps at its end (an optional tail that
    /// matched nothing still consumed them), so carets underline only the statement.
    fn span(&self, pair: &Pair<'_, Rule>) -> Span {
        let s = pair.as_span();
        let end = s.start() + trim_trivia_end(s.as_str()).len();
        Span::new(self.file, self.base + s.start(), self.base + end)
    }

    fn spanned<T>(&self, pair: &Pair<'_, Rule>, value: T) -> Spanned<T> {
        Spanned {
            value,
            span: self.span(pair),
        }
    }

    fn ident(&self, pair: Pair<'_, Rule>) -> Spanned<String> {
        self.spanned(&pair, pair.as_str().to_string())
    }

    fn number(&mut self, pair: Pair<'_, Rule>) -> Spanned<f64> {
        let text = pair.as_str();
        let value = match text.parse::<f64>() {
            Ok(v) if v.abs() <= MAX_NUMBER => v,
            _ => {
                self.errors.push(
                    Diagnostic::error(
                        self.span(&pair),
                        format!("the number `{}` is out of range", abbreviate(text)),
                    )
                    .with_label(format!("numbers are at most {MAX_NUMBER} in size")),
                );
                0.0
            }
        };
        self.spanned(&pair, value)
    }

    fn integer(&mut self, pair: Pair<'_, Rule>) -> Spanned<u64> {
        let text = pair.as_str();
        let value = match text.parse::<u64>() {
            Ok(v) if v <= u32::MAX as u64 => v,
            _ => {
                self.errors.push(
                    Diagnostic::error(
                        self.span(&pair),
                        format!("the number `{}` is too large", abbreviate(text)),
                    )
                    .with_label(format!("at most {}", u32::MAX)),
                );
                0
            }
        };
        self.spanned(&pair, value)
    }

    fn point(&mut self, pair: Pair<'_, Rule>) -> Spanned<DVec2> {
        let span = self.span(&pair);
        let mut inner = pair.into_inner().filter(|p| p.as_rule() == Rule::number);
        let x = self.number(inner.next().expect("point has x")).value;
        let y = self.number(inner.next().expect("point has y")).value;
        Spanned {
            value: DVec2::new(x, y),
            span,
        }
    }

    fn time(&mut self, pair: Pair<'_, Rule>) -> Spanned<Time> {
        let span = self.span(&pair);
        match pair.as_rule() {
            Rule::rel_time => {
                let n = self.integer(pair.into_inner().next().expect("rel_time has a count"));
                Spanned {
                    value: Time::After(n.value),
                    span,
                }
            }
            _ => {
                let n = self.integer(pair);
                Spanned {
                    value: Time::At(n.value),
                    span,
                }
            }
        }
    }

    fn item(&mut self, pair: Pair<'_, Rule>) -> Item {
        match pair.as_rule() {
            Rule::film => Item::Film(self.film(pair)),
            Rule::drawing => Item::Drawing(self.drawing(pair)),
            Rule::sequence => Item::Sequence(self.sequence(pair)),
            Rule::skeleton => Item::Skeleton(self.skeleton(pair)),
            Rule::control => Item::Control(self.control(pair)),
            Rule::cel => Item::Cel(self.cel(pair)),
            Rule::camera => Item::Camera(self.camera(pair)),
            other => unreachable!("grammar: unexpected item {other:?}"),
        }
    }

    fn film(&mut self, pair: Pair<'_, Rule>) -> FilmAst {
        let span = self.span(&pair);
        let mut inner = block(pair).skip(1); // kw_film
        let title_pair = inner.next().expect("film has a title");
        let title_inner = title_pair.clone().into_inner().next().expect("string has inner");
        let title = Spanned {
            value: title_inner.as_str().to_string(),
            span: self.span(&title_pair),
        };
        let mut stmts = Vec::new();
        for stmt in inner {
            let stmt_span = self.span(&stmt);
            let rule = stmt.as_rule();
            let mut parts = stmt.into_inner().skip(1); // the keyword
            stmts.push(match rule {
                Rule::size_stmt => {
                    let width = self.integer(parts.next().expect("size has width"));
                    let height = self.integer(parts.nth(1).expect("size has height"));
                    FilmStmt::Size {
                        span: stmt_span,
                        width,
                        height,
                    }
                }
                Rule::rate_stmt => FilmStmt::Rate(self.number(parts.next().expect("rate has a value"))),
                Rule::frames_stmt => FilmStmt::Frames(self.integer(parts.next().expect("frames has a count"))),
                Rule::background_stmt => {
                    let v = parts.next().expect("background has a value");
                    let value = (v.as_rule() == Rule::color).then(|| v.as_str().to_string());
                    FilmStmt::Background(self.spanned(&v, value))
                }
                Rule::verify_stmt => {
                    let frames = parts.map(|p| self.integer(p)).collect();
                    FilmStmt::Verify {
                        span: stmt_span,
                        frames,
                    }
                }
                other => unreachable!("grammar: unexpected film statement {other:?}"),
            });
        }
        FilmAst { span, title, stmts }
    }

    fn drawing(&mut self, pair: Pair<'_, Rule>) -> DrawingAst {
        let span = self.span(&pair);
        let mut inner = block(pair).skip(1);
        let name = self.ident(inner.next().expect("drawing has a name"));
        let mut stmts = Vec::new();
        for stmt in inner {
            let stmt_span = self.span(&stmt);
            match stmt.as_rule() {
                Rule::pen_stmt => {
                    let (mut widths, mut colors) = (Vec::new(), Vec::new());
                    for attr in stmt.into_inner().skip(1) {
                        self.attr(attr, &mut widths, &mut colors);
                    }
                    stmts.push(DrawingStmt::Pen {
                        span: stmt_span,
                        widths,
                        colors,
                    });
                }
                Rule::stroke => {
                    let (mut widths, mut colors, mut points) = (Vec::new(), Vec::new(), Vec::new());
                    let mut closed = false;
                    for part in stmt.into_inner().skip(1) {
                        match part.as_rule() {
                            Rule::closed => closed = true,
                            Rule::point => points.push(self.point(part)),
                            _ => self.attr(part, &mut widths, &mut colors),
                        }
                    }
                    stmts.push(DrawingStmt::Stroke(StrokeAst {
                        span: stmt_span,
                        closed,
                        points,
                        widths,
                        colors,
                    }));
                }
                Rule::fill => {
                    let mut points = Vec::new();
                    let mut color = None;
                    for part in stmt.into_inner().skip(1) {
                        match part.as_rule() {
                            Rule::point => points.push(self.point(part)),
                            _ => {
                                let c = part.into_inner().nth(1).expect("color attr has a colour");
                                color = Some(self.spanned(&c, c.as_str().to_string()));
                            }
                        }
                    }
                    stmts.push(DrawingStmt::Fill(FillAst {
                        span: stmt_span,
                        points,
                        color,
                    }));
                }
                Rule::use_stmt => {
                    let mut parts = stmt.into_inner().skip(1);
                    let name = self.ident(parts.next().expect("use has a name"));
                    let translate = parts.nth(1).map(|p| self.point(p));
                    stmts.push(DrawingStmt::Use {
                        span: stmt_span,
                        name,
                        translate,
                    });
                }
                other => unreachable!("grammar: unexpected drawing statement {other:?}"),
            }
        }
        DrawingAst { span, name, stmts }
    }

    fn attr(&mut self, attr: Pair<'_, Rule>, widths: &mut Vec<Spanned<f64>>, colors: &mut Vec<Spanned<String>>) {
        let rule = attr.as_rule();
        let value = attr.into_inner().nth(1).expect("attribute has a value");
        match rule {
            Rule::width_attr => widths.push(self.number(value)),
            _ => colors.push(self.spanned(&value, value.as_str().to_string())),
        }
    }

    fn law(&mut self, pair: Pair<'_, Rule>) -> Spanned<LawAst> {
        let span = self.span(&pair);
        let inner = pair.into_inner().next().expect("law has a variant");
        let value = match inner.as_rule() {
            Rule::law_linear => LawAst::Linear,
            Rule::law_ease => LawAst::Ease,
            Rule::law_ease_in => LawAst::EaseIn,
            Rule::law_ease_out => LawAst::EaseOut,
            Rule::law_ease_in_out => LawAst::EaseInOut,
            Rule::law_hold => LawAst::Hold,
            Rule::law_constant => LawAst::Constant,
            Rule::law_smooth => LawAst::Smooth,
            Rule::law_steps => {
                let n = inner
                    .into_inner()
                    .find(|p| p.as_rule() == Rule::integer)
                    .expect("steps has n");
                LawAst::Steps(self.integer(n))
            }
            Rule::law_cubic => {
                let v: Vec<Spanned<f64>> = inner
                    .into_inner()
                    .filter(|p| p.as_rule() == Rule::number)
                    .map(|p| self.number(p))
                    .collect();
                let [a, b, c, d]: [Spanned<f64>; 4] = v.try_into().expect("cubic-bezier has four numbers");
                LawAst::CubicBezier([a, b, c, d])
            }
            other => unreachable!("grammar: unexpected law {other:?}"),
        };
        Spanned { value, span }
    }

    fn timeline(&mut self, stmt: Pair<'_, Rule>) -> TimelineStmt {
        let span = self.span(&stmt);
        match stmt.as_rule() {
            Rule::key_stmt => {
                let mut parts = stmt.into_inner().skip(1);
                let time = self.time(parts.next().expect("key has a time"));
                let drawing = self.ident(parts.next().expect("key has a drawing"));
                let (mut laws, mut rotates, mut skeletons) = (Vec::new(), Vec::new(), Vec::new());
                for part in parts {
                    match part.as_rule() {
                        Rule::law => laws.push(self.law(part)),
                        Rule::key_skeleton => {
                            skeletons.push(self.ident(part.into_inner().nth(1).expect("skeleton has a name")))
                        }
                        _ => rotates.push(self.rotate(part)),
                    }
                }
                TimelineStmt::Key(KeyAst {
                    span,
                    time,
                    drawing,
                    laws,
                    rotates,
                    skeletons,
                })
            }
            Rule::hold_stmt => {
                let frames = self.integer(stmt.into_inner().nth(1).expect("hold has a count"));
                TimelineStmt::Hold { span, frames }
            }
            Rule::play_stmt => {
                let mut parts = stmt.into_inner().skip(1);
                let name = self.ident(parts.next().expect("play has a name"));
                let (mut at, mut times) = (None, None);
                while let Some(kw) = parts.next() {
                    let value = self.integer(parts.next().expect("play option has a value"));
                    if kw.as_rule() == Rule::kw_at {
                        at = Some(value);
                    } else {
                        times = Some(value);
                    }
                }
                TimelineStmt::Play { span, name, at, times }
            }
            other => unreachable!("grammar: unexpected timeline statement {other:?}"),
        }
    }

    fn rotate(&mut self, pair: Pair<'_, Rule>) -> RotateAst {
        let span = self.span(&pair);
        let mut parts = pair.into_inner().skip(1);
        let degrees = self.number(parts.next().expect("rotate has degrees"));
        let about = parts.nth(1).map(|p| self.point(p));
        RotateAst { span, degrees, about }
    }

    fn sequence(&mut self, pair: Pair<'_, Rule>) -> SequenceAst {
        let span = self.span(&pair);
        let mut inner = block(pair).skip(1).peekable();
        let name = self.ident(inner.next().expect("sequence has a name"));
        let mut length = None;
        if inner.peek().is_some_and(|p| p.as_rule() == Rule::kw_length) {
            inner.next();
            length = Some(self.integer(inner.next().expect("length has a value")));
        }
        let stmts = inner.map(|s| self.timeline(s)).collect();
        SequenceAst {
            span,
            name,
            length,
            stmts,
        }
    }

    fn cel(&mut self, pair: Pair<'_, Rule>) -> CelAst {
        let span = self.span(&pair);
        let mut inner = block(pair).skip(1).peekable();
        let name = self.ident(inner.next().expect("cel has a name"));
        let (mut levels, mut skeletons, mut controls) = (Vec::new(), Vec::new(), Vec::new());
        while let Some(opt) =
            inner.next_if(|p| matches!(p.as_rule(), Rule::cel_level | Rule::cel_skeleton | Rule::cel_control))
        {
            let rule = opt.as_rule();
            let value = opt.into_inner().nth(1).expect("cel option has a value");
            match rule {
                Rule::cel_level => levels.push(self.integer(value)),
                Rule::cel_skeleton => skeletons.push(self.ident(value)),
                _ => controls.push(self.ident(value)),
            }
        }
        let stmts = inner.map(|s| self.timeline(s)).collect();
        CelAst {
            span,
            name,
            levels,
            skeletons,
            controls,
            stmts,
        }
    }

    fn piece(&mut self, pair: Pair<'_, Rule>) -> PieceAst {
        let span = self.span(&pair);
        let (mut core, mut plus, mut minus) = (Vec::new(), Vec::new(), Vec::new());
        let mut side = 0;
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::kw_core => side = 0,
                Rule::kw_plus => side = 1,
                Rule::kw_minus => side = 2,
                _ => {
                    let p = self.point(part);
                    [&mut core, &mut plus, &mut minus][side].push(p);
                }
            }
        }
        PieceAst {
            span,
            core,
            plus,
            minus,
        }
    }

    fn skeleton(&mut self, pair: Pair<'_, Rule>) -> SkeletonAst {
        let span = self.span(&pair);
        let mut inner = block(pair).skip(1);
        let name = self.ident(inner.next().expect("skeleton has a name"));
        let pieces = inner.map(|p| self.piece(p)).collect();
        SkeletonAst { span, name, pieces }
    }

    fn control(&mut self, pair: Pair<'_, Rule>) -> ControlAst {
        let span = self.span(&pair);
        let mut inner = block(pair).skip(1);
        let name = self.ident(inner.next().expect("control has a name"));
        let mut stmts = Vec::new();
        let mut cameras = Vec::new();
        for stmt in inner {
            let stmt_span = self.span(&stmt);
            match stmt.as_rule() {
                Rule::control_camera => cameras.push(self.camera(stmt)),
                Rule::control_key => {
                    let mut parts = stmt.into_inner().skip(1);
                    let time = self.time(parts.next().expect("control key has a time"));
                    let pose_pair = parts.next().expect("control key has a pose");
                    let pose = if pose_pair.as_rule() == Rule::ident {
                        PoseAst::Named(self.ident(pose_pair))
                    } else {
                        let pose_span = self.span(&pose_pair);
                        PoseAst::Inline {
                            span: pose_span,
                            pieces: block(pose_pair).map(|p| self.piece(p)).collect(),
                        }
                    };
                    let laws = parts.map(|p| self.law(p)).collect();
                    stmts.push(ControlStmt::Key {
                        span: stmt_span,
                        time,
                        pose,
                        laws,
                    });
                }
                _ => {
                    let frames = self.integer(stmt.into_inner().nth(1).expect("hold has a count"));
                    stmts.push(ControlStmt::Hold {
                        span: stmt_span,
                        frames,
                    });
                }
            }
        }
        ControlAst {
            span,
            name,
            stmts,
            cameras,
        }
    }

    fn camera(&mut self, pair: Pair<'_, Rule>) -> CameraAst {
        let span = self.span(&pair);
        let mut stmts = Vec::new();
        let mut about = None;
        for stmt in block(pair).skip(1) {
            let stmt_span = self.span(&stmt);
            match stmt.as_rule() {
                Rule::kw_about => {}
                Rule::point => about = Some(self.point(stmt)),
                Rule::camera_key => {
                    let mut parts = stmt.into_inner().skip(1);
                    let time = self.time(parts.next().expect("camera key has a time"));
                    let mut key = CameraKeyAst {
                        span: stmt_span,
                        time,
                        pans: Vec::new(),
                        tilts: Vec::new(),
                        zooms: Vec::new(),
                        rotates: Vec::new(),
                        laws: Vec::new(),
                    };
                    for part in parts {
                        let rule = part.as_rule();
                        if rule == Rule::law {
                            key.laws.push(self.law(part));
                            continue;
                        }
                        let value = self.number(part.into_inner().nth(1).expect("camera move has a value"));
                        match rule {
                            Rule::cam_pan => key.pans.push(value),
                            Rule::cam_tilt => key.tilts.push(value),
                            Rule::cam_zoom => key.zooms.push(value),
                            _ => key.rotates.push(value),
                        }
                    }
                    stmts.push(CameraStmt::Key(key));
                }
                Rule::hold_stmt => {
                    let frames = self.integer(stmt.into_inner().nth(1).expect("hold has a count"));
                    stmts.push(CameraStmt::Hold {
                        span: stmt_span,
                        frames,
                    });
                }
                other => unreachable!("grammar: unexpected camera statement {other:?}"),
            }
        }
        CameraAst { span, about, stmts }
    }
}

#[cfg(test)]
mod tests {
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
        assert_eq!(k.laws[0].value, LawAst::Hold);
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
    fn numbers_glued_to_names_are_rejected() {
        assert!(parse(FileId(0), "cel a { key 12abc d }").is_err());
    }
}
