//! AST → the resolved scene ([`Sheet`]): every name resolved, every user error found here.
//!
//! The sheet is to inbetween what `usvg::Tree` is to resvg: a checked, self-contained description of the
//! film that later stages render without failing. Its guarantees:
//! - the film has a size (1..=16384 px a side, at most 64 Mpx), a positive rate and at least one frame;
//! - cels are sorted bottom to top by level, levels are distinct, every cel has at least one key;
//! - keys of a cel (and of the camera) are strictly increasing and inside the film;
//! - every pair of consecutive keys has corresponding drawings (same stroke and fill counts, same
//!   closed/open strokes), already resampled to the same point counts ([`Interval`]), so in-betweening a
//!   frame is a plain weighted sum;
//! - all numbers are finite, widths positive, zooms positive, laws' parameters valid.
//!
//! Units are pixels (y down) and frames; angles are degrees, positive counter-clockwise on screen.

use crate::diag::{Diagnostic, Span, edit_distance};
use crate::skeleton::{Control, ControlKey, Piece, Rel, Skeleton};
use crate::syntax::{
    CameraAst, CameraStmt, CelAst, ControlAst, ControlStmt, DrawingAst, DrawingStmt, FilmAst, FilmStmt, Item, LawAst,
    PieceAst, PoseAst, SceneAst, SequenceAst, SkeletonAst, Spanned, Time, TimelineStmt,
};
use crate::taper::{Akima, Taper};
use crate::tween;
use glam::DVec2;
use std::collections::HashMap;
use std::sync::Arc;

/// The largest side of a frame, in pixels.
pub const MAX_SIDE: u64 = 16384;
/// The largest frame, in pixels (8192 x 8192).
pub const MAX_PIXELS: u64 = 64 * 1024 * 1024;
/// The longest film, in frames.
pub const MAX_FRAMES: u64 = 1_000_000;
/// The range of a camera's zoom: beyond it geometry leaves the rasteriser's exact range, or vanishes.
pub const MIN_ZOOM: f64 = 0.001;
pub const MAX_ZOOM: f64 = 100.0;
/// The range of a cubic-bezier law's y values (overshoot), so in-betweens stay near their keys.
pub const MAX_OVERSHOOT: f64 = 10.0;
/// The most points a drawing may have after being split for skeleton control.
pub const MAX_BOUND_POINTS: usize = 1_000_000;

/// The widest stroke, in pixels.
pub const MAX_WIDTH: f64 = 10_000.0;

/// A colour in sRGB with straight (not premultiplied) alpha, each channel in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rgba {
    pub r: f32,
    pub g: f32,
    pub b: f32,
    pub a: f32,
}

impl Rgba {
    pub const BLACK: Rgba = Rgba {
        r: 0.0,
        g: 0.0,
        b: 0.0,
        a: 1.0,
    };
    pub const WHITE: Rgba = Rgba {
        r: 1.0,
        g: 1.0,
        b: 1.0,
        a: 1.0,
    };

    /// Channel-wise `self + (other − self)·s`, in sRGB values.
    pub fn lerp(self, other: Rgba, s: f64) -> Rgba {
        let s = s as f32;
        Rgba {
            r: self.r + (other.r - self.r) * s,
            g: self.g + (other.g - self.g) * s,
            b: self.b + (other.b - self.b) * s,
            a: self.a + (other.a - self.a) * s,
        }
    }

    /// Parses `#rgb`, `#rgba`, `#rrggbb` or `#rrggbbaa`.
    pub fn parse_hex(text: &str) -> Option<Rgba> {
        let hex = text.strip_prefix('#')?;
        if !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
            return None;
        }
        let digit = |i: usize| u8::from_str_radix(&hex[i..i + 1], 16).ok();
        let pair = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
        let (r, g, b, a) = match hex.len() {
            3 => (digit(0)? * 17, digit(1)? * 17, digit(2)? * 17, 255),
            4 => (digit(0)? * 17, digit(1)? * 17, digit(2)? * 17, digit(3)? * 17),
            6 => (pair(0)?, pair(2)?, pair(4)?, 255),
            8 => (pair(0)?, pair(2)?, pair(4)?, pair(6)?),
            _ => return None,
        };
        let f = |v: u8| f32::from(v) / 255.0;
        Some(Rgba {
            r: f(r),
            g: f(g),
            b: f(b),
            a: f(a),
        })
    }
}

/// A polyline: the paper's stroke. Closed strokes join their last point to the first.
#[derive(Debug, Clone, PartialEq)]
pub struct Stroke {
    pub points: Vec<DVec2>,
    pub closed: bool,
    pub width: f64,
    pub color: Rgba,
}

/// A closed surface, filled with the non-zero winding rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Fill {
    pub points: Vec<DVec2>,
    pub color: Rgba,
}

/// A drawing: ordered strokes (ink) and fills (paint). On a cel, paint is under ink, as on a real cel
/// where the ink is on the front and the paint on the back.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Drawing {
    pub strokes: Vec<Stroke>,
    pub fills: Vec<Fill>,
}

/// A drawing placed on a key: turned by `angle` degrees about `pivot`.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    pub drawing: Arc<Drawing>,
    pub angle: f64,
    pub pivot: DVec2,
}

/// A key frame of a cel.
#[derive(Debug, Clone)]
pub struct Key {
    pub frame: u32,
    pub drawing_name: String,
    pub pose: Pose,
    /// The law from this key to the next.
    pub taper: Taper,
    /// The key statement (inside a sequence, for played keys).
    pub span: Span,
    /// Where the key lands in the cel's timeline: the key itself, or the `play` that brought it.
    pub placed: Span,
    /// For a skeleton-bound cel: the key drawing's reference skeleton and the relative coordinates of
    /// its points on it (in [`tween::flatten`] order), converted once here.
    pub bound: Option<Bound>,
}

/// A drawing's points in relative coordinates on its reference skeleton.
#[derive(Debug, Clone)]
pub struct Bound {
    pub reference: Arc<Skeleton>,
    pub rel: Arc<Vec<Rel>>,
}

/// The in-betweens from key `i` to key `i + 1` of a cel: both drawings resampled to corresponding points.
#[derive(Debug, Clone)]
pub struct Interval {
    pub start: u32,
    pub end: u32,
    pub taper: Taper,
    pub from: Drawing,
    pub to: Drawing,
    pub angle: (f64, f64),
    pub pivot: (DVec2, DVec2),
    /// For `smooth` runs: Akima curves through the run's keys, one per point coordinate (x then y,
    /// strokes then fills, in order), over absolute frame numbers; `None` for pairwise laws.
    pub smooth: Option<Arc<SmoothRun>>,
    /// For a skeleton-bound cel: relative coordinates of `from` and `to` on their keys' reference
    /// skeletons, and those skeletons (a cel without a control sequence shows their in-between).
    pub bound: Option<(Bound, Bound)>,
}

/// Akima curves through three or more keys, for every point of corresponding drawings.
#[derive(Debug, Clone)]
pub struct SmoothRun {
    /// One curve per coordinate, in the order of [`tween::flatten`].
    pub curves: Vec<Akima>,
    /// The same resampled layout all keys of the run share (point counts, widths and colours of the
    /// first key; widths and colours still interpolate pairwise).
    pub layout: Drawing,
}

/// One plane of the cel sandwich.
#[derive(Debug, Clone)]
pub struct Cel {
    pub name: String,
    pub level: u32,
    pub span: Span,
    pub keys: Vec<Key>,
    /// `intervals[i]` runs from `keys[i]` to `keys[i + 1]`.
    pub intervals: Vec<Interval>,
    /// The control sequence giving a skeleton-bound cel's skeleton at every frame.
    pub control: Option<Arc<Control>>,
    /// Whether the cel is bound to a skeleton (then every key has `bound`).
    pub rigged: bool,
}

/// A key of the camera (the animation stand's compound and lens).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraKey {
    pub frame: u32,
    /// The artwork moves right by `pan` pixels and down by `tilt` pixels.
    pub pan: f64,
    pub tilt: f64,
    /// Magnification about the frame centre (> 0); interpolated geometrically.
    pub zoom: f64,
    /// Degrees, counter-clockwise on screen, about the frame centre.
    pub rotate: f64,
    pub taper: Taper,
}

/// The camera's keys; no keys is a still camera.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Camera {
    pub keys: Vec<CameraKey>,
    /// Per interval (from key `i` to `i + 1`): Akima curves of (pan, tilt, ln zoom, rotate) through the
    /// keys of its run of three or more `smooth` keys, if it is in one.
    pub smooth: Vec<Option<Arc<[Akima; 4]>>>,
}

/// The film header.
#[derive(Debug, Clone, PartialEq)]
pub struct Film {
    pub title: String,
    pub width: u32,
    pub height: u32,
    pub rate: f64,
    pub frames: u32,
    /// `None` is transparent.
    pub background: Option<Rgba>,
    /// Frames that golden tests compare (`verify`).
    pub verify: Vec<u32>,
}

/// The resolved scene: the contract between checking and rendering.
#[derive(Debug, Clone)]
pub struct Sheet {
    pub film: Film,
    /// Bottom to top.
    pub cels: Vec<Cel>,
    pub camera: Camera,
}

/// What resolving produced: the sheet (when there are no errors) and every diagnostic, warnings included.
pub struct Resolved {
    pub sheet: Option<Sheet>,
    pub diagnostics: Vec<Diagnostic>,
}

/// Resolves and validates a parsed scene, collecting every error.
pub fn resolve(ast: &SceneAst) -> Resolved {
    let mut r = Resolver::default();
    let sheet = r.scene(ast);
    // In reading order, whatever order the checks ran in.
    r.diags.sort_by_key(|d| (d.span.file.0, d.span.start));
    let has_errors = r.diags.iter().any(Diagnostic::is_error);
    Resolved {
        sheet: if has_errors { None } else { sheet },
        diagnostics: r.diags,
    }
}

#[derive(Default)]
struct Resolver {
    diags: Vec<Diagnostic>,
}

/// A timeline entry after expanding plays and holds, times relative to the timeline's origin.
#[derive(Debug, Clone)]
struct KeyEvent {
    frame: u64,
    drawing: Spanned<String>,
    /// The law from this key on; `None` when it was invalid (already reported).
    taper: Option<Taper>,
    rotate: Option<(f64, Option<DVec2>)>,
    /// The key statement (or the hold that copied it).
    origin: Span,
    /// Where it lands in this timeline: the key itself, or the `play` that brought it.
    placed: Span,
    /// Made by a `hold`.
    held: bool,
    /// `skeleton name` on the key: its drawing's own reference skeleton.
    skeleton: Option<Spanned<String>>,
}

#[derive(Debug, Clone, Default)]
struct Expanded {
    keys: Vec<KeyEvent>,
    /// Where the timeline's cursor ends (after the last key, hold or play).
    end: u64,
    /// The sequence's length was written (`length N`).
    explicit_length: bool,
}

/// A drawing's resolution state: not yet visited, or done (`None` when it had errors, reported once).
type DrawingSlot<'a> = (&'a DrawingAst, Option<Option<Arc<Drawing>>>);

struct Defs<'a> {
    drawings: HashMap<&'a str, DrawingSlot<'a>>,
    sequences: HashMap<&'a str, &'a SequenceAst>,
}

/// Resolved skeletons and control sequences by name (`None`: had errors, already reported).
struct Rigs<'a> {
    skeletons: &'a HashMap<String, (Span, Option<Arc<Skeleton>>)>,
    controls: &'a HashMap<String, Option<Arc<Control>>>,
}

/// A control frame after expanding holds: frame, pose, where it was written, its law.
type ControlEvent = (u64, Arc<Skeleton>, Span, Option<Taper>);

impl Resolver {
    fn error(&mut self, span: Span, message: impl Into<String>) -> &mut Diagnostic {
        self.diags.push(Diagnostic::error(span, message));
        self.diags.last_mut().expect("just pushed")
    }

    fn scene(&mut self, ast: &SceneAst) -> Option<Sheet> {
        let mut films = Vec::new();
        let mut cameras: Vec<&CameraAst> = Vec::new();
        let mut cels: Vec<&CelAst> = Vec::new();
        let mut drawing_asts: Vec<&DrawingAst> = Vec::new();
        let mut sequence_asts: Vec<&SequenceAst> = Vec::new();
        let mut skeleton_asts: Vec<&SkeletonAst> = Vec::new();
        let mut control_asts: Vec<&ControlAst> = Vec::new();
        for item in &ast.items {
            match item {
                Item::Film(f) => films.push(f),
                Item::Drawing(d) => drawing_asts.push(d),
                Item::Sequence(s) => sequence_asts.push(s),
                Item::Cel(c) => cels.push(c),
                Item::Camera(c) => cameras.push(c),
                Item::Skeleton(k) => skeleton_asts.push(k),
                Item::Control(c) => control_asts.push(c),
            }
        }

        let film_ast = match films.as_slice() {
            [] => {
                self.error(Span::default(), "the scene has no `film` header")
                    .label("expected `film \"title\" { size W x H ... }` in this file")
                    .hints
                    .push("start the file with `film \"title\" { size 640 x 360  rate 24 }`".into());
                None
            }
            [first, rest @ ..] => {
                for extra in rest {
                    self.error(extra.span, "a scene has one `film` header")
                        .label("a second `film` header")
                        .related_to(first.span, "the first `film` header is here");
                }
                Some(*first)
            }
        };
        for extra in cameras.iter().skip(1) {
            let first = cameras[0].span;
            self.error(extra.span, "a scene has one `camera`")
                .label("a second `camera`")
                .related_to(first, "the first `camera` is here");
        }

        let mut defs = Defs {
            drawings: HashMap::new(),
            sequences: HashMap::new(),
        };
        for d in &drawing_asts {
            if let Some((prev, _)) = defs.drawings.get(d.name.value.as_str()) {
                let prev_span = prev.name.span;
                self.error(d.name.span, format!("the drawing `{}` is defined twice", d.name.value))
                    .label("second definition")
                    .related_to(prev_span, "first definition");
            } else {
                defs.drawings.insert(&d.name.value, (d, None));
            }
        }
        for s in &sequence_asts {
            if let Some(prev) = defs.sequences.get(s.name.value.as_str()) {
                let prev_span = prev.name.span;
                self.error(s.name.span, format!("the sequence `{}` is defined twice", s.name.value))
                    .label("second definition")
                    .related_to(prev_span, "first definition");
            } else {
                defs.sequences.insert(&s.name.value, s);
            }
        }
        // Every drawing is checked, used or not, so errors show up while it is being drawn.
        let mut names: Vec<&str> = defs.drawings.keys().copied().collect();
        names.sort_by_key(|n| defs.drawings[n].0.span.start);
        for name in &names {
            let mut stack = Vec::new();
            self.drawing(&mut defs, name, &mut stack);
        }

        let film = film_ast.and_then(|f| self.film_header(f));

        let mut skeletons: HashMap<String, (Span, Option<Arc<Skeleton>>)> = HashMap::new();
        for k in &skeleton_asts {
            if let Some((prev, _)) = skeletons.get(&k.name.value) {
                let prev = *prev;
                self.error(k.name.span, format!("the skeleton `{}` is defined twice", k.name.value))
                    .label("second definition")
                    .related_to(prev, "first definition");
                continue;
            }
            let resolved = self.pieces(&k.pieces, k.name.span, &format!("the skeleton `{}`", k.name.value));
            skeletons.insert(k.name.value.clone(), (k.name.span, resolved.map(Arc::new)));
        }
        let mut control_events = Vec::new();
        for (i, c) in control_asts.iter().enumerate() {
            if let Some(prev) = control_asts[..i].iter().find(|p| p.name.value == c.name.value) {
                let prev = prev.name.span;
                self.error(
                    c.name.span,
                    format!("the control sequence `{}` is defined twice", c.name.value),
                )
                .label("second definition")
                .related_to(prev, "first definition");
                control_events.push(None);
                continue;
            }
            control_events.push(self.control_timeline(c, &skeletons));
        }
        // A control sequence's camera keys count towards the film's length too.
        let control_camera_ends: Vec<u64> = control_asts
            .iter()
            .flat_map(|c| c.cameras.first())
            .filter_map(|cam| {
                let mut probe = Resolver::default();
                let (events, end) = probe.camera_timeline(cam)?;
                Some(end.max(events.last().map_or(0, |e| e.0 + 1)))
            })
            .collect();

        // Timelines first: the film's length may come from them.
        let mut seq_cache: HashMap<String, Option<Expanded>> = HashMap::new();
        let mut cel_timelines = Vec::new();
        for cel in &cels {
            let mut stack = vec![];
            let expanded = self.timeline(&cel.stmts, &defs, &mut seq_cache, &mut stack);
            cel_timelines.push(expanded);
        }
        for s in &sequence_asts {
            if !seq_cache.contains_key(&s.name.value) {
                let mut stack = vec![];
                let _ = self.sequence(&s.name.value, &defs, &mut seq_cache, &mut stack);
            }
        }
        let camera_keys = cameras.first().map(|c| self.camera_timeline(c));

        // A broken or missing header still lets every cel be checked, against the frames it would have.
        let header_ok = film.is_some();
        let mut film = film.unwrap_or(Film {
            title: String::new(),
            width: 1,
            height: 1,
            rate: 24.0,
            frames: 1,
            background: None,
            verify: Vec::new(),
        });
        // The film's length without `frames`: past the last key of any timeline, or the end of its last play.
        let derived = cel_timelines
            .iter()
            .flatten()
            .map(|t| t.end.max(t.keys.last().map_or(0, |k| k.frame + 1)))
            .chain(
                camera_keys
                    .iter()
                    .flatten()
                    .map(|c| c.1.max(c.0.last().map_or(0, |k| k.0 + 1))),
            )
            .chain(
                control_events
                    .iter()
                    .flatten()
                    .map(|c| c.1.max(c.0.last().map_or(0, |k| k.0 + 1))),
            )
            .chain(control_camera_ends.iter().copied())
            .max()
            .unwrap_or(1)
            .max(1);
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

        let mut controls: HashMap<String, Option<Arc<Control>>> = HashMap::new();
        for (c, events) in control_asts.iter().zip(control_events) {
            if controls.contains_key(&c.name.value) {
                continue;
            }
            let control = events.and_then(|(events, _)| self.control(c, events, film.frames, frames_span));
            controls.insert(c.name.value.clone(), control.map(Arc::new));
        }
        let rigs = Rigs {
            skeletons: &skeletons,
            controls: &controls,
        };

        let mut resolved_cels = Vec::new();
        let mut levels: HashMap<u32, Span> = HashMap::new();
        for (index, (cel, timeline)) in cels.iter().zip(cel_timelines).enumerate() {
            if let Some(prev) = cels[..index].iter().find(|c| c.name.value == cel.name.value) {
                let prev_span = prev.name.span;
                self.error(cel.name.span, format!("the cel `{}` is defined twice", cel.name.value))
                    .label("second definition")
                    .related_to(prev_span, "first definition");
            }
            let level_ast = self.single(&cel.levels, "the cel's `level`").cloned();
            let level = level_ast.as_ref().map_or(index as u32, |l| l.value as u32);
            let level_span = level_ast.as_ref().map_or(cel.name.span, |l| l.span);
            if let Some(other) = levels.get(&level) {
                let other = *other;
                self.error(level_span, format!("two cels are on level {level}"))
                    .label(format!("`{}` is on level {level}", cel.name.value))
                    .related_to(other, "another cel is on the same level")
                    .hint("levels set the plane order (higher hides lower) and must differ; without `level`, a cel's level is its position in the file");
            } else {
                levels.insert(level, level_span);
            }
            let Some(timeline) = timeline else { continue };
            if let Some(c) = self.cel(cel, level, timeline, &defs, &rigs, (film.frames, frames_span)) {
                resolved_cels.push(c);
            }
        }
        resolved_cels.sort_by_key(|c| c.level);

        let camera = match (cameras.first(), camera_keys.flatten()) {
            (Some(_), Some((keys, _))) => self.camera(keys, film.frames, frames_span),
            _ => Camera::default(),
        };

        self.unused(&drawing_asts, &sequence_asts, &cels, &defs);
        self.unused_rigs(&skeleton_asts, &control_asts, &cels, &sequence_asts);
        if !header_ok {
            return None;
        }
        Some(Sheet {
            film,
            cels: resolved_cels,
            camera,
        })
    }

    fn past_end(&mut self, span: Span, what: &str, frame: u64, frames: u32, frames_span: Option<Span>) {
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

    fn unused(&mut self, drawings: &[&DrawingAst], sequences: &[&SequenceAst], cels: &[&CelAst], defs: &Defs) {
        let mut used_drawings = std::collections::HashSet::new();
        let mut used_sequences = std::collections::HashSet::new();
        let note_timeline = |stmts: &[TimelineStmt],
                             ud: &mut std::collections::HashSet<String>,
                             us: &mut std::collections::HashSet<String>| {
            for s in stmts {
                match s {
                    TimelineStmt::Key(k) => {
                        ud.insert(k.drawing.value.clone());
                    }
                    TimelineStmt::Play { name, .. } => {
                        us.insert(name.value.clone());
                    }
                    TimelineStmt::Hold { .. } => {}
                }
            }
        };
        for c in cels {
            note_timeline(&c.stmts, &mut used_drawings, &mut used_sequences);
        }
        for s in sequences {
            note_timeline(&s.stmts, &mut used_drawings, &mut used_sequences);
        }
        for d in drawings {
            for s in &d.stmts {
                if let DrawingStmt::Use { name, .. } = s {
                    used_drawings.insert(name.value.clone());
                }
            }
        }
        for d in drawings {
            if !used_drawings.contains(&d.name.value) && defs.drawings.contains_key(d.name.value.as_str()) {
                self.diags.push(
                    Diagnostic::warning(d.name.span, format!("the drawing `{}` is never used", d.name.value))
                        .with_label("no key, sequence or `use` names it"),
                );
            }
        }
        for s in sequences {
            if !used_sequences.contains(&s.name.value) {
                self.diags.push(
                    Diagnostic::warning(s.name.span, format!("the sequence `{}` is never played", s.name.value))
                        .with_label("no `play` names it"),
                );
            }
        }
    }

    fn film_header(&mut self, f: &FilmAst) -> Option<Film> {
        let mut seen: HashMap<&'static str, Span> = HashMap::new();
        let mut size = None;
        let mut rate = 24.0;
        let mut background = Some(Rgba::WHITE);
        let mut verify = Vec::new();
        let mut ok = true;
        for stmt in &f.stmts {
            let (what, span) = match stmt {
                FilmStmt::Size { span, .. } => ("size", *span),
                FilmStmt::Rate(r) => ("rate", r.span),
                FilmStmt::Frames(n) => ("frames", n.span),
                FilmStmt::Background(b) => ("background", b.span),
                FilmStmt::Verify { span, .. } => ("verify", *span),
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
        })
    }

    fn color(&mut self, c: &Spanned<String>) -> Option<Rgba> {
        let parsed = Rgba::parse_hex(&c.value);
        if parsed.is_none() {
            self.error(c.span, format!("`{}` is not a colour", c.value))
                .label("expected `#rgb`, `#rgba`, `#rrggbb` or `#rrggbbaa`");
        }
        parsed
    }

    fn width(&mut self, w: &Spanned<f64>) -> Option<f64> {
        if w.value > 0.0 && w.value <= MAX_WIDTH {
            Some(w.value)
        } else {
            self.error(w.span, format!("a stroke width of {} is out of range", w.value))
                .label(format!("expected more than 0 and at most {MAX_WIDTH} pixels"));
            None
        }
    }

    /// At most one of a repeated attribute; reports the others.
    fn single<'v, T>(&mut self, values: &'v [Spanned<T>], what: &str) -> Option<&'v Spanned<T>> {
        for extra in values.iter().skip(1) {
            let first = values[0].span;
            self.error(extra.span, format!("{what} is given twice"))
                .label("given again here")
                .related_to(first, "first given here");
        }
        values.first()
    }

    /// Resolves a drawing (and the drawings it uses), memoised; `None` if it has errors.
    fn drawing(&mut self, defs: &mut Defs, name: &str, stack: &mut Vec<String>) -> Option<Arc<Drawing>> {
        let (ast, done) = defs.drawings.get(name)?;
        if let Some(d) = done {
            return d.clone();
        }
        let ast: &DrawingAst = ast;
        stack.push(name.to_string());
        let mut out = Drawing::default();
        let mut ok = true;
        let mut pen_width = 1.0;
        let mut pen_color = Rgba::BLACK;
        for stmt in &ast.stmts {
            match stmt {
                DrawingStmt::Pen { widths, colors, .. } => {
                    if let Some(w) = self.single(widths, "the pen's `width`") {
                        match self.width(&w.clone()) {
                            Some(w) => pen_width = w,
                            None => ok = false,
                        }
                    }
                    if let Some(c) = self.single(colors, "the pen's `color`").cloned() {
                        match self.color(&c) {
                            Some(c) => pen_color = c,
                            None => ok = false,
                        }
                    }
                }
                DrawingStmt::Stroke(s) => {
                    let min = if s.closed { 3 } else { 2 };
                    if s.points.len() < min {
                        let kind = if s.closed { "a closed stroke" } else { "a stroke" };
                        self.error(s.span, format!("{kind} needs at least {min} points"))
                            .label(format!(
                                "{} point{} here",
                                s.points.len(),
                                if s.points.len() == 1 { "" } else { "s" }
                            ));
                        ok = false;
                    }
                    let width = match self.single(&s.widths, "the stroke's `width`").cloned() {
                        Some(w) => self.width(&w),
                        None => Some(pen_width),
                    };
                    let color = match self.single(&s.colors, "the stroke's `color`").cloned() {
                        Some(c) => self.color(&c),
                        None => Some(pen_color),
                    };
                    match (width, color) {
                        (Some(width), Some(color)) => out.strokes.push(Stroke {
                            points: s.points.iter().map(|p| p.value).collect(),
                            closed: s.closed,
                            width,
                            color,
                        }),
                        _ => ok = false,
                    }
                }
                DrawingStmt::Fill(f) => {
                    if f.points.len() < 3 {
                        self.error(f.span, "a fill needs at least 3 points").label(format!(
                            "{} point{} here",
                            f.points.len(),
                            if f.points.len() == 1 { "" } else { "s" }
                        ));
                        ok = false;
                    }
                    let color = match &f.color {
                        Some(c) => self.color(c),
                        None => Some(pen_color),
                    };
                    match color {
                        Some(color) => out.fills.push(Fill {
                            points: f.points.iter().map(|p| p.value).collect(),
                            color,
                        }),
                        None => ok = false,
                    }
                }
                DrawingStmt::Use {
                    name: used, translate, ..
                } => {
                    if stack.contains(&used.value) {
                        let cycle = stack.join("` → `");
                        self.error(used.span, format!("the drawing `{}` uses itself", used.value))
                            .label(format!("`{cycle}` → `{}`", used.value));
                        ok = false;
                        continue;
                    }
                    if !defs.drawings.contains_key(used.value.as_str()) {
                        self.unknown(used, "drawing", defs.drawings.keys().copied());
                        ok = false;
                        continue;
                    }
                    match self.drawing(defs, &used.value, stack) {
                        Some(d) => {
                            let offset = translate.as_ref().map_or(DVec2::ZERO, |t| t.value);
                            out.strokes.extend(d.strokes.iter().map(|s| Stroke {
                                points: s.points.iter().map(|p| *p + offset).collect(),
                                ..s.clone()
                            }));
                            out.fills.extend(d.fills.iter().map(|f| Fill {
                                points: f.points.iter().map(|p| *p + offset).collect(),
                                ..f.clone()
                            }));
                        }
                        None => ok = false,
                    }
                }
            }
        }
        stack.pop();
        let result = ok.then(|| Arc::new(out));
        if let Some(entry) = defs.drawings.get_mut(name) {
            entry.1 = Some(result.clone());
        }
        result
    }

    fn unknown<'n>(&mut self, name: &Spanned<String>, what: &str, known: impl Iterator<Item = &'n str>) {
        let mut known: Vec<&str> = known.collect();
        known.sort();
        let close = known
            .iter()
            .copied()
            .filter(|k| edit_distance(k, &name.value) <= 2)
            .min_by_key(|k| edit_distance(k, &name.value));
        let d = self
            .error(name.span, format!("there is no {what} named `{}`", name.value))
            .label(format!("unknown {what}"));
        if let Some(c) = close {
            d.hints.push(format!("did you mean `{c}`?"));
        } else if known.is_empty() {
            d.hints.push(format!("the scene defines no {what}s"));
        } else {
            let list: Vec<String> = known.iter().take(8).map(|k| format!("`{k}`")).collect();
            d.hints.push(format!("the {what}s are {}", list.join(", ")));
        }
    }

    fn sequence(
        &mut self,
        name: &str,
        defs: &Defs,
        cache: &mut HashMap<String, Option<Expanded>>,
        stack: &mut Vec<String>,
    ) -> Option<Expanded> {
        if let Some(done) = cache.get(name) {
            return done.clone();
        }
        let ast = *defs.sequences.get(name)?;
        stack.push(name.to_string());
        let expanded = self.timeline(&ast.stmts, defs, cache, stack);
        stack.pop();
        let expanded = expanded.and_then(|mut e| {
            let Some(len) = &ast.length else { return Some(e) };
            if len.value == 0 {
                self.error(len.span, "a sequence's length must be at least 1 frame")
                    .label("expected 1 or more");
                return None;
            }
            if let Some(k) = e.keys.iter().find(|k| k.frame >= len.value) {
                let (span, frame) = (k.placed, k.frame);
                let what = if k.held {
                    "this hold runs to frame"
                } else {
                    "this key at frame"
                };
                self.error(
                    span,
                    format!("{what} {frame}, outside the sequence's length of {} frames", len.value),
                )
                .label(format!("frame {frame} of `{name}`"))
                .related_to(len.span, format!("`{name}` is {} frames long", len.value))
                .hint("a sequence's keys lie at frames 0 to length - 1; the next play starts at its length");
                return None;
            }
            if e.end > len.value {
                self.error(
                    len.span,
                    format!(
                        "the sequence `{name}` runs for {} frames, longer than its length",
                        e.end
                    ),
                )
                .label(format!("length {}", len.value));
                return None;
            }
            e.end = len.value;
            e.explicit_length = true;
            Some(e)
        });
        cache.insert(name.to_string(), expanded.clone());
        expanded
    }

    /// Reports a timeline reaching past the longest film; true when `frame` is still inside it.
    fn within_limit(&mut self, frame: u64, span: Span) -> bool {
        if frame < MAX_FRAMES {
            return true;
        }
        self.error(
            span,
            format!("this reaches frame {frame}, past the longest film ({MAX_FRAMES} frames)"),
        )
        .label("too far");
        false
    }

    /// Flattens keys, holds and plays into key events in time order, checking order and references.
    /// Laws are checked here, once per statement, however often a sequence is played.
    fn timeline(
        &mut self,
        stmts: &[TimelineStmt],
        defs: &Defs,
        cache: &mut HashMap<String, Option<Expanded>>,
        stack: &mut Vec<String>,
    ) -> Option<Expanded> {
        let mut out = Expanded::default();
        let mut cursor: u64 = 0;
        let mut ok = true;
        for stmt in stmts {
            match stmt {
                TimelineStmt::Key(k) => {
                    let frame = match k.time.value {
                        Time::At(f) => f,
                        Time::After(d) => cursor + d,
                    };
                    if !defs.drawings.contains_key(k.drawing.value.as_str()) {
                        self.unknown(&k.drawing, "drawing", defs.drawings.keys().copied());
                        ok = false;
                    }
                    let law = self.single(&k.laws, "the key's law").cloned();
                    let taper = self.taper(&law);
                    let rotate = self.single_rotate(k);
                    let skeleton = self.single(&k.skeletons, "the key's `skeleton`").cloned();
                    if let Some(prev) = out.keys.last() {
                        if frame <= prev.frame {
                            let (prev_frame, prev_span) = (prev.frame, prev.placed);
                            self.error(
                                k.time.span,
                                format!(
                                    "this key at frame {frame} is not after the previous key at frame {prev_frame}"
                                ),
                            )
                            .label("keys must be in increasing frame order")
                            .related_to(prev_span, format!("the previous key is at frame {prev_frame}"));
                            ok = false;
                        }
                    }
                    if !self.within_limit(frame, k.time.span) {
                        return None;
                    }
                    out.keys.push(KeyEvent {
                        frame,
                        drawing: k.drawing.clone(),
                        taper,
                        rotate,
                        origin: k.span,
                        placed: k.span,
                        held: false,
                        skeleton,
                    });
                    cursor = frame;
                }
                TimelineStmt::Hold { span, frames } => {
                    let Some(prev) = out.keys.last().cloned() else {
                        self.error(*span, "`hold` needs a key before it")
                            .label("nothing to hold yet")
                            .hint("put a `key FRAME drawing` before the hold");
                        ok = false;
                        continue;
                    };
                    if frames.value == 0 {
                        self.error(frames.span, "a hold of 0 frames holds nothing")
                            .label("expected 1 or more");
                        ok = false;
                        continue;
                    }
                    // The held image is a copy of the last key at the end of the hold; the law the key had
                    // applies from there to the next key, and the last key itself now holds.
                    let end = cursor + frames.value;
                    if !self.within_limit(end, *span) {
                        return None;
                    }
                    out.keys.last_mut().expect("checked above").taper = Some(Taper::Hold);
                    out.keys.push(KeyEvent {
                        frame: end,
                        origin: *span,
                        placed: *span,
                        held: true,
                        ..prev
                    });
                    cursor = end;
                }
                TimelineStmt::Play { span, name, at, times } => {
                    if stack.contains(&name.value) {
                        let cycle = stack.join("` → `");
                        self.error(name.span, format!("the sequence `{}` plays itself", name.value))
                            .label(format!("`{cycle}` → `{}`", name.value));
                        ok = false;
                        continue;
                    }
                    if !defs.sequences.contains_key(name.value.as_str()) {
                        self.unknown(name, "sequence", defs.sequences.keys().copied());
                        ok = false;
                        continue;
                    }
                    let Some(seq) = self.sequence(&name.value, defs, cache, stack) else {
                        ok = false;
                        continue;
                    };
                    let start = at.as_ref().map_or(cursor, |a| a.value);
                    let repeat = times.as_ref().map_or(1, |t| t.value);
                    if repeat == 0 {
                        let t = times.as_ref().expect("repeat 0 comes from `times`");
                        self.error(t.span, "`times 0` plays nothing")
                            .label("expected 1 or more");
                        ok = false;
                        continue;
                    }
                    if repeat > 1 && seq.end == 0 {
                        let t = times.as_ref().expect("repeat > 1 comes from `times`");
                        self.error(t.span, format!("`{}` has no length to repeat by", name.value))
                            .label("each repetition would start on the same frame")
                            .hint(format!(
                                "give the sequence a length: `sequence {} length N {{ ... }}`",
                                name.value
                            ));
                        ok = false;
                        continue;
                    }
                    // Checked before expanding, so a huge `times` costs nothing.
                    let end = start + repeat * seq.end;
                    let last = start + (repeat - 1) * seq.end + seq.keys.last().map_or(0, |k| k.frame);
                    if !self.within_limit(end.max(last), *span) {
                        return None;
                    }
                    'plays: for r in 0..repeat {
                        let offset = start + r * seq.end;
                        for k in &seq.keys {
                            let frame = offset + k.frame;
                            if let Some(prev) = out.keys.last() {
                                if frame <= prev.frame {
                                    let (prev_frame, prev_span) = (prev.frame, prev.placed);
                                    let d = self
                                        .error(
                                            *span,
                                            format!(
                                                "this play puts a key at frame {frame}, not after the previous key at frame {prev_frame}"
                                            ),
                                        )
                                        .label(format!("`{}` starts at frame {offset}", name.value))
                                        .related_to(k.origin, "this key of the sequence")
                                        .related_to(prev_span, format!("the previous key is at frame {prev_frame}"));
                                    if !seq.explicit_length {
                                        d.hints.push(format!(
                                            "give `{}` a `length` so that plays follow each other",
                                            name.value
                                        ));
                                    }
                                    ok = false;
                                    break 'plays;
                                }
                            }
                            out.keys.push(KeyEvent {
                                frame,
                                placed: *span,
                                ..k.clone()
                            });
                        }
                    }
                    cursor = end;
                }
            }
        }
        out.end = cursor;
        ok.then_some(out)
    }

    fn single_rotate(&mut self, k: &crate::syntax::KeyAst) -> Option<(f64, Option<DVec2>)> {
        for extra in k.rotates.iter().skip(1) {
            let first = k.rotates[0].span;
            self.error(extra.span, "the key's `rotate` is given twice")
                .label("given again here")
                .related_to(first, "first given here");
        }
        k.rotates
            .first()
            .map(|r| (r.degrees.value, r.about.as_ref().map(|p| p.value)))
    }

    fn taper(&mut self, law: &Option<Spanned<LawAst>>) -> Option<Taper> {
        let Some(law) = law else { return Some(Taper::Linear) };
        Some(match &law.value {
            LawAst::Linear => Taper::Linear,
            LawAst::Ease => Taper::EASE,
            LawAst::EaseIn => Taper::EaseIn,
            LawAst::EaseOut => Taper::EaseOut,
            LawAst::EaseInOut => Taper::EaseInOut,
            LawAst::Hold | LawAst::Constant => Taper::Hold,
            LawAst::Smooth => Taper::Smooth,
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

    fn cel(
        &mut self,
        cel: &CelAst,
        level: u32,
        timeline: Expanded,
        defs: &Defs,
        rigs: &Rigs,
        (frames, frames_span): (u32, Option<Span>),
    ) -> Option<Cel> {
        if timeline.keys.is_empty() {
            self.error(cel.name.span, format!("the cel `{}` has no key frames", cel.name.value))
                .label("nothing to show")
                .hints
                .push("give it a drawing: `key 0 drawing_name`".into());
            return None;
        }
        let mut ok = true;
        let mut keys = Vec::new();
        let past: Vec<&KeyEvent> = timeline.keys.iter().filter(|k| k.frame >= u64::from(frames)).collect();
        if let Some(first) = past.first() {
            let (span, frame) = (first.placed, first.frame);
            self.past_end(span, "the key at frame", frame, frames, frames_span);
            if past.len() > 1 {
                self.diags.last_mut().expect("just reported").hints.push(format!(
                    "{} more key{} of `{}` come after it",
                    past.len() - 1,
                    if past.len() == 2 { "" } else { "s" },
                    cel.name.value
                ));
            }
            return None;
        }
        // Pivot rule: a key without `about` takes the previous key's pivot, else the next key's that names
        // one, else the centre of its drawing's bounding box.
        let named_pivots: Vec<Option<DVec2>> = timeline.keys.iter().map(|k| k.rotate.and_then(|r| r.1)).collect();
        let mut last_pivot: Option<DVec2> = None;
        for (i, k) in timeline.keys.iter().enumerate() {
            let drawing = defs
                .drawings
                .get(k.drawing.value.as_str())
                .and_then(|(_, d)| d.clone().flatten());
            let (Some(taper), Some(drawing)) = (k.taper, drawing) else {
                ok = false;
                continue;
            };
            let pivot = named_pivots[i]
                .or(last_pivot)
                .or_else(|| named_pivots[i..].iter().flatten().next().copied())
                .unwrap_or_else(|| bbox_centre(&drawing));
            last_pivot = Some(pivot);
            let angle = k.rotate.map_or(0.0, |r| r.0);
            keys.push(Key {
                frame: k.frame as u32,
                drawing_name: k.drawing.value.clone(),
                pose: Pose { drawing, angle, pivot },
                taper,
                span: k.origin,
                placed: k.placed,
                bound: None,
            });
        }
        if !ok {
            return None;
        }
        let control = self.bind(cel, &timeline, rigs, &mut keys)?;
        let rigged = keys.iter().all(|k| k.bound.is_some());
        let mut intervals = Vec::new();
        let mut reported: Vec<(Span, Span)> = Vec::new();
        for pair in keys.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            match tween::correspond(&a.pose.drawing, &b.pose.drawing) {
                Ok((from, to)) => {
                    // Bound cels in-between in relative coordinates: the resampled points converted once.
                    let bound = match (&a.bound, &b.bound) {
                        (Some(ba), Some(bb)) => Some((
                            Bound {
                                reference: ba.reference.clone(),
                                rel: Arc::new(relative(&from, &ba.reference)),
                            },
                            Bound {
                                reference: bb.reference.clone(),
                                rel: Arc::new(relative(&to, &bb.reference)),
                            },
                        )),
                        _ => None,
                    };
                    intervals.push(Interval {
                        start: a.frame,
                        end: b.frame,
                        taper: a.taper,
                        from,
                        to,
                        angle: (a.pose.angle, b.pose.angle),
                        pivot: (a.pose.pivot, b.pose.pivot),
                        smooth: None,
                        bound,
                    })
                }
                Err(mismatch) => {
                    // A sequence played many times repeats the same pair: report it once.
                    if !reported.contains(&(a.span, b.span)) {
                        reported.push((a.span, b.span));
                        self.mismatch(a, b, defs, &mismatch);
                    }
                    ok = false;
                }
            }
        }
        if !ok {
            return None;
        }
        if rigged {
            if let Some(k) = keys
                .iter()
                .take(keys.len().saturating_sub(1))
                .find(|k| k.taper == Taper::Smooth)
            {
                self.diags.push(
                    Diagnostic::warning(k.placed, "`smooth` keys of a skeleton-bound cel in-between linearly")
                        .with_label("bound to a skeleton")
                        .with_hint("smooth the motion in the cel's control sequence: `key F pose smooth`"),
                );
            }
        } else {
            self.smooth_runs(&keys, &mut intervals);
        }
        Some(Cel {
            name: cel.name.value.clone(),
            level,
            span: cel.span,
            keys,
            intervals,
            control,
            rigged,
        })
    }

    /// Builds Akima curves for each run of `smooth` keys (see [`crate::taper::smooth_runs`]).
    fn smooth_runs(&mut self, keys: &[Key], intervals: &mut [Interval]) {
        let tapers: Vec<Taper> = intervals.iter().map(|iv| iv.taper).collect();
        for (i, j) in crate::taper::smooth_runs(&tapers) {
            let drawings: Vec<&Drawing> = keys[i..=j].iter().map(|k| &*k.pose.drawing).collect();
            let frames: Vec<f64> = keys[i..=j].iter().map(|k| f64::from(k.frame)).collect();
            if let Some(run) = tween::smooth_run(&drawings, &frames) {
                let run = Arc::new(run);
                for interval in &mut intervals[i..j] {
                    interval.smooth = Some(run.clone());
                }
            }
        }
    }

    /// Checks skeleton pieces: equal node counts (at least 2) in core and boundaries, no degenerate quad.
    fn pieces(&mut self, pieces: &[PieceAst], span: Span, what: &str) -> Option<Skeleton> {
        if pieces.is_empty() {
            self.error(span, format!("{what} has no core"))
                .label("no `core … plus … minus …`")
                .hint("write `core (x,y) (x,y)  plus (x,y) (x,y)  minus (x,y) (x,y)`, the boundary on the W = +1 side first");
            return None;
        }
        let mut ok = true;
        let mut out = Skeleton::default();
        for p in pieces {
            let (n, np, nm) = (p.core.len(), p.plus.len(), p.minus.len());
            if n < 2 {
                self.error(
                    p.span,
                    format!("a skeleton core needs at least 2 nodes, {what} has {n}"),
                )
                .label("one bone needs two nodes");
                ok = false;
                continue;
            }
            if np != n || nm != n {
                self.error(
                    p.span,
                    format!("{what}: the core has {n} nodes but `plus` has {np} and `minus` {nm}"),
                )
                .label("core and boundaries must have the same node count")
                .hint("boundary node i lies across the core from core node i, on each side");
                ok = false;
                continue;
            }
            let v = |pts: &[Spanned<DVec2>]| pts.iter().map(|p| p.value).collect::<Vec<_>>();
            out.pieces.push(Piece {
                core: v(&p.core),
                plus: v(&p.plus),
                minus: v(&p.minus),
            });
        }
        if !ok {
            return None;
        }
        Some(out)
    }

    /// Flattens a control sequence's keys and holds; returns them and where the timeline ends.
    fn control_timeline(
        &mut self,
        c: &ControlAst,
        skeletons: &HashMap<String, (Span, Option<Arc<Skeleton>>)>,
    ) -> Option<(Vec<ControlEvent>, u64)> {
        let mut out: Vec<ControlEvent> = Vec::new();
        let mut cursor = 0;
        let mut ok = true;
        for stmt in &c.stmts {
            match stmt {
                ControlStmt::Key { span, time, pose, laws } => {
                    let frame = match time.value {
                        Time::At(f) => f,
                        Time::After(d) => cursor + d,
                    };
                    if let Some(prev) = out.last() {
                        if frame <= prev.0 {
                            let (pf, ps) = (prev.0, prev.2);
                            self.error(
                                time.span,
                                format!(
                                    "this control frame at frame {frame} is not after the previous one at frame {pf}"
                                ),
                            )
                            .label("control frames must be in increasing frame order")
                            .related_to(ps, format!("the previous control frame is at frame {pf}"));
                            ok = false;
                        }
                    }
                    if !self.within_limit(frame, time.span) {
                        return None;
                    }
                    let law = self.single(laws, "the control frame's law").cloned();
                    let taper = self.taper(&law);
                    let skeleton = match pose {
                        PoseAst::Named(name) => match skeletons.get(&name.value) {
                            Some((_, resolved)) => resolved.clone(),
                            None => {
                                self.unknown(name, "skeleton", skeletons.keys().map(String::as_str));
                                None
                            }
                        },
                        PoseAst::Inline { span, pieces } => self
                            .pieces(pieces, *span, &format!("this pose of `{}`", c.name.value))
                            .map(Arc::new),
                    };
                    match skeleton {
                        Some(sk) => {
                            if let Some(first) = out.first() {
                                if first.1.shape() != sk.shape() {
                                    let (fs, shape) = (first.2, first.1.shape());
                                    self.error(
                                        *span,
                                        format!(
                                            "this pose has {} but the first pose of `{}` has {}",
                                            describe_shape(&sk.shape()),
                                            c.name.value,
                                            describe_shape(&shape)
                                        ),
                                    )
                                    .label("poses of a control sequence must match node for node")
                                    .related_to(fs, "the first pose");
                                    ok = false;
                                }
                            }
                            out.push((frame, sk, *span, taper));
                        }
                        None => ok = false,
                    }
                    cursor = frame;
                }
                ControlStmt::Hold { span, frames } => {
                    let Some(prev) = out.last().cloned() else {
                        self.error(*span, "`hold` needs a control frame before it")
                            .label("nothing to hold yet");
                        ok = false;
                        continue;
                    };
                    if frames.value == 0 {
                        self.error(frames.span, "a hold of 0 frames holds nothing")
                            .label("expected 1 or more");
                        ok = false;
                        continue;
                    }
                    let end = cursor + frames.value;
                    if !self.within_limit(end, *span) {
                        return None;
                    }
                    out.last_mut().expect("checked").3 = Some(Taper::Hold);
                    out.push((end, prev.1, *span, prev.3));
                    cursor = end;
                }
            }
        }
        if out.is_empty() && ok {
            self.error(
                c.name.span,
                format!("the control sequence `{}` has no control frames", c.name.value),
            )
            .label("no skeleton poses")
            .hint("give it poses: `key 0 rest_pose  key 24 end_pose`");
            ok = false;
        }
        ok.then_some((out, cursor))
    }

    fn control(
        &mut self,
        c: &ControlAst,
        events: Vec<ControlEvent>,
        frames: u32,
        frames_span: Option<Span>,
    ) -> Option<Control> {
        if let Some(e) = events.iter().find(|e| e.0 >= u64::from(frames)) {
            let (span, frame) = (e.2, e.0);
            self.past_end(span, "the control frame at frame", frame, frames, frames_span);
            return None;
        }
        let mut keys = Vec::new();
        for (frame, pose, _, taper) in events {
            keys.push(ControlKey {
                frame: frame as u32,
                pose,
                taper: taper?,
            });
        }
        let mut control = Control::new(c.name.value.clone(), keys);
        for extra in c.cameras.iter().skip(1) {
            let first = c.cameras[0].span;
            self.error(
                extra.span,
                format!("the control sequence `{}` can have only one `camera`", c.name.value),
            )
            .label("a second `camera`")
            .related_to(first, "the first `camera` is here");
        }
        if let Some(cam) = c.cameras.first() {
            let (events, _) = self.camera_timeline(cam)?;
            let camera = self.camera(events, frames, frames_span);
            let pivot = cam
                .about
                .as_ref()
                .map_or_else(|| control.keys[0].pose.pieces[0].core[0], |p| p.value);
            control.camera = Some(crate::skeleton::ControlCamera { camera, pivot });
        }
        Some(control)
    }

    fn unused_rigs(
        &mut self,
        skeletons: &[&SkeletonAst],
        controls: &[&ControlAst],
        cels: &[&CelAst],
        sequences: &[&SequenceAst],
    ) {
        let mut used_skeletons: Vec<&str> = Vec::new();
        let mut used_controls: Vec<&str> = Vec::new();
        for c in cels {
            used_skeletons.extend(c.skeletons.iter().map(|s| s.value.as_str()));
            used_controls.extend(c.controls.iter().map(|s| s.value.as_str()));
        }
        for stmts in cels.iter().map(|c| &c.stmts).chain(sequences.iter().map(|s| &s.stmts)) {
            for stmt in stmts {
                if let TimelineStmt::Key(k) = stmt {
                    used_skeletons.extend(k.skeletons.iter().map(|s| s.value.as_str()));
                }
            }
        }
        for c in controls {
            for stmt in &c.stmts {
                if let ControlStmt::Key {
                    pose: PoseAst::Named(n),
                    ..
                } = stmt
                {
                    used_skeletons.push(&n.value);
                }
            }
        }
        for k in skeletons {
            if !used_skeletons.contains(&k.name.value.as_str()) {
                self.diags.push(
                    Diagnostic::warning(k.name.span, format!("the skeleton `{}` is never used", k.name.value))
                        .with_label("no cel, key or control frame names it"),
                );
            }
        }
        for c in controls {
            if !used_controls.contains(&c.name.value.as_str()) {
                self.diags.push(
                    Diagnostic::warning(
                        c.name.span,
                        format!("the control sequence `{}` drives no cel", c.name.value),
                    )
                    .with_label("no cel names it with `control`"),
                );
            }
        }
    }

    /// Binds a cel's keys to their reference skeletons: every key drawing (and every resampled pair)
    /// converted to relative coordinates once. `None` when there are errors (reported).
    fn bind(
        &mut self,
        cel: &CelAst,
        timeline: &Expanded,
        rigs: &Rigs,
        keys: &mut [Key],
    ) -> Option<Option<Arc<Control>>> {
        let cel_skeleton = self.single(&cel.skeletons, "the cel's `skeleton`").cloned();
        let control_name = self.single(&cel.controls, "the cel's `control`").cloned();
        let keyed = timeline.keys.iter().any(|k| k.skeleton.is_some());
        if cel_skeleton.is_none() && control_name.is_none() && !keyed {
            return Some(None);
        }
        let mut ok = true;
        // Errors about a key's `skeleton` are reported once per statement, however often it is played.
        let mut reported: Vec<Span> = Vec::new();
        let reference = match &cel_skeleton {
            Some(n) => {
                let r = self.skeleton_named(n, rigs, &mut reported);
                ok &= r.is_some();
                r
            }
            None => None,
        };
        let control = match &control_name {
            Some(n) => match rigs.controls.get(&n.value) {
                Some(c) => {
                    ok &= c.is_some();
                    c.clone()
                }
                None => {
                    self.unknown(n, "control sequence", rigs.controls.keys().map(String::as_str));
                    ok = false;
                    None
                }
            },
            None => None,
        };
        if !ok {
            return None;
        }
        // What every skeleton of the cel must match: the control sequence's poses, else the cel's
        // skeleton, else the first key's own. Described for messages as (what, where).
        let mut standard: Option<(Vec<usize>, String, Span)> = match (&control, &control_name, &cel_skeleton) {
            (Some(c), Some(cn), _) => Some((
                c.keys[0].pose.shape(),
                format!("the control sequence `{}` poses", cn.value),
                cn.span,
            )),
            (_, _, Some(sn)) => reference
                .as_ref()
                .map(|r| (r.shape(), format!("the cel's skeleton `{}` has", sn.value), sn.span)),
            _ => None,
        };
        if let (Some(r), Some((shape, what, span)), Some(sn)) = (&reference, &standard, &cel_skeleton) {
            if r.shape() != *shape {
                self.error(
                    sn.span,
                    format!(
                        "the skeleton `{}` has {} but {what} {}",
                        sn.value,
                        describe_shape(&r.shape()),
                        describe_shape(shape)
                    ),
                )
                .label("not compatible with the cel's control sequence")
                .related_to(*span, "the control sequence");
                return None;
            }
        }
        // Without `skeleton`, the reference is the control sequence's first pose.
        let reference = reference.or_else(|| control.as_ref().map(|c| c.keys[0].pose.clone()));
        if let Some(r) = &reference {
            let span = cel_skeleton
                .as_ref()
                .or(control_name.as_ref())
                .map_or(cel.name.span, |n| n.span);
            ok &= self.convertible(r, span);
        }
        let mut any_inside = false;
        for (key, event) in keys.iter_mut().zip(&timeline.keys) {
            let own = match &event.skeleton {
                Some(n) => {
                    let Some(s) = self.skeleton_named(n, rigs, &mut reported) else {
                        ok = false;
                        continue;
                    };
                    match &standard {
                        Some((shape, what, span)) if s.shape() != *shape => {
                            if !reported.contains(&n.span) {
                                reported.push(n.span);
                                self.error(
                                    n.span,
                                    format!(
                                        "the skeleton `{}` has {} but {what} {}",
                                        n.value,
                                        describe_shape(&s.shape()),
                                        describe_shape(shape)
                                    ),
                                )
                                .label("the skeletons of a cel must match node for node")
                                .related_to(*span, "the skeleton it must match");
                            }
                            ok = false;
                            continue;
                        }
                        Some(_) => {}
                        None => {
                            standard = Some((s.shape(), format!("the first key's skeleton `{}` has", n.value), n.span))
                        }
                    }
                    if !reported.contains(&n.span) && !self.convertible(&s, n.span) {
                        reported.push(n.span);
                        ok = false;
                        continue;
                    }
                    Some(s)
                }
                None => reference.clone(),
            };
            let Some(own) = own else {
                if !reported.contains(&event.placed) {
                    reported.push(event.placed);
                    let first = timeline.keys.iter().find_map(|k| k.skeleton.as_ref().map(|s| s.span));
                    let d = self
                        .error(event.placed, "this key has no reference skeleton")
                        .label("other keys of the cel are bound to skeletons")
                        .hint("give the cel one: `cel name skeleton rest_pose { ... }`, or the key: `key F drawing skeleton rest_pose`");
                    if let Some(f) = first {
                        d.related.push((f, "this key is bound".into()));
                    }
                }
                ok = false;
                continue;
            };
            // Rubber-sheet mapping moves points, so long straight segments are split first: then lines
            // bend with the skeleton instead of cutting across its bends. Once per key, here.
            // At most an eighth of the shortest bone, at least a pixel, and never more than a million points
            // per drawing (a longer drawing gets proportionally longer pieces).
            let length = tween::total_length(&key.pose.drawing);
            let step = (own.shortest_bone() / 8.0)
                .max(1.0)
                .max(length / MAX_BOUND_POINTS as f64);
            key.pose.drawing = Arc::new(tween::densify(&key.pose.drawing, step));
            let rel = relative(&key.pose.drawing, &own);
            any_inside |= rel.iter().any(|r| matches!(r, Rel::Inside { .. }));
            key.bound = Some(Bound {
                reference: own,
                rel: Arc::new(rel),
            });
        }
        if !ok {
            return None;
        }
        if !any_inside {
            self.diags.push(
                Diagnostic::warning(
                    cel.name.span,
                    format!("no point of `{}` lies inside its skeleton", cel.name.value),
                )
                .with_label("skeleton control moves nothing here")
                .with_hint("points outside every quad of the reference skeleton stay where they are"),
            );
        }
        Some(control)
    }

    /// A skeleton by name; an unknown name is reported once per place.
    fn skeleton_named(
        &mut self,
        name: &Spanned<String>,
        rigs: &Rigs,
        reported: &mut Vec<Span>,
    ) -> Option<Arc<Skeleton>> {
        match rigs.skeletons.get(&name.value) {
            Some((_, s)) => s.clone(),
            None => {
                if !reported.contains(&name.span) {
                    reported.push(name.span);
                    self.unknown(name, "skeleton", rigs.skeletons.keys().map(String::as_str));
                }
                None
            }
        }
    }

    /// Whether drawings can be converted to relative coordinates on this reference skeleton: no quad
    /// may be flat (collinear corners) or twisted (a boundary edge crossing its bone). Poses need not be
    /// convertible — a boundary squashed onto its bone at a control frame is fine.
    fn convertible(&mut self, sk: &Skeleton, used_at: Span) -> bool {
        let Some(&(piece, i, plus, twisted)) = sk.bad_quads().first() else {
            return true;
        };
        let side = if plus { "plus" } else { "minus" };
        let (what, why) = if twisted {
            (
                "twisted",
                "its boundary edge crosses its bone, so the quad folds over itself",
            )
        } else {
            (
                "degenerate",
                "its four corners are collinear, so points inside it have no coordinates",
            )
        };
        let piece = if sk.pieces.len() > 1 {
            format!(" of piece {}", piece + 1)
        } else {
            String::new()
        };
        self.error(used_at, format!(
            "this reference skeleton has a {what} quad between nodes {i} and {}{piece} on the `{side}` side",
            i + 1
        ))
        .label(why)
        .hint("each boundary node must lie off the core line, on its own side; drawings are converted on the reference skeleton");
        false
    }

    fn mismatch(&mut self, a: &Key, b: &Key, defs: &Defs, m: &tween::Mismatch) {
        let def_span = |name: &str| defs.drawings.get(name).map(|(d, _)| d.name.span);
        let (na, nb) = (&a.drawing_name, &b.drawing_name);
        let message = match m {
            tween::Mismatch::Strokes(x, y) => {
                format!("the key drawings `{na}` and `{nb}` have different stroke counts ({x} and {y})")
            }
            tween::Mismatch::Fills(x, y) => {
                format!("the key drawings `{na}` and `{nb}` have different fill counts ({x} and {y})")
            }
            tween::Mismatch::Closed(k) => format!(
                "stroke {} is {} in `{na}` but {} in `{nb}`",
                k + 1,
                if a.pose.drawing.strokes[*k].closed {
                    "closed"
                } else {
                    "open"
                },
                if b.pose.drawing.strokes[*k].closed {
                    "closed"
                } else {
                    "open"
                },
            ),
        };
        let d = self
            .error(b.span, message)
            .label(format!("in-betweening from `{na}` to `{nb}` here"))
            .related_to(a.span, format!("the previous key shows `{na}`"));
        if b.placed != b.span {
            d.related.push((b.placed, "played here".into()));
        }
        if let Some(s) = def_span(na) {
            d.related.push((s, format!("`{na}` is drawn here")));
        }
        if let Some(s) = def_span(nb) {
            if na != nb {
                d.related.push((s, format!("`{nb}` is drawn here")));
            }
        }
        d.hints.push(
            "stroke k of one key drawing is in-betweened with stroke k of the next: draw both with the same strokes and fills, in the same order"
                .into(),
        );
    }

    /// Flattens the camera's keys and holds; returns the keys and where the timeline ends.
    fn camera_timeline(&mut self, cam: &CameraAst) -> Option<(Vec<CameraEvent>, u64)> {
        let mut keys: Vec<CameraEvent> = Vec::new();
        let mut cursor = 0;
        let mut ok = true;
        let mut current = CameraKey {
            frame: 0,
            pan: 0.0,
            tilt: 0.0,
            zoom: 1.0,
            rotate: 0.0,
            taper: Taper::Linear,
        };
        for stmt in &cam.stmts {
            match stmt {
                CameraStmt::Key(k) => {
                    let frame = match k.time.value {
                        Time::At(f) => f,
                        Time::After(d) => cursor + d,
                    };
                    if let Some(prev) = keys.last() {
                        if frame <= prev.0 {
                            let (pf, ps) = (prev.0, prev.2);
                            self.error(
                                k.time.span,
                                format!("this camera key at frame {frame} is not after the previous key at frame {pf}"),
                            )
                            .label("keys must be in increasing frame order")
                            .related_to(ps, format!("the previous key is at frame {pf}"));
                            ok = false;
                        }
                    }
                    if let Some(v) = self.single(&k.pans, "the key's `pan`") {
                        current.pan = v.value;
                    }
                    if let Some(v) = self.single(&k.tilts, "the key's `tilt`") {
                        current.tilt = v.value;
                    }
                    if let Some(v) = self.single(&k.zooms, "the key's `zoom`").cloned() {
                        if !(MIN_ZOOM..=MAX_ZOOM).contains(&v.value) {
                            self.error(v.span, format!("a zoom of {} is out of range", v.value))
                                .label(format!(
                                    "expected a magnification from {MIN_ZOOM} to {MAX_ZOOM} (1 is no zoom)"
                                ));
                            ok = false;
                        }
                        current.zoom = v.value;
                    }
                    if let Some(v) = self.single(&k.rotates, "the key's `rotate`") {
                        current.rotate = v.value;
                    }
                    let law = self.single(&k.laws, "the key's law").cloned();
                    keys.push((frame, current, k.span, law));
                    cursor = frame;
                }
                CameraStmt::Hold { span, frames } => {
                    let Some(prev) = keys.last().cloned() else {
                        self.error(*span, "`hold` needs a key before it")
                            .label("nothing to hold yet");
                        ok = false;
                        continue;
                    };
                    if frames.value == 0 {
                        self.error(frames.span, "a hold of 0 frames holds nothing")
                            .label("expected 1 or more");
                        ok = false;
                        continue;
                    }
                    let end = cursor + frames.value;
                    let held_law = prev.3.clone();
                    keys.last_mut().expect("checked").3 = Some(Spanned {
                        value: LawAst::Hold,
                        span: *span,
                    });
                    keys.push((end, prev.1, *span, held_law));
                    cursor = end;
                }
            }
        }
        ok.then_some((keys, cursor))
    }

    fn camera(&mut self, keys: Vec<CameraEvent>, frames: u32, frames_span: Option<Span>) -> Camera {
        let mut out = Vec::new();
        for (frame, mut key, span, law) in keys {
            if frame >= u64::from(frames) {
                self.past_end(span, "the camera key at frame", frame, frames, frames_span);
                continue;
            }
            let Some(taper) = self.taper(&law) else { continue };
            key.frame = frame as u32;
            key.taper = taper;
            out.push(key);
        }
        let tapers: Vec<Taper> = out.iter().skip(1).zip(&out).map(|(_, a)| a.taper).collect();
        let mut smooth: Vec<Option<Arc<[Akima; 4]>>> = vec![None; tapers.len()];
        for (i, j) in crate::taper::smooth_runs(&tapers) {
            let run = &out[i..=j];
            let x: Vec<f64> = run.iter().map(|k| f64::from(k.frame)).collect();
            let channel = |f: fn(&CameraKey) -> f64| Akima::new(&x, &run.iter().map(f).collect::<Vec<_>>());
            let curves = Arc::new([
                channel(|k| k.pan),
                channel(|k| k.tilt),
                channel(|k| k.zoom.ln()),
                channel(|k| k.rotate),
            ]);
            for slot in &mut smooth[i..j] {
                *slot = Some(curves.clone());
            }
        }
        Camera { keys: out, smooth }
    }
}

/// Relative coordinates of every point of a drawing (in [`tween::flatten`] order) on a skeleton.
pub fn relative(d: &Drawing, skeleton: &Skeleton) -> Vec<Rel> {
    d.strokes
        .iter()
        .flat_map(|s| &s.points)
        .chain(d.fills.iter().flat_map(|f| &f.points))
        .map(|p| skeleton.to_relative(*p))
        .collect()
}

/// "3 pieces of 4, 2 and 2 nodes", for shape mismatches.
fn describe_shape(shape: &[usize]) -> String {
    match shape {
        [n] => format!("{n} nodes"),
        _ => format!(
            "{} pieces of {} nodes",
            shape.len(),
            shape.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// The centre of a drawing's bounding box (the default rotation pivot); the origin for an empty drawing.
pub fn bbox_centre(d: &Drawing) -> DVec2 {
    let mut lo = DVec2::splat(f64::INFINITY);
    let mut hi = DVec2::splat(f64::NEG_INFINITY);
    for p in d
        .strokes
        .iter()
        .flat_map(|s| &s.points)
        .chain(d.fills.iter().flat_map(|f| &f.points))
    {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    if lo.x.is_finite() { (lo + hi) * 0.5 } else { DVec2::ZERO }
}

/// A camera key after expanding holds: frame, settings, where it was written, its law.
type CameraEvent = (u64, CameraKey, Span, Option<Spanned<LawAst>>);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_colours() {
        assert_eq!(Rgba::parse_hex("#fff"), Some(Rgba::WHITE));
        assert_eq!(Rgba::parse_hex("#000000"), Some(Rgba::BLACK));
        let c = Rgba::parse_hex("#ff000080").unwrap();
        assert!((c.a - 128.0 / 255.0).abs() < 1e-6 && c.r == 1.0);
        assert_eq!(Rgba::parse_hex("#12345"), None);
        assert_eq!(Rgba::parse_hex("#ggg"), None);
    }
}
