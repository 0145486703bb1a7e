//! Hover text: what a defined name is (a drawing's strokes and fills, a skeleton's bones, a cel's level
//! and key frames, …) and what a law computes (its formula, from `model::Taper::hover`).

use super::{Name, NameKind};
use crate::diag::plural;
use crate::model::{Cel, Control, Drawing, Sheet};
use crate::resolve::ArtworkDrawing;
use crate::syntax::{
    CelAst, ControlAst, ControlStmt, DrawingAst, DrawingStmt, Item, LawAst, MotionAst, PieceAst, SceneAst, SequenceAst,
    SkeletonAst, Time, TimelineStmt,
};
use std::collections::HashMap;

/// A scene indexed by name once, so that the hover text of every definition is found in constant time
/// (a search of the scene per definition made indexing quadratic in the scene's size). The first
/// definition of a name is the one described, as before.
pub(super) struct Scene<'a> {
    drawings: HashMap<&'a str, &'a DrawingAst>,
    skeletons: HashMap<&'a str, &'a SkeletonAst>,
    controls: HashMap<&'a str, &'a ControlAst>,
    sequences: HashMap<&'a str, &'a SequenceAst>,
    /// Each cel with its position among the cels.
    cels: HashMap<&'a str, (&'a CelAst, usize)>,
    motions: HashMap<&'a str, &'a MotionAst>,
    /// Control sequence → the cels it drives, in source order.
    drives: HashMap<&'a str, Vec<&'a CelAst>>,
    /// Motion → the control sequences applying it and their skeletons, in source order.
    applied: HashMap<&'a str, Vec<(&'a str, &'a str)>>,
    /// The resolved cels and control sequences, by name (the first of a name), when the scene checks.
    sheet_cels: HashMap<&'a str, &'a Cel>,
    sheet_controls: HashMap<&'a str, &'a Control>,
    /// Each drawing a resolved cel keys, by name: what an SVG drawing holds is known only from here.
    sheet_drawings: HashMap<&'a str, &'a Drawing>,
}

impl<'a> Scene<'a> {
    pub(super) fn new(ast: &'a SceneAst, sheet: Option<&'a Sheet>) -> Self {
        let mut scene = Scene {
            drawings: HashMap::new(),
            skeletons: HashMap::new(),
            controls: HashMap::new(),
            sequences: HashMap::new(),
            cels: HashMap::new(),
            motions: HashMap::new(),
            drives: HashMap::new(),
            applied: HashMap::new(),
            sheet_cels: HashMap::new(),
            sheet_controls: HashMap::new(),
            sheet_drawings: HashMap::new(),
        };
        let mut position = 0;
        for item in &ast.items {
            match item {
                Item::Drawing(d) => {
                    scene.drawings.entry(&d.name.value).or_insert(d);
                }
                Item::Skeleton(s) => {
                    scene.skeletons.entry(&s.name.value).or_insert(s);
                }
                Item::Control(c) => {
                    scene.controls.entry(&c.name.value).or_insert(c);
                    if let Some(u) = &c.motion {
                        let applied = scene.applied.entry(&u.motion.value).or_default();
                        applied.push((&c.name.value, &u.skeleton.value));
                    }
                }
                Item::Sequence(s) => {
                    scene.sequences.entry(&s.name.value).or_insert(s);
                }
                Item::Cel(c) => {
                    scene.cels.entry(&c.name.value).or_insert((c, position));
                    position += 1;
                    for n in &c.controls {
                        let drives = scene.drives.entry(&n.value).or_default();
                        // A cel naming one control sequence twice is listed once.
                        if !drives.last().is_some_and(|last| std::ptr::eq(*last, c)) {
                            drives.push(c);
                        }
                    }
                }
                Item::Motion(m) => {
                    scene.motions.entry(&m.name.value).or_insert(m);
                }
                Item::Include(_) | Item::Sound(_) | Item::Drawings(_) | Item::Film(_) | Item::Camera(_) => {}
            }
        }
        for cel in sheet.map_or(&[][..], |s| &s.cels) {
            scene.sheet_cels.entry(&cel.name).or_insert(cel);
            if let Some(ctl) = &cel.control {
                scene.sheet_controls.entry(&ctl.name).or_insert(ctl);
            }
            for key in &cel.keys {
                scene
                    .sheet_drawings
                    .entry(&key.drawing_name)
                    .or_insert(&key.pose.drawing);
            }
        }
        scene
    }

    /// Markdown for a definition.
    pub(super) fn describe(&self, def: &Name) -> String {
        let title = format!("{} `{}`", def.kind.word(), def.name);
        let name = def.name.as_str();
        let body = match def.kind {
            NameKind::Drawing => self.drawing(name),
            NameKind::Skeleton => self.skeletons.get(name).map(|s| bones(&s.pieces)).unwrap_or_default(),
            NameKind::Control => self.control(name),
            NameKind::Sequence => self.sequences.get(name).map(|s| sequence(s)).unwrap_or_default(),
            NameKind::Cel => self.cel(name),
            NameKind::Motion => self.motion(name),
        };
        format!("**{title}**\n\n{body}")
    }

    /// An SVG drawing's strokes and fills, from the sheet, when `resolve` did not list it (an
    /// included file's).
    fn artwork(&self, name: &str, from: &str) -> String {
        match self.sheet_drawings.get(name) {
            Some(d) => counted((d.strokes.len(), d.fills.len()), from),
            None => format!("{from}: its strokes and fills are counted once the scene checks and a cel keys it"),
        }
    }
}

/// Markdown for a drawing taken from an SVG file, from what `resolve` imported.
pub(super) fn artwork(def: &Name, art: &ArtworkDrawing) -> String {
    let mut from = format!("from `{}`", art.source);
    if let Some((line, _)) = art.at {
        from.push_str(&format!(" (line {line})"));
    }
    let body = match art.counts {
        Some(counts) => counted(counts, &from),
        None => format!("{from}: not imported (see the diagnostics)"),
    };
    format!("**{} `{}`**\n\n{body}", def.kind.word(), def.name)
}

fn counted((strokes, fills): (usize, usize), from: &str) -> String {
    format!(
        "{}, {}; {from}\n\nconsecutive key drawings need the same stroke and fill counts",
        plural(strokes, "stroke"),
        plural(fills, "fill")
    )
}

/// Markdown for a law: its formula (`model::Taper::hover`).
pub(super) fn law(law: &LawAst) -> String {
    match law.taper() {
        Some(taper) => taper.hover(law.word()),
        None => format!("**law `{}`**\n\n`(unknown law)`", law.word()),
    }
}

fn time(t: Time) -> String {
    match t {
        Time::At(f) => f.to_string(),
        Time::After(d) => format!("+{d}"),
    }
}

/// Strokes and fills of a drawing, `use`s followed (a cycle or an unknown name counts nothing; the
/// checker reports those).
fn counts(scene: &Scene, name: &str, depth: usize) -> (usize, usize) {
    let Some(d) = scene.drawings.get(name).filter(|d| depth < 16 && d.artwork.is_none()) else {
        // An SVG drawing (or one of an included file) is counted from the sheet, if a cel keys it.
        return scene
            .sheet_drawings
            .get(name)
            .map_or((0, 0), |d| (d.strokes.len(), d.fills.len()));
    };
    let mut total = (0, 0);
    for stmt in &d.stmts {
        match stmt {
            DrawingStmt::Stroke(_) => total.0 += 1,
            DrawingStmt::Fill(_) => total.1 += 1,
            DrawingStmt::Use { name, .. } => {
                let (s, f) = counts(scene, &name.value, depth + 1);
                total = (total.0 + s, total.1 + f);
            }
            DrawingStmt::Pen { .. } => {}
        }
    }
    total
}

fn bones(pieces: &[PieceAst]) -> String {
    let bones: usize = pieces.iter().map(|p| p.core.len().saturating_sub(1)).sum();
    let nodes: usize = pieces.iter().map(|p| p.core.len()).sum();
    let mut text = format!("{} ({} core nodes)", plural(bones, "bone"), nodes);
    if pieces.len() > 1 {
        text.push_str(&format!(" in {}", plural(pieces.len(), "piece")));
    }
    let attached: Vec<String> = pieces
        .iter()
        .enumerate()
        .filter_map(|(i, p)| {
            p.attach
                .as_ref()
                .map(|a| format!("piece {} on node C{} of piece {}", i + 1, a.value.node, a.value.piece))
        })
        .collect();
    if !attached.is_empty() {
        text.push_str(&format!("; attached: {}", attached.join(", ")));
    }
    text
}

impl Scene<'_> {
    fn drawing(&self, name: &str) -> String {
        if let Some(art) = self.drawings.get(name).and_then(|d| d.artwork.as_ref()) {
            return self.artwork(name, &format!("from `{}`", art.path.value));
        }
        let (strokes, fills) = counts(self, name, 0);
        let uses: Vec<String> = self
            .drawings
            .get(name)
            .map(|d| {
                d.stmts
                    .iter()
                    .filter_map(|s| match s {
                        DrawingStmt::Use { name, .. } => Some(format!("`{}`", name.value)),
                        _ => None,
                    })
                    .collect()
            })
            .unwrap_or_default();
        let mut text = format!("{}, {}", plural(strokes, "stroke"), plural(fills, "fill"));
        if !uses.is_empty() {
            text.push_str(&format!(" (with those of {})", uses.join(", ")));
        }
        text.push_str("\n\nconsecutive key drawings need the same stroke and fill counts");
        text
    }

    fn control(&self, name: &str) -> String {
        let Some(c) = self.controls.get(name) else {
            return String::new();
        };
        let frames: Vec<String> = match self.sheet_controls.get(name) {
            Some(ctl) => ctl.keys.iter().map(|k| k.frame.to_string()).collect(),
            None => c
                .stmts
                .iter()
                .filter_map(|s| match s {
                    ControlStmt::Key(k) => Some(time(k.time.value)),
                    _ => None,
                })
                .collect(),
        };
        let drives: Vec<String> = self
            .drives
            .get(name)
            .map_or(&[][..], Vec::as_slice)
            .iter()
            .map(|cel| format!("`{}`", cel.name.value))
            .collect();
        let mut text = format!("control frames {}", frames.join(", "));
        if !c.cameras.is_empty() {
            text.push_str("; moved by its own camera");
        }
        if !drives.is_empty() {
            text.push_str(&format!("\n\ndrives {}", drives.join(", ")));
        }
        text
    }

    /// A motion: where it comes from, its connection of bones and control frames, what applies it.
    fn motion(&self, name: &str) -> String {
        let Some(m) = self.motions.get(name) else {
            return String::new();
        };
        let mut text = if let Some(b) = &m.blend {
            format!(
                "a blend: {:.0}% `{}`, {:.0}% `{}`",
                (1.0 - b.t.value) * 100.0,
                b.a.value,
                b.t.value * 100.0,
                b.b.value
            )
        } else if m.from.is_some() && m.nodes.is_empty() {
            format!(
                "read from `{}`",
                m.from.as_ref().map_or(String::new(), |f| f.value.clone())
            )
        } else {
            let nodes: Vec<String> = m
                .nodes
                .iter()
                .map(|(n, at)| match at {
                    Some(a) => format!("{} (attached to {}.{})", n.value, a.value.piece, a.value.node),
                    None => n.value.to_string(),
                })
                .collect();
            let frames: Vec<String> = m.keys.iter().map(|k| k.frame.value.to_string()).collect();
            format!(
                "{} of {} nodes; control frames {}",
                plural(nodes.len(), "piece"),
                nodes.join(", "),
                frames.join(", ")
            )
        };
        let applied: Vec<String> = self
            .applied
            .get(name)
            .map_or(&[][..], Vec::as_slice)
            .iter()
            .map(|(control, skeleton)| format!("`{control}` on `{skeleton}`"))
            .collect();
        if !applied.is_empty() {
            text.push_str(&format!("\n\napplied by {}", applied.join(", ")));
        }
        text
    }

    fn cel(&self, name: &str) -> String {
        let Some(&(c, position)) = self.cels.get(name) else {
            return String::new();
        };
        let resolved = self.sheet_cels.get(name);
        let level = match (resolved, c.levels.first()) {
            (Some(r), _) => format!("level {}", r.level),
            (None, Some(l)) => format!("level {}", l.value),
            (None, None) => format!("level {position} (its position among the cels)"),
        };
        let mut text = level;
        if let Some(s) = c.skeletons.first() {
            text.push_str(&format!(", bound to skeleton `{}`", s.value));
        }
        if let Some(ctl) = c.controls.first() {
            text.push_str(&format!(", driven by control sequence `{}`", ctl.value));
        }
        match resolved {
            Some(r) => {
                let frames: Vec<String> = r
                    .keys
                    .iter()
                    .map(|k| format!("{} `{}`", k.frame, k.drawing_name))
                    .collect();
                text.push_str(&format!("\n\nkey frames: {}", frames.join(", ")));
            }
            None => text.push_str(&format!("\n\nkeys as written: {}", timeline_times(&c.stmts))),
        }
        text
    }
}

fn timeline_times(stmts: &[TimelineStmt]) -> String {
    let parts: Vec<String> = stmts
        .iter()
        .map(|s| match s {
            TimelineStmt::Key(k) => format!("{} `{}`", time(k.time.value), k.drawing.value),
            TimelineStmt::Hold { frames, .. } => format!("hold {}", frames.value),
            TimelineStmt::Play { name, .. } => format!("play `{}`", name.value),
        })
        .collect();
    parts.join(", ")
}

fn sequence(s: &SequenceAst) -> String {
    let length = s
        .length
        .as_ref()
        .map_or("no length (lasts to its last key or hold)".to_string(), |l| {
            format!("length {} (a cycle)", l.value)
        });
    format!("{length}\n\nkeys (relative): {}", timeline_times(&s.stmts))
}
