//! The film header (size, rate, length, background, verified frames) and the checks every statement
//! shares: colours, widths, laws, attributes given once, frames inside the film.

use super::Resolver;
use crate::diag::Span;
use crate::model::sound::{DEFAULT_AUDIO_RATE, MAX_AUDIO_RATE, MIN_AUDIO_RATE};
use crate::model::{Film, MAX_FRAMES, MAX_OVERSHOOT, MAX_PIXELS, MAX_SIDE, MAX_WIDTH, Rgba, Taper};
use crate::syntax::{FilmAst, FilmStmt, LawAst, Spanned};
use std::collections::HashMap;

impl Resolver {
    /// Sets the film's length: its `frames`, or else past the end of its longest timeline (`extents`:
    /// the frames each timeline needs); checks the verified frames against it. Returns where the
    /// length was written, if it was.
    pub(super) fn film_length(
        &mut self,
        film_ast: Option<&FilmAst>,
        film: &mut Film,
        extents: impl Iterator<Item = u64>,
    ) -> Option<Span> {
        // The film's length without `frames`: past the last key of any timeline, or the end of its last play.
        let derived = extents.max().unwrap_or(1).max(1);
        let explicit_frames = film_ast.and_then(|f| {
            f.stmts.iter().find_map(|s| match s {
                FilmStmt::Frames(n) if (1..=MAX_FRAMES).contains(&n.value) => Some(n.clone()),
                _ => None,
            })
        });
        film.frames = match &explicit_frames {
            Some(n) => n.value as u32,
            None => {
                if derived > MAX_FRAMES {
                    let span = film_ast.map_or(Span::default(), |f| f.title.span);
                    self.error(span, format!("the film would be {derived} frames long"))
                        .label(format!("its timelines run to frame {}", derived - 1))
                        .hint(format!("a film has at most {MAX_FRAMES} frames"));
                }
                derived.min(MAX_FRAMES) as u32
            }
        };
        let frames_span = explicit_frames.as_ref().map(|n| n.span);
        for v in film_ast.iter().flat_map(|f| &f.stmts).filter_map(|s| match s {
            FilmStmt::Verify { frames, .. } => Some(frames),
            _ => None,
        }) {
            for f in v {
                if f.value >= u64::from(film.frames) {
                    self.past_end(f.span, "the verified frame", f.value, film.frames, frames_span);
                }
            }
        }
        frames_span
    }

    pub(super) fn past_end(&mut self, span: Span, what: &str, frame: u64, frames: u32, frames_span: Option<Span>) {
        let d = self
            .error(
                span,
                format!(
                    "{what} {frame} is past the film's last frame {}",
                    frames.saturating_sub(1)
                ),
            )
            .label(format!("the film has frames 0 to {}", frames.saturating_sub(1)));
        if let Some(s) = frames_span {
            d.related.push((s, "the film's length is set here".into()));
        }
    }

    pub(super) fn film_header(&mut self, f: &FilmAst) -> Option<Film> {
        let mut seen: HashMap<&'static str, Span> = HashMap::new();
        let mut size = None;
        let mut rate = 24.0;
        let mut background = Some(Rgba::WHITE);
        let mut verify = Vec::new();
        let mut audio = DEFAULT_AUDIO_RATE;
        let mut ok = true;
        for stmt in &f.stmts {
            let (what, span) = match stmt {
                FilmStmt::Size { span, .. } => ("size", *span),
                FilmStmt::Rate(r) => ("rate", r.span),
                FilmStmt::Frames(n) => ("frames", n.span),
                FilmStmt::Background(b) => ("background", b.span),
                FilmStmt::Verify { span, .. } => ("verify", *span),
                FilmStmt::Audio(a) => ("audio", a.span),
            };
            if let Some(prev) = seen.get(what) {
                let prev = *prev;
                self.error(span, format!("the film's `{what}` is given twice"))
                    .label("given again here")
                    .related_to(prev, "first given here");
                ok = false;
                continue;
            }
            seen.insert(what, span);
            match stmt {
                FilmStmt::Size { width, height, .. } => {
                    let mut good = true;
                    for side in [width, height] {
                        if side.value == 0 || side.value > MAX_SIDE {
                            self.error(
                                side.span,
                                format!("a frame side of {} pixels is out of range", side.value),
                            )
                            .label(format!("expected 1 to {MAX_SIDE}"));
                            good = false;
                        }
                    }
                    if good && width.value * height.value > MAX_PIXELS {
                        self.error(
                            width.span.join(height.span),
                            format!("a frame of {} x {} is too large", width.value, height.value),
                        )
                        .label(format!("at most {MAX_PIXELS} pixels (8192 x 8192)"));
                        good = false;
                    }
                    if good {
                        size = Some((width.value as u32, height.value as u32));
                    } else {
                        ok = false;
                    }
                }
                FilmStmt::Rate(r) => {
                    if r.value <= 0.0 || r.value > 1000.0 {
                        self.error(r.span, format!("a frame rate of {} is out of range", r.value))
                            .label("expected frames per second, more than 0 and at most 1000");
                        ok = false;
                    }
                    rate = r.value;
                }
                FilmStmt::Frames(n) => {
                    if n.value == 0 || n.value > MAX_FRAMES {
                        self.error(n.span, format!("a film of {} frames is out of range", n.value))
                            .label(format!("expected 1 to {MAX_FRAMES}"));
                        ok = false;
                    }
                }
                FilmStmt::Background(b) => {
                    background = match &b.value {
                        None => None,
                        Some(text) => self.color(&Spanned {
                            value: text.clone(),
                            span: b.span,
                        }),
                    };
                }
                FilmStmt::Audio(a) => {
                    if (MIN_AUDIO_RATE..=MAX_AUDIO_RATE).contains(&a.value) {
                        audio = a.value as u32;
                    } else {
                        self.error(a.span, format!("a sample rate of {} Hz is out of range", a.value))
                            .label(format!(
                                "expected {MIN_AUDIO_RATE} to {MAX_AUDIO_RATE} samples a second"
                            ))
                            .hint("48000 is video's rate, 44100 a CD's");
                        ok = false;
                    }
                }
                FilmStmt::Verify { frames, .. } => {
                    for (i, f) in frames.iter().enumerate() {
                        if let Some(first) = frames[..i].iter().find(|g| g.value == f.value) {
                            let first = first.span;
                            self.error(f.span, format!("frame {} is listed twice in `verify`", f.value))
                                .label("listed again here")
                                .related_to(first, "first listed here");
                            ok = false;
                        }
                    }
                    verify = frames.iter().map(|f| f.value as u32).collect();
                }
            }
        }
        if size.is_none() && !seen.contains_key("size") {
            self.error(f.title.span, "the film has no `size`")
                .label("this film")
                .hint("add `size 640 x 360` (width x height in pixels) inside the `film` block");
        }
        let (width, height) = size?;
        ok.then(|| Film {
            title: f.title.value.clone(),
            width,
            height,
            rate,
            frames: 1,
            background,
            verify,
            audio,
        })
    }

    pub(super) fn color(&mut self, c: &Spanned<String>) -> Option<Rgba> {
        let parsed = Rgba::parse_hex(&c.value);
        if parsed.is_none() {
            self.error(c.span, format!("`{}` is not a colour", c.value))
                .label("expected `#rgb`, `#rgba`, `#rrggbb` or `#rrggbbaa`");
        }
        parsed
    }

    pub(super) fn width(&mut self, w: &Spanned<f64>) -> Option<f64> {
        if w.value > 0.0 && w.value <= MAX_WIDTH {
            Some(w.value)
        } else {
            self.error(w.span, format!("a stroke width of {} is out of range", w.value))
                .label(format!("expected more than 0 and at most {MAX_WIDTH} pixels"));
            None
        }
    }

    /// At most one of a repeated attribute; reports the others.
    pub(super) fn single<'v, T>(&mut self, values: &'v [Spanned<T>], what: &str) -> Option<&'v Spanned<T>> {
        for extra in values.iter().skip(1) {
            let first = values[0].span;
            self.error(extra.span, format!("{what} is given twice"))
                .label("given again here")
                .related_to(first, "first given here");
        }
        values.first()
    }

    pub(super) fn taper(&mut self, law: &Option<Spanned<LawAst>>) -> Option<Taper> {
        let Some(law) = law else { return Some(Taper::Linear) };
        Some(match &law.value {
            // The grammar only lets through the words `Taper::named` knows.
            LawAst::Word(word) => Taper::named(word).unwrap_or(Taper::Linear),
            LawAst::Steps(n) => {
                if n.value == 0 {
                    self.error(n.span, "`steps(0)` has no steps")
                        .label("expected 1 or more");
                    return None;
                }
                Taper::Steps(n.value as u32)
            }
            LawAst::CubicBezier([x1, y1, x2, y2]) => {
                let mut good = true;
                for x in [x1, x2] {
                    if !(0.0..=1.0).contains(&x.value) {
                        self.error(x.span, format!("a cubic-bezier x of {} is out of range", x.value))
                            .label("x1 and x2 must be between 0 and 1, as in CSS")
                            .hints
                            .push("the y values may go outside 0..1 to overshoot".into());
                        good = false;
                    }
                }
                for y in [y1, y2] {
                    if y.value.abs() > MAX_OVERSHOOT {
                        self.error(y.span, format!("a cubic-bezier y of {} is out of range", y.value))
                            .label(format!("y1 and y2 may overshoot, but stay within ±{MAX_OVERSHOOT}"));
                        good = false;
                    }
                }
                if !good {
                    return None;
                }
                Taper::CubicBezier {
                    x1: x1.value,
                    y1: y1.value,
                    x2: x2.value,
                    y2: y2.value,
                }
            }
        })
    }
}
