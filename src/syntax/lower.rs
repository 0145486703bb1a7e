//! pest pairs → AST nodes, with our spans.

use super::ast::*;
use super::describe::abbreviate;
use super::{MAX_NUMBER, Rule};
use crate::diag::{Diagnostic, FileId, Span};
use crate::model::Interpolation;
use crate::model::taper::law;
use glam::DVec2;
use pest::iterators::Pair;

/// Text without its trailing whitespace and comments. A `#` or `//` inside a quoted title is not a comment.
pub(super) fn trim_trivia_end(text: &str) -> &str {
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
pub(super) struct Builder<'e> {
    pub(super) file: FileId,
    pub(super) base: usize,
    pub(super) errors: &'e mut Vec<Diagnostic>,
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
        let value = self.whole(pair.as_str(), self.span(&pair));
        self.spanned(&pair, value)
    }

    /// Digits as a whole number of at most `u32::MAX`; beyond it an error at `span`, and 0.
    fn whole(&mut self, text: &str, span: Span) -> u64 {
        match text.parse::<u64>() {
            Ok(v) if v <= u64::from(u32::MAX) => v,
            _ => {
                self.errors.push(
                    Diagnostic::error(span, format!("the number `{}` is too large", abbreviate(text)))
                        .with_label(format!("at most {}", u32::MAX)),
                );
                0
            }
        }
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

    pub(super) fn item(&mut self, pair: Pair<'_, Rule>) -> Item {
        match pair.as_rule() {
            Rule::film => Item::Film(self.film(pair)),
            Rule::drawing => Item::Drawing(self.drawing(pair)),
            Rule::include => Item::Include(self.include(pair)),
            Rule::sound => Item::Sound(self.sound(pair)),
            Rule::drawings_from => {
                let art = pair.into_inner().nth(1).expect("drawings from has its artwork");
                Item::Drawings(self.artwork(art))
            }
            Rule::sequence => Item::Sequence(self.sequence(pair)),
            Rule::skeleton => Item::Skeleton(self.skeleton(pair)),
            Rule::control => Item::Control(self.control(pair)),
            Rule::motion => Item::Motion(self.motion(pair)),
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
                Rule::audio_stmt => FilmStmt::Audio(self.integer(parts.next().expect("audio has a rate"))),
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
        let mut artwork = None;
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
                Rule::artwork => artwork = Some(self.artwork(stmt)),
                other => unreachable!("grammar: unexpected drawing statement {other:?}"),
            }
        }
        DrawingAst {
            span,
            name,
            stmts,
            artwork,
        }
    }

    /// A quoted path without its quotes (the span still covers them, so a caret shows the whole path).
    fn path(&self, pair: Pair<'_, Rule>) -> Spanned<String> {
        let text = pair.as_str();
        self.spanned(&pair, text[1..text.len() - 1].to_string())
    }

    fn artwork(&mut self, pair: Pair<'_, Rule>) -> ArtworkAst {
        let span = self.span(&pair);
        let mut parts = pair.into_inner().skip(1);
        let path = self.path(parts.next().expect("artwork has a path"));
        let mut art = ArtworkAst {
            span,
            path,
            tolerances: Vec::new(),
            scales: Vec::new(),
            translates: Vec::new(),
            layer: None,
        };
        for opt in parts {
            let rule = opt.as_rule();
            let value = opt.into_inner().nth(1).expect("an option has a value");
            match rule {
                Rule::tolerance_opt => art.tolerances.push(self.number(value)),
                Rule::scale_opt => art.scales.push(self.number(value)),
                _ => art.translates.push(self.point(value)),
            }
        }
        art
    }

    fn include(&mut self, pair: Pair<'_, Rule>) -> IncludeAst {
        let span = self.span(&pair);
        let path = self.path(pair.into_inner().nth(1).expect("include has a path"));
        IncludeAst { span, path }
    }

    fn sound(&mut self, pair: Pair<'_, Rule>) -> SoundAst {
        let span = self.span(&pair);
        let mut parts = pair.into_inner().skip(1);
        let name = self.ident(parts.next().expect("sound has a name"));
        let path = self.path(parts.nth(1).expect("sound has a path"));
        let at = self.integer(parts.nth(1).expect("sound has a frame"));
        let mut sound = SoundAst {
            span,
            name,
            path,
            at,
            gains: Vec::new(),
            trims: Vec::new(),
        };
        for opt in parts {
            let rule = opt.as_rule();
            let value = opt.into_inner().nth(1).expect("an option has a value");
            match rule {
                Rule::sound_gain => sound.gains.push(self.number(value)),
                _ => {
                    let trim_span = self.span(&value);
                    let (start, end) = value.as_str().split_once("..").expect("a trim has `..`");
                    let start = self.seconds(start, trim_span);
                    let end = (!end.is_empty()).then(|| self.seconds(end, trim_span));
                    let trim = Trim { start, end };
                    sound.trims.push(Spanned {
                        value: trim,
                        span: trim_span,
                    });
                }
            }
        }
        sound
    }

    /// A count of seconds (digits, so never negative) written at `span`; too large an error, and 0.
    fn seconds(&mut self, text: &str, span: Span) -> f64 {
        match text.parse::<f64>() {
            Ok(v) if v <= MAX_NUMBER => v,
            _ => {
                self.errors.push(
                    Diagnostic::error(span, format!("the number `{}` is out of range", abbreviate(text)))
                        .with_label(format!("numbers are at most {MAX_NUMBER} in size")),
                );
                0.0
            }
        }
    }

    fn lipsync(&mut self, pair: Pair<'_, Rule>, index: usize) -> LipsyncAst {
        let span = self.span(&pair);
        let mut parts = block(pair).skip(1);
        let path = self.path(parts.next().expect("lipsync has a path"));
        let at = self.integer(parts.nth(1).expect("lipsync has a frame"));
        let map = parts
            .map(|entry| {
                let mut names = entry.into_inner();
                let phoneme = self.ident(names.next().expect("a phoneme"));
                let drawing = self.ident(names.next().expect("its drawing"));
                (phoneme, drawing)
            })
            .collect();
        LipsyncAst {
            span,
            path,
            at,
            map,
            index,
        }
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
            // The word's row of the law table; the grammar's words are the table's (a test checks).
            Rule::law_word | Rule::law_hold => LawAst::Word(
                law(inner.as_str())
                    .expect("a law word of the grammar is a row of LAWS")
                    .word,
            ),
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
        let mut interpolations = Vec::new();
        while let Some(opt) = inner.next_if(|p| {
            matches!(
                p.as_rule(),
                Rule::cel_level | Rule::cel_skeleton | Rule::cel_control | Rule::interpolation
            )
        }) {
            let rule = opt.as_rule();
            if rule == Rule::interpolation {
                interpolations.push(self.interpolation(opt));
                continue;
            }
            let value = opt.into_inner().nth(1).expect("cel option has a value");
            match rule {
                Rule::cel_level => levels.push(self.integer(value)),
                Rule::cel_skeleton => skeletons.push(self.ident(value)),
                _ => controls.push(self.ident(value)),
            }
        }
        let (mut stmts, mut lipsyncs) = (Vec::new(), Vec::new());
        for s in inner {
            if s.as_rule() == Rule::lipsync_stmt {
                lipsyncs.push(self.lipsync(s, stmts.len()));
            } else {
                stmts.push(self.timeline(s));
            }
        }
        CelAst {
            span,
            name,
            levels,
            skeletons,
            controls,
            interpolations,
            stmts,
            lipsyncs,
        }
    }

    /// `joints` or `positions`.
    fn interpolation(&mut self, pair: Pair<'_, Rule>) -> Spanned<Interpolation> {
        let span = self.span(&pair);
        let word = pair.into_inner().next().map(|p| p.as_rule());
        let value = if word == Some(Rule::kw_joints) {
            Interpolation::Joints
        } else {
            Interpolation::Positions
        };
        Spanned { span, value }
    }

    fn piece(&mut self, pair: Pair<'_, Rule>) -> PieceAst {
        let span = self.span(&pair);
        let (mut core, mut plus, mut minus) = (Vec::new(), Vec::new(), Vec::new());
        let mut side = 0;
        let mut attach = None;
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::kw_core => side = 0,
                Rule::piece_attach => attach = Some(self.attach(part)),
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
            attach,
            core,
            plus,
            minus,
        }
    }

    /// `attach P.N` → the node it names.
    fn attach(&mut self, pair: Pair<'_, Rule>) -> Spanned<NodeRef> {
        let at = pair.into_inner().nth(1).expect("attach has a node");
        let span = self.span(&at);
        let (piece, node) = at.as_str().split_once('.').expect("a node reference has a dot");
        let value = NodeRef {
            piece: self.whole(piece, span),
            node: self.whole(node, span),
        };
        Spanned { span, value }
    }

    fn skeleton(&mut self, pair: Pair<'_, Rule>) -> SkeletonAst {
        let span = self.span(&pair);
        let mut inner = block(pair).skip(1);
        let name = self.ident(inner.next().expect("skeleton has a name"));
        let pieces = inner.map(|p| self.piece(p)).collect();
        SkeletonAst { span, name, pieces }
    }

    fn motion_use(&mut self, pair: Pair<'_, Rule>) -> MotionUseAst {
        let span = self.span(&pair);
        let mut inner = pair.into_inner().skip(2); // from motion
        let motion = self.ident(inner.next().expect("motion use has a motion"));
        let skeleton = self.ident(inner.nth(1).expect("motion use has a skeleton"));
        let mut m = MotionUseAst {
            span,
            motion,
            skeleton,
            at: Vec::new(),
            times: Vec::new(),
            speed: Vec::new(),
            amplitude: Vec::new(),
            mirror: None,
            root_off: None,
        };
        for opt in inner {
            let rule = opt.as_rule();
            let opt_span = self.span(&opt);
            let value = opt.into_inner().nth(1);
            match rule {
                Rule::motion_at => m.at.extend(value.map(|v| self.integer(v))),
                Rule::motion_times => m.times.extend(value.map(|v| self.integer(v))),
                Rule::motion_speed => m.speed.extend(value.map(|v| self.number(v))),
                Rule::motion_amplitude => m.amplitude.extend(value.map(|v| self.number(v))),
                Rule::motion_root_off => m.root_off = Some(opt_span),
                _ => m.mirror = Some(opt_span),
            }
        }
        m
    }

    fn motion(&mut self, pair: Pair<'_, Rule>) -> MotionAst {
        let span = self.span(&pair);
        let mut inner = block(pair).skip(1);
        let name = self.ident(inner.next().expect("motion has a name"));
        let mut m = MotionAst {
            span,
            name,
            from: None,
            blend: None,
            nodes: Vec::new(),
            keys: Vec::new(),
        };
        for part in inner {
            match part.as_rule() {
                Rule::path => m.from = Some(self.path(part)),
                Rule::motion_blend => {
                    let span = self.span(&part);
                    let mut parts = part.into_inner().skip(1);
                    let a = self.ident(parts.next().expect("blend has a first motion"));
                    let b = self.ident(parts.next().expect("blend has a second motion"));
                    let t = self.number(parts.next().expect("blend has a weight"));
                    m.blend = Some(BlendAst { span, a, b, t });
                }
                Rule::motion_nodes => {
                    for count in part.into_inner().skip(1) {
                        let mut parts = count.into_inner();
                        let n = self.integer(parts.next().expect("a node count"));
                        let attach = parts.next().map(|a| self.attach(a));
                        m.nodes.push((n, attach));
                    }
                }
                Rule::motion_key => {
                    let key_span = self.span(&part);
                    let mut parts = block(part).skip(1);
                    let frame = self.integer(parts.next().expect("motion key has a frame"));
                    let (mut laws, mut pieces) = (Vec::new(), Vec::new());
                    for p in parts {
                        if p.as_rule() == Rule::law {
                            laws.push(self.law(p));
                        } else {
                            pieces.push(self.motion_piece(p));
                        }
                    }
                    m.keys.push(MotionKeyAst {
                        span: key_span,
                        frame,
                        laws,
                        pieces,
                    });
                }
                _ => {}
            }
        }
        m
    }

    fn motion_piece(&mut self, pair: Pair<'_, Rule>) -> MotionPieceAst {
        let span = self.span(&pair);
        let mut parts = pair
            .into_inner()
            .filter(|p| matches!(p.as_rule(), Rule::point | Rule::motion_bone));
        let root = self.point(parts.next().expect("motion piece has a root"));
        let plus = self.point(parts.next().expect("motion piece has plus"));
        let minus = self.point(parts.next().expect("motion piece has minus"));
        let bones = parts
            .map(|bone| {
                let bone_span = self.span(&bone);
                let mut v = bone
                    .into_inner()
                    .filter(|p| matches!(p.as_rule(), Rule::integer | Rule::number | Rule::point));
                let index = self.integer(v.next().expect("bone has an index"));
                let turn = self.number(v.next().expect("bone has a turn"));
                let stretch = self.number(v.next().expect("bone has a stretch"));
                let plus = self.point(v.next().expect("bone has plus"));
                let minus = self.point(v.next().expect("bone has minus"));
                MotionBoneAst {
                    span: bone_span,
                    index,
                    turn,
                    stretch,
                    plus,
                    minus,
                }
            })
            .collect();
        MotionPieceAst {
            span,
            root,
            plus,
            minus,
            bones,
        }
    }

    fn control(&mut self, pair: Pair<'_, Rule>) -> ControlAst {
        let span = self.span(&pair);
        let mut inner = block(pair).skip(1);
        let name = self.ident(inner.next().expect("control has a name"));
        let mut stmts = Vec::new();
        let mut cameras = Vec::new();
        let mut motion = None;
        let mut interpolation = None;
        for stmt in inner {
            let stmt_span = self.span(&stmt);
            match stmt.as_rule() {
                Rule::interpolation => interpolation = Some(self.interpolation(stmt)),
                Rule::control_motion => motion = Some(self.motion_use(stmt)),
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
                    stmts.push(ControlStmt::Key(ControlKeyAst {
                        span: stmt_span,
                        time,
                        pose,
                        laws,
                    }));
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
            interpolation,
            stmts,
            cameras,
            motion,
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
