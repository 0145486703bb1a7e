//! AST → the resolved scene ([`Sheet`]): every name resolved, every user error found here.
//!
//! `resolve` returns a sheet only when there are no errors (warnings allowed), with every diagnostic in
//! reading order; the sheet's guarantees are listed in [`crate::model`]. Resolution keeps going after an
//! error, so one run reports every independent error. Phases, one file each: `names` (definitions,
//! unknown and unused names), `film` (the header and shared checks), `drawing`, `timeline` (the one
//! expander of keys, holds and plays), `cel` (cels and sequences), `rig` (skeletons, control sequences,
//! binding) and `camera`.

mod camera;
mod cel;
mod drawing;
mod film;
mod names;
mod rig;
mod timeline;

use crate::diag::{Diagnostic, Span};
use crate::model::{Camera, Control, Film, MAX_FRAMES, Sheet, Skeleton};
use crate::syntax::{CameraAst, CelAst, ControlAst, DrawingAst, FilmStmt, Item, SceneAst, SequenceAst, SkeletonAst};
use camera::CameraKeys;
use cel::CelKeys;
use names::Defs;
use rig::{ControlKeys, Rigs};
use std::collections::HashMap;
use std::sync::Arc;
use timeline::Expanded;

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

impl Resolver {
    fn error(&mut self, span: Span, message: impl Into<String>) -> &mut Diagnostic {
        self.diags.push(Diagnostic::error(span, message));
        self.diags.last_mut().expect("just pushed")
    }
    /// The phase order: definitions, drawings, the film header, skeletons and control sequences, every
    /// timeline (the film's length may come from them), then cels, the camera and what is unused.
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
            let mut kind = ControlKeys {
                name: &c.name.value,
                skeletons: &skeletons,
                first: None,
            };
            let events = self.expand(&mut kind, &c.stmts).and_then(|e| {
                if e.keys.is_empty() {
                    self.error(
                        c.name.span,
                        format!("the control sequence `{}` has no control frames", c.name.value),
                    )
                    .label("no skeleton poses")
                    .hint("give it poses: `key 0 rest_pose  key 24 end_pose`");
                    return None;
                }
                Some(e)
            });
            for extra in c.cameras.iter().skip(1) {
                let first = c.cameras[0].span;
                self.error(
                    extra.span,
                    format!("the control sequence `{}` can have only one `camera`", c.name.value),
                )
                .label("a second `camera`")
                .related_to(first, "the first `camera` is here");
            }
            // A control sequence's camera keys count towards the film's length too.
            let camera = c
                .cameras
                .first()
                .map(|cam| self.expand(&mut CameraKeys::default(), &cam.stmts));
            control_events.push(Some((events, camera)));
        }

        // Timelines first: the film's length may come from them.
        let mut cel_keys = CelKeys {
            defs: &defs,
            cache: HashMap::new(),
            stack: Vec::new(),
        };
        let mut cel_timelines = Vec::new();
        for cel in &cels {
            cel_timelines.push(self.expand(&mut cel_keys, &cel.stmts));
        }
        for s in &sequence_asts {
            if !cel_keys.cache.contains_key(&s.name.value) {
                let _ = cel_keys.sequence(self, &s.name.value);
            }
        }
        let camera_keys = cameras
            .first()
            .map(|c| self.expand(&mut CameraKeys::default(), &c.stmts));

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
            .map(Expanded::extent)
            .chain(camera_keys.iter().flatten().map(Expanded::extent))
            .chain(control_events.iter().flatten().flat_map(|(events, camera)| {
                let camera = camera.as_ref().and_then(Option::as_ref).map(Expanded::extent);
                events.as_ref().map(Expanded::extent).into_iter().chain(camera)
            }))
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

        let film_frames = (film.frames, frames_span);
        let mut controls: HashMap<String, Option<Arc<Control>>> = HashMap::new();
        for (c, events) in control_asts.iter().zip(control_events) {
            let Some((events, camera)) = events else { continue };
            let control = match (events, camera) {
                (Some(events), None) => self.control(c, events, None, film_frames),
                (Some(events), Some(Some(camera))) => self.control(c, events, Some(camera), film_frames),
                _ => None,
            };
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
            if let Some(c) = self.cel(cel, level, timeline, &defs, &rigs, film_frames) {
                resolved_cels.push(c);
            }
        }
        resolved_cels.sort_by_key(|c| c.level);

        let camera = match (cameras.first(), camera_keys.flatten()) {
            (Some(_), Some(keys)) => self.camera(keys, film.frames, frames_span),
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
}
