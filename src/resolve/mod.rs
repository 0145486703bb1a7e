//! AST → the resolved scene ([`Sheet`]): every name resolved, every user error found here.
//!
//! `resolve` returns a sheet only when there are no errors (warnings allowed), with every diagnostic in
//! reading order; the sheet's guarantees are listed in [`crate::model`]. Resolution keeps going after an
//! error, so one run reports every independent error. This file is the phase order; each phase has a
//! file of its own, and a file uses only the files before it in this list: `names` (definitions,
//! unknown and unused names), `film` (the header and shared checks), `timeline` (the one expander of
//! keys, holds and plays), `files` (the [`files::Loader`] seam and the scene's other files),
//! `settings` (the project's settings file, `inbetween.project`), `include`, `svg` (an SVG file
//! parsed once), `artwork`, `drawing`, `camera`, `sequence` (cel and sequence timelines), `skeleton`,
//! `motion`, `control` (control sequences), `shared` (what cels share, computed once), `bind` (cels
//! bound to skeletons) and `cel`.

mod artwork;
mod bind;
mod camera;
mod cel;
mod control;
mod drawing;
pub mod files;
mod film;
mod include;
mod lipsync;
mod motion;
mod names;
mod overlap;
mod sequence;
pub mod settings;
mod shared;
mod skeleton;
mod sound;
mod svg;
mod timeline;

use crate::diag::{Diagnostic, Span};
use crate::model::{Camera, Control, Film, LipSync, Sheet};
use crate::syntax::{
    CameraAst, CelAst, ControlAst, DrawingAst, FilmAst, Item, MotionAst, SceneAst, SequenceAst, SkeletonAst, SoundAst,
};
use bind::Rigs;
use camera::CameraKeys;
use names::Defs;
use sequence::CelKeys;
use std::collections::{HashMap, HashSet};
use std::sync::Arc;
use timeline::Expanded;

pub use artwork::ArtworkDrawing;

/// What resolving produced: the sheet (when there are no errors), every diagnostic, warnings
/// included, and the drawings taken from SVG files (for the language server, also with errors).
pub struct Resolved {
    pub sheet: Option<Sheet>,
    pub diagnostics: Vec<Diagnostic>,
    pub artwork: Vec<ArtworkDrawing>,
}

/// Resolves and validates a parsed scene that reads no other file, collecting every error.
pub fn resolve(ast: &SceneAst) -> Resolved {
    finish(Resolver::default(), ast)
}

/// Resolves a parsed scene that may read other files through `project`: each `include` is replaced by
/// the included file's items (its text added to `sources`, so diagnostics name it), then the SVG
/// artwork is imported, then names are resolved. Include errors stop there (the names an unreadable
/// file would define would only be reported as unknown); an SVG that cannot be imported leaves its
/// drawings undefined without further errors.
pub fn resolve_project(project: &mut files::Project, sources: &mut crate::diag::Sources, ast: SceneAst) -> Resolved {
    resolve_file(project, sources, ast, false)
}

/// [`resolve_project`] for a file that is a scene, or (`fragment`) one without a `film` header that
/// scenes `include`: checked on its own — its items, the names it uses defined in it — with no
/// header asked for and no warning for what it defines and does not use (the scenes including it
/// may); it has no sheet.
pub fn resolve_file(
    project: &mut files::Project,
    sources: &mut crate::diag::Sources,
    ast: SceneAst,
    fragment: bool,
) -> Resolved {
    let (ast, mut diags) = include::expand(project, sources, ast);
    // The rest of the scene is resolved whatever failed: only what a missing file would have defined
    // goes unreported (an unknown name, a missing header, what only it would have used).
    let included_all = !diags.iter().any(Diagnostic::is_error);
    let (ast, synced, lipsync_diags) = lipsync::expand(project, sources, ast);
    diags.extend(lipsync_diags);
    let (sound_files, sound_diags) = sound::open_all(project, &ast);
    diags.extend(sound_diags);
    let art = artwork::import_all(project, ast);
    diags.extend(art.diags);
    let r = Resolver {
        diags,
        imports: art.imports,
        renamed: art.renamed.into_iter().collect(),
        fragment,
        lost: Lost {
            names: !included_all,
            drawings: art.lost,
        },
        sound_files,
        lipsync: synced.cels,
        lipsync_failed: synced.failed,
        ..Resolver::default()
    };
    let mut resolved = finish(r, &art.ast);
    resolved.artwork = art.drawings;
    resolved
}

/// What files that could not be read (reported) would have defined: a name unknown for that reason is
/// not reported again, so one missing file is one error, not one more per use of what it held.
#[derive(Default, Clone, Copy)]
struct Lost {
    /// An `include` failed: any name, the `film` header, and the uses of what the scene defines.
    names: bool,
    /// A `drawings from` failed: any drawing's name.
    drawings: bool,
}

impl Lost {
    /// Whether an unknown name of the kind `what` (`drawing`, `skeleton`, …) may be a lost one.
    fn hides(self, what: &str) -> bool {
        self.names || (self.drawings && what == "drawing")
    }
}

fn finish(mut r: Resolver, ast: &SceneAst) -> Resolved {
    let sheet = r.scene(ast);
    // In reading order, whatever order the checks ran in.
    r.diags.sort_by_key(|d| (d.span.file.0, d.span.start));
    let has_errors = r.diags.iter().any(Diagnostic::is_error);
    Resolved {
        sheet: if has_errors { None } else { sheet },
        diagnostics: r.diags,
        artwork: Vec::new(),
    }
}

#[derive(Default)]
struct Resolver {
    diags: Vec<Diagnostic>,
    /// Control frames already warned about as mirroring their drawings: once, however many cels the
    /// control sequence drives.
    mirrored: HashSet<Span>,
    /// Drawings imported from SVG, by the span of their `drawing` item (`None`: the import failed and
    /// was reported).
    imports: HashMap<artwork::ImportKey, Option<artwork::Imported>>,
    /// Points in the drawings resolved so far, against [`crate::model::MAX_SCENE_POINTS`].
    drawing_points: usize,
    /// Keys in the timelines expanded so far, against [`crate::model::MAX_KEYS`].
    keys_made: usize,
    /// Whether the key limit was reported (once).
    keys_exceeded: bool,
    /// Whether this is a fragment (no `film` header asked for, nothing unused reported).
    fragment: bool,
    /// What files that could not be read would have defined.
    lost: Lost,
    /// The id of each layer that `drawings from` named by its label → that name (a hint at a use of
    /// the id).
    renamed: HashMap<String, String>,
    /// The file of each `sound`, opened (by the statement's span), until it is mixed.
    sound_files: HashMap<Span, sound::Opened>,
    /// The phonemes of each lip-synced cel, read before names were resolved.
    lipsync: Vec<LipSync>,
    /// Cels whose `lipsync` failed (reported), by span.
    lipsync_failed: HashSet<Span>,
    /// Work shared between cels: each key drawing bound to a reference skeleton, and each corresponded
    /// pair of drawings, computed once however many cels use it (forty cels of one character bound to
    /// one skeleton hold one copy of its densified drawings and relative coordinates).
    shared: shared::Shared,
}

impl Resolver {
    fn error(&mut self, span: Span, message: impl Into<String>) -> &mut Diagnostic {
        self.diags.push(Diagnostic::error(span, message));
        self.diags.last_mut().expect("just pushed")
    }

    /// The phase order: definitions, drawings, the film header, skeletons and control sequences, every
    /// timeline (the film's length may come from them), then cels, the camera and what is unused.
    fn scene(&mut self, ast: &SceneAst) -> Option<Sheet> {
        let items = Items::of(ast);
        let film_ast = self.film_item(&items);
        let mut defs = self.definitions(&items.drawings, &items.sequences);
        self.drawings(&mut defs);
        let film = film_ast.and_then(|f| self.film_header(f));
        let skeletons = self.skeletons(&items.skeletons);
        let motions = self.motions(&items.motions);
        let control_events = self.control_timelines(&items.controls, &skeletons, &motions);

        // Timelines first: the film's length may come from them.
        let mut cel_keys = CelKeys {
            defs: &defs,
            cache: HashMap::new(),
            stack: Vec::new(),
        };
        let mut cel_timelines = Vec::new();
        for cel in &items.cels {
            cel_timelines.push(self.expand(&mut cel_keys, &cel.stmts));
        }
        for s in &items.sequences {
            if !cel_keys.cache.contains_key(&s.name.value) {
                let _ = cel_keys.sequence(self, &s.name.value);
            }
        }
        let camera_keys = items
            .cameras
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
            audio: crate::model::sound::DEFAULT_AUDIO_RATE,
        });
        let extents = cel_timelines
            .iter()
            .flatten()
            .map(Expanded::extent)
            .chain(camera_keys.iter().flatten().map(Expanded::extent))
            .chain(control_events.iter().flatten().flat_map(|(events, camera)| {
                let camera = camera.as_ref().and_then(Option::as_ref).map(Expanded::extent);
                events.as_ref().map(Expanded::extent).into_iter().chain(camera)
            }));
        let frames_span = self.film_length(film_ast, &mut film, extents);
        let sound = if header_ok {
            self.soundtrack(&items.sounds, &film, frames_span)
        } else {
            None
        };

        let film_frames = (film.frames, frames_span);
        let mut controls: HashMap<String, Option<Arc<Control>>> = HashMap::new();
        for (c, events) in items.controls.iter().zip(control_events) {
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

        let cels = self.cels(&items.cels, cel_timelines, &defs, &rigs, film_frames);
        let mut rig_controls: Vec<Arc<Control>> = controls.values().flatten().cloned().collect();
        rig_controls.sort_by(|a, b| a.name.cmp(&b.name));
        let mut rig_skeletons: Vec<(String, Arc<crate::model::Skeleton>)> = skeletons
            .iter()
            .filter_map(|(n, (_, s))| Some((n.clone(), s.clone()?)))
            .collect();
        rig_skeletons.sort_by(|a, b| a.0.cmp(&b.0));
        let camera = match (items.cameras.first(), camera_keys.flatten()) {
            (Some(_), Some(keys)) => self.camera(keys, film.frames, frames_span),
            _ => Camera::default(),
        };

        if !self.fragment && !self.lost.names {
            self.unused(&items.drawings, &items.sequences, &items.cels, &defs);
            self.unused_rigs(&items.skeletons, &items.controls, &items.cels, &items.sequences);
            self.unused_motions(&items.motions, &items.controls);
        }
        if !header_ok {
            return None;
        }
        let mut lipsync = std::mem::take(&mut self.lipsync);
        lipsync.retain(|l| cels.iter().any(|c| c.name == l.cel));
        Some(Sheet {
            film,
            cels,
            camera,
            controls: rig_controls,
            skeletons: rig_skeletons,
            sound: sound.map(Arc::new),
            lipsync,
        })
    }

    /// The scene's one `film` header (reported when missing or repeated); a second `camera` reported.
    fn film_item<'a>(&mut self, items: &Items<'a>) -> Option<&'a FilmAst> {
        let (films, cameras) = (&items.films, &items.cameras);
        let film_ast = match films.as_slice() {
            [] if self.fragment || self.lost.names => None,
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
        film_ast
    }

    /// Every cel resolved, bottom to top; duplicate names and shared levels reported.
    fn cels(
        &mut self,
        cels: &[&CelAst],
        timelines: Vec<Option<Expanded<sequence::CelKey>>>,
        defs: &Defs,
        rigs: &Rigs,
        film_frames: (u32, Option<Span>),
    ) -> Vec<crate::model::Cel> {
        let mut resolved_cels = Vec::new();
        let mut levels: HashMap<u32, Span> = HashMap::new();
        let mut first_of_name: HashMap<&str, Span> = HashMap::new();
        for (index, (cel, timeline)) in cels.iter().zip(timelines).enumerate() {
            let first = *first_of_name.entry(cel.name.value.as_str()).or_insert(cel.name.span);
            if first != cel.name.span {
                self.defined_twice("cel", &cel.name, first);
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
            if let Some(c) = self.cel(cel, level, timeline, defs, rigs, film_frames) {
                resolved_cels.push(c);
            }
        }
        resolved_cels.sort_by_key(|c| c.level);
        resolved_cels
    }
}

/// The scene's items by kind, in source order.
struct Items<'a> {
    films: Vec<&'a FilmAst>,
    cameras: Vec<&'a CameraAst>,
    cels: Vec<&'a CelAst>,
    drawings: Vec<&'a DrawingAst>,
    sequences: Vec<&'a SequenceAst>,
    skeletons: Vec<&'a SkeletonAst>,
    controls: Vec<&'a ControlAst>,
    motions: Vec<&'a MotionAst>,
    sounds: Vec<&'a SoundAst>,
}

impl<'a> Items<'a> {
    fn of(ast: &'a SceneAst) -> Items<'a> {
        let mut items = Items {
            films: Vec::new(),
            cameras: Vec::new(),
            cels: Vec::new(),
            drawings: Vec::new(),
            sequences: Vec::new(),
            skeletons: Vec::new(),
            controls: Vec::new(),
            motions: Vec::new(),
            sounds: Vec::new(),
        };
        for item in &ast.items {
            match item {
                Item::Film(f) => items.films.push(f),
                Item::Drawing(d) => items.drawings.push(d),
                Item::Sequence(s) => items.sequences.push(s),
                Item::Cel(c) => items.cels.push(c),
                Item::Camera(c) => items.cameras.push(c),
                Item::Skeleton(k) => items.skeletons.push(k),
                Item::Control(c) => items.controls.push(c),
                Item::Motion(m) => items.motions.push(m),
                Item::Sound(s) => items.sounds.push(s),
                // Replaced before resolving (`include`, `artwork`).
                Item::Include(_) | Item::Drawings(_) => {}
            }
        }
        items
    }
}
