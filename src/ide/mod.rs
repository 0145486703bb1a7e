//! What an editor asks about a scene, answered from its AST (and its sheet, when it checks): the
//! names it defines and uses, hover text, completions and the outline. `cli/lsp.rs` speaks the
//! Language Server Protocol over this; everything here is plain data in byte offsets, so it is tested
//! without a client.
//!
//! Ranked above `syntax` and `resolve` (it reads the AST and the resolved [`Sheet`]) and below `cli`.

pub mod highlight;
mod hover;

use crate::diag::Span;
use crate::model::Sheet;
use crate::model::taper::LAWS;
use crate::resolve::ArtworkDrawing;
use crate::syntax::vocabulary;
use crate::syntax::{
    CameraAst, CelAst, ControlStmt, DrawingStmt, Item, LawAst, PoseAst, SceneAst, Spanned, Time, TimelineStmt,
};

/// The kinds of names a scene defines. Each kind is its own namespace: a cel and a drawing may both be
/// called `background`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NameKind {
    Drawing,
    Skeleton,
    Control,
    Sequence,
    Cel,
    Motion,
}

impl NameKind {
    /// How the language says it: `drawing`, `control sequence`, …
    pub fn word(self) -> &'static str {
        match self {
            NameKind::Drawing => "drawing",
            NameKind::Skeleton => "skeleton",
            NameKind::Control => "control sequence",
            NameKind::Sequence => "sequence",
            NameKind::Cel => "cel",
            NameKind::Motion => "motion",
        }
    }
}

/// A name where it is defined or used.
#[derive(Debug, Clone, PartialEq)]
pub struct Name {
    pub kind: NameKind,
    pub name: String,
    pub span: Span,
}

/// What completion offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompletionKind {
    Keyword,
    Law,
    Name(NameKind),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Completion {
    pub label: String,
    pub kind: CompletionKind,
    /// One line on what it is.
    pub detail: String,
}

/// What the outline shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SymbolKind {
    Film,
    Camera,
    Key,
    Name(NameKind),
}

/// One entry of the outline: an item, or a key inside a cel, sequence or control sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct Symbol {
    pub name: String,
    pub detail: String,
    pub kind: SymbolKind,
    /// The whole item or statement.
    pub span: Span,
    /// Its name (what the editor selects).
    pub name_span: Span,
    pub children: Vec<Symbol>,
}

/// A scene indexed for an editor.
#[derive(Debug, Clone, Default)]
pub struct Analysis {
    defs: Vec<Name>,
    uses: Vec<Name>,
    laws: Vec<Spanned<LawAst>>,
    symbols: Vec<Symbol>,
    /// Hover text per definition, in the order of `defs`.
    hovers: Vec<String>,
    /// Each `drawings from` item: its path as written and the span of that path (where its drawings
    /// are defined).
    imports: Vec<(String, Span)>,
    /// The drawings taken from SVG files: the index of each one's definition in `defs`, and what
    /// `resolve` said of it (its file, its element's line there, its counts).
    artwork: Vec<(usize, ArtworkDrawing)>,
    /// The film frame of each key and control frame of this document (its statement, or the `play`
    /// that places it), by frame; `None` while the scene does not check.
    frames: Option<Vec<(Span, u32)>>,
}

impl Analysis {
    /// Indexes a scene: `ast` as parsed (possibly partial), `sheet` when it checked without errors.
    pub fn new(ast: &SceneAst, sheet: Option<&Sheet>) -> Self {
        Analysis::with_artwork(ast, sheet, &[])
    }

    /// [`Analysis::new`], knowing the drawings the scene takes from SVG files (`Checked::artwork`):
    /// each layer of a `drawings from` is defined at its `from` path, used by a cel or not.
    pub fn with_artwork(ast: &SceneAst, sheet: Option<&Sheet>, artwork: &[ArtworkDrawing]) -> Self {
        let mut a = Analysis::default();
        for item in &ast.items {
            match item {
                // What an included file defines is known once the scene is checked; an SVG's drawings
                // are found below, from the uses the checked sheet resolved.
                Item::Include(_) | Item::Sound(_) => {}
                Item::Drawings(art) => a.imports.push((art.path.value.clone(), art.path.span)),
                Item::Film(f) => a.symbols.push(Symbol {
                    name: format!("film \"{}\"", f.title.value),
                    detail: String::new(),
                    kind: SymbolKind::Film,
                    span: f.span,
                    name_span: f.title.span,
                    children: Vec::new(),
                }),
                Item::Drawing(d) => {
                    a.define(NameKind::Drawing, &d.name, d.span, Vec::new());
                    for stmt in &d.stmts {
                        if let DrawingStmt::Use { name, .. } = stmt {
                            a.used(NameKind::Drawing, name);
                        }
                    }
                }
                Item::Skeleton(s) => a.define(NameKind::Skeleton, &s.name, s.span, Vec::new()),
                Item::Control(c) => {
                    let mut keys = Vec::new();
                    for stmt in &c.stmts {
                        if let ControlStmt::Key(k) = stmt {
                            let pose = match &k.pose {
                                PoseAst::Named(n) => {
                                    a.used(NameKind::Skeleton, n);
                                    n.value.clone()
                                }
                                PoseAst::Inline { .. } => "a pose in place".to_string(),
                            };
                            keys.push(key_symbol(&k.time, pose, k.span));
                            a.laws.extend(k.laws.iter().cloned());
                        }
                    }
                    for camera in &c.cameras {
                        a.camera_laws(camera);
                    }
                    if let Some(m) = &c.motion {
                        a.used(NameKind::Motion, &m.motion);
                        a.used(NameKind::Skeleton, &m.skeleton);
                    }
                    a.define(NameKind::Control, &c.name, c.span, keys);
                }
                Item::Sequence(s) => {
                    let keys = a.timeline(&s.stmts);
                    a.define(NameKind::Sequence, &s.name, s.span, keys);
                }
                Item::Cel(c) => {
                    a.cel_uses(c);
                    let keys = a.timeline(&c.stmts);
                    a.define(NameKind::Cel, &c.name, c.span, keys);
                }
                Item::Motion(m) => {
                    let mut keys = Vec::new();
                    for k in &m.keys {
                        a.laws.extend(k.laws.iter().cloned());
                        keys.push(key_symbol(
                            &Spanned {
                                span: k.frame.span,
                                value: Time::At(k.frame.value),
                            },
                            format!("{} pieces", k.pieces.len()),
                            k.span,
                        ));
                    }
                    if let Some(b) = &m.blend {
                        a.used(NameKind::Motion, &b.a);
                        a.used(NameKind::Motion, &b.b);
                    }
                    a.define(NameKind::Motion, &m.name, m.span, keys);
                }
                Item::Camera(c) => {
                    a.camera_laws(c);
                    a.symbols.push(Symbol {
                        name: "camera".into(),
                        detail: String::new(),
                        kind: SymbolKind::Camera,
                        span: c.span,
                        name_span: Span {
                            end: c.span.start + 6,
                            ..c.span
                        },
                        children: Vec::new(),
                    });
                }
            }
        }
        a.define_artwork(artwork);
        a.frames = sheet.map(key_frames);
        let scene = hover::Scene::new(ast, sheet);
        a.hovers = a.defs.iter().map(|d| scene.describe(d)).collect();
        for (i, art) in &a.artwork {
            a.hovers[*i] = hover::artwork(&a.defs[*i], art);
        }
        a
    }

    /// The drawings the scene takes from SVG (those of this document, not of an included file): a
    /// layer of a `drawings from` is defined at that item's path, each at its own item's; a `drawing
    /// NAME from` is already defined at its name.
    fn define_artwork(&mut self, artwork: &[ArtworkDrawing]) {
        for art in artwork.iter().filter(|art| art.span.file.0 == 0) {
            let index = if art.layer {
                self.defs.push(Name {
                    kind: NameKind::Drawing,
                    name: art.name.clone(),
                    span: art.span,
                });
                self.defs.len() - 1
            } else {
                match self
                    .defs
                    .iter()
                    .position(|d| d.kind == NameKind::Drawing && d.span == art.span)
                {
                    Some(i) => i,
                    None => continue,
                }
            };
            self.artwork.push((index, art.clone()));
        }
    }

    /// Keeps what an earlier analysis of the same document knew of its SVG drawings while the scene
    /// is not resolved (a syntax error: no item says which names its files define): a drawing defined
    /// by no item here that `previous` found in a file this scene still imports with `drawings from`
    /// stays defined there, with its hover text (also while the items using it do not parse, for
    /// completion).
    pub fn remember(&mut self, previous: &Analysis) {
        if self.frames.is_none() {
            self.frames.clone_from(&previous.frames);
        }
        for (i, art) in &previous.artwork {
            let def = &previous.defs[*i];
            let written = art.source.split_once('#').map_or(art.source.as_str(), |(file, _)| file);
            let Some(&(_, span)) = self.imports.iter().find(|(p, _)| p == written) else {
                continue;
            };
            if art.layer && !self.defs.iter().any(|d| d.kind == def.kind && d.name == def.name) {
                self.artwork
                    .push((self.defs.len(), ArtworkDrawing { span, ..art.clone() }));
                self.defs.push(Name { span, ..def.clone() });
                self.hovers.push(previous.hovers[*i].clone());
            }
        }
    }

    /// The film frame of the key or control frame at `offset` of `text` (the document analysed), or on
    /// its line: what a preview following the cursor shows. The first frame where a key is played more
    /// than once; `None` off every key, and before the scene has checked once.
    pub fn frame_at(&self, text: &str, offset: usize) -> Option<u32> {
        let frames = self.frames.as_ref()?;
        let offset = offset.min(text.len());
        let at = offset as u32;
        let first = |on: &dyn Fn(Span) -> bool| {
            // The first statement of the line, and of those its first frame.
            let on: Vec<&(Span, u32)> = frames.iter().filter(|(s, _)| on(*s)).collect();
            let start = on.iter().map(|(s, _)| s.start).min()?;
            on.iter().filter(|(s, _)| s.start == start).map(|&&(_, f)| f).min()
        };
        if let Some(frame) = first(&|s| s.start <= at && at <= s.end) {
            return Some(frame);
        }
        let start = text[..offset].rfind('\n').map_or(0, |i| i + 1) as u32;
        let end = text[offset..].find('\n').map_or(text.len(), |i| offset + i) as u32;
        first(&|s| s.start <= end && s.end >= start)
    }

    /// Where the drawing at `offset` lies in its SVG file, when it is taken from one: the file and the
    /// line and column (from 1) of its element (a second definition, after the scene's).
    pub fn artwork_element(&self, offset: usize) -> Option<(&std::path::Path, (u32, u32))> {
        let at = self.name_at(offset)?;
        let first = self.defs.iter().position(|d| d.kind == at.kind && d.name == at.name)?;
        let (_, art) = self.artwork.iter().find(|(i, _)| *i == first)?;
        Some((art.file.as_path(), art.at?))
    }

    fn define(&mut self, kind: NameKind, name: &Spanned<String>, span: Span, children: Vec<Symbol>) {
        self.defs.push(Name {
            kind,
            name: name.value.clone(),
            span: name.span,
        });
        self.symbols.push(Symbol {
            name: name.value.clone(),
            detail: kind.word().to_string(),
            kind: SymbolKind::Name(kind),
            span,
            name_span: name.span,
            children,
        });
    }

    fn used(&mut self, kind: NameKind, name: &Spanned<String>) {
        self.uses.push(Name {
            kind,
            name: name.value.clone(),
            span: name.span,
        });
    }

    fn cel_uses(&mut self, cel: &CelAst) {
        for s in &cel.skeletons {
            self.used(NameKind::Skeleton, s);
        }
        for c in &cel.controls {
            self.used(NameKind::Control, c);
        }
    }

    fn camera_laws(&mut self, camera: &CameraAst) {
        for stmt in &camera.stmts {
            if let TimelineStmt::Key(k) = stmt {
                self.laws.extend(k.laws.iter().cloned());
            }
        }
    }

    /// The names a cel's or sequence's timeline uses; its keys as outline entries.
    fn timeline(&mut self, stmts: &[TimelineStmt]) -> Vec<Symbol> {
        let mut keys = Vec::new();
        for stmt in stmts {
            match stmt {
                TimelineStmt::Key(k) => {
                    self.used(NameKind::Drawing, &k.drawing);
                    for s in &k.skeletons {
                        self.used(NameKind::Skeleton, s);
                    }
                    self.laws.extend(k.laws.iter().cloned());
                    keys.push(key_symbol(&k.time, k.drawing.value.clone(), k.span));
                }
                TimelineStmt::Play { name, .. } => self.used(NameKind::Sequence, name),
                TimelineStmt::Hold { .. } => {}
            }
        }
        keys
    }

    /// The name (defined or used) at a byte offset; a cursor just past a name's end counts.
    pub fn name_at(&self, offset: usize) -> Option<&Name> {
        let offset = offset as u32;
        self.defs
            .iter()
            .chain(&self.uses)
            .find(|n| n.span.start <= offset && offset <= n.span.end)
    }

    /// Where the name at `offset` is defined (the first definition, if it is defined twice).
    pub fn definition(&self, offset: usize) -> Option<Span> {
        let at = self.name_at(offset)?;
        self.defs
            .iter()
            .find(|d| d.kind == at.kind && d.name == at.name)
            .map(|d| d.span)
    }

    /// Every use of the name at `offset`, in source order, its definitions too when `declarations`.
    pub fn references(&self, offset: usize, declarations: bool) -> Vec<Span> {
        let Some(at) = self.name_at(offset) else {
            return Vec::new();
        };
        let same = |n: &&Name| n.kind == at.kind && n.name == at.name;
        let mut spans: Vec<Span> = self.uses.iter().filter(same).map(|n| n.span).collect();
        if declarations {
            spans.extend(self.defs.iter().filter(same).map(|n| n.span));
        }
        spans.sort_by_key(|s| s.start);
        spans
    }

    /// Markdown on what is at `offset` (a name: what it is; a law: its formula), with the span it is about.
    pub fn hover(&self, offset: usize) -> Option<(Span, String)> {
        if let Some(at) = self.name_at(offset) {
            let def = self.defs.iter().position(|d| d.kind == at.kind && d.name == at.name);
            let text = match def {
                Some(i) => self.hovers[i].clone(),
                None => format!("{} `{}` — not defined in this scene", at.kind.word(), at.name),
            };
            return Some((at.span, text));
        }
        let offset = offset as u32;
        let law = self
            .laws
            .iter()
            .find(|l| l.span.start <= offset && offset <= l.span.end)?;
        Some((law.span, hover::law(&law.value)))
    }

    /// What may be written at `offset` of `text`: after `key N` or `use` the drawings (the skeletons
    /// inside a control sequence), after `play` the sequences, after `skeleton` the skeletons, after
    /// `control` in a cel's header the control sequences; elsewhere keywords, laws and every name.
    pub fn completions(&self, text: &str, offset: usize) -> Vec<Completion> {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        // The word being typed is not context; the two before it are.
        let typed = before.len()
            - before
                .trim_end_matches(|c: char| c.is_ascii_alphanumeric() || c == '_')
                .len();
        let words: Vec<&str> = before[..before.len() - typed]
            .split_whitespace()
            .rev()
            .take(2)
            .collect();
        let inside_control = self.symbols.iter().any(|s| {
            s.kind == SymbolKind::Name(NameKind::Control)
                && s.span.start as usize <= offset
                && offset <= s.span.end as usize
        });
        let wanted: Option<&[NameKind]> = match words.as_slice() {
            ["use", ..] => Some(&[NameKind::Drawing]),
            ["play", ..] => Some(&[NameKind::Sequence]),
            ["skeleton", ..] | ["on", ..] => Some(&[NameKind::Skeleton]),
            ["motion", "from", ..] | ["blend", ..] | [_, "blend"] => Some(&[NameKind::Motion]),
            ["control", ..] if !before.trim_end().ends_with('}') => Some(&[NameKind::Control]),
            [time, "key"] if time.trim_start_matches('+').chars().all(|c| c.is_ascii_digit()) => {
                Some(if inside_control {
                    &[NameKind::Skeleton]
                } else {
                    &[NameKind::Drawing]
                })
            }
            _ => None,
        };
        let mut out: Vec<Completion> = Vec::new();
        let mut seen = std::collections::HashSet::new();
        for d in &self.defs {
            if wanted.is_none_or(|w| w.contains(&d.kind)) && seen.insert((d.kind, d.name.clone())) {
                out.push(Completion {
                    label: d.name.clone(),
                    kind: CompletionKind::Name(d.kind),
                    detail: d.kind.word().to_string(),
                });
            }
        }
        if wanted.is_none() {
            out.extend(vocabulary::words().filter(|k| k.completes).map(|k| Completion {
                label: k.word.to_string(),
                kind: CompletionKind::Keyword,
                detail: "keyword".into(),
            }));
            out.extend(LAWS.iter().map(|l| Completion {
                label: l.example.to_string(),
                kind: CompletionKind::Law,
                detail: "law (taper)".into(),
            }));
        }
        out
    }

    /// The outline: items in source order, keys under their cel, sequence or control sequence.
    pub fn symbols(&self) -> &[Symbol] {
        &self.symbols
    }

    /// Every definition, in source order.
    pub fn definitions(&self) -> &[Name] {
        &self.defs
    }
}

/// Each key and control frame this document writes, with its film frame (a key brought by a `play`
/// also at the `play`).
fn key_frames(sheet: &Sheet) -> Vec<(Span, u32)> {
    let cels = sheet.cels.iter().flat_map(|c| &c.keys).flat_map(|k| {
        let play = (k.placed != k.span).then_some((k.placed, k.frame));
        std::iter::once((k.span, k.frame)).chain(play)
    });
    let controls = sheet.controls.iter().flat_map(|c| &c.keys).map(|k| (k.span, k.frame));
    cels.chain(controls).filter(|(span, _)| span.file.0 == 0).collect()
}

fn key_symbol(time: &Spanned<Time>, what: String, span: Span) -> Symbol {
    let at = match time.value {
        Time::At(f) => f.to_string(),
        Time::After(d) => format!("+{d}"),
    };
    Symbol {
        name: format!("key {at}"),
        detail: what,
        kind: SymbolKind::Key,
        span,
        name_span: time.span,
        children: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = "film \"t\" { size 64 x 48 frames 40 }\n\
        drawing a { stroke (0,0) (9,9) fill (0,0) (9,0) (9,9) }\n\
        drawing b { use a translate (1,1) stroke (1,1) (2,2) width 2 }\n\
        sequence walk length 10 { key 0 a ease-in key 5 a }\n\
        cel background level 3 { key 0 a cubic-bezier(0.25, 0.1, 0.25, 1) key 20 a steps(2) play walk at 25 }\n";

    fn analysis(text: &str) -> Analysis {
        let checked = crate::check("t.dope", text);
        Analysis::new(&checked.ast, checked.sheet.as_ref())
    }

    #[test]
    fn definitions_and_references_follow_kinds() {
        let a = analysis(SCENE);
        let use_a = SCENE.find("use a").unwrap() + 4;
        let def_a = SCENE.find("drawing a").unwrap() + 8;
        assert_eq!(a.definition(use_a).map(|s| s.start as usize), Some(def_a));
        assert_eq!(a.references(def_a, false).len(), 5);
        assert_eq!(a.references(def_a, true).len(), 6);
        let play = SCENE.find("play walk").unwrap() + 6;
        assert_eq!(a.definition(play).map(|s| s.start as usize), SCENE.find("walk length"));
        assert_eq!(a.symbols().len(), 5);
        assert_eq!(a.symbols()[4].children.len(), 2);
    }

    #[test]
    fn hover_says_what_a_name_and_a_law_are() {
        let a = analysis(SCENE);
        let (_, b) = a.hover(SCENE.find("drawing b").unwrap() + 8).unwrap();
        assert!(b.contains("2 strokes") && b.contains("1 fill"), "{b}");
        let (_, cel) = a.hover(SCENE.find("background").unwrap() + 2).unwrap();
        assert!(
            cel.contains("level 3") && cel.contains("key frames: 0 `a`, 20 `a`, 25 `a`, 30 `a`"),
            "{cel}"
        );
        let (_, law) = a.hover(SCENE.find("ease-in").unwrap() + 3).unwrap();
        assert!(law.contains("s = u²"), "{law}");
        let (_, steps) = a.hover(SCENE.find("steps").unwrap() + 1).unwrap();
        assert!(steps.contains("⌊2·u⌋"), "{steps}");
        let (_, ease) = a.hover(SCENE.find("cubic").unwrap()).unwrap();
        assert!(ease.contains("CSS ease"), "{ease}");
    }

    #[test]
    fn completion_knows_its_context() {
        let a = analysis(SCENE);
        let labels =
            |text: &str| -> Vec<String> { a.completions(text, text.len()).into_iter().map(|c| c.label).collect() };
        assert_eq!(labels("cel c { key 0 "), ["a", "b"]);
        assert_eq!(labels("cel c { play w"), ["walk"]);
        let all = labels("cel c { key 0 a ");
        assert!(all.contains(&"ease-in-out".to_string()) && all.contains(&"hold".to_string()));
        assert!(all.contains(&"background".to_string()));
    }

    #[test]
    fn motions_are_names_with_an_outline_a_hover_and_completions() {
        let text = "film \"t\" { size 64 x 48 frames 40 }\n\
            motion lean { nodes 2 key 0 { root (0, 0) plus (1, 0) minus (1, 0) bone 1 turn 0 stretch 1 plus (1, 0) minus (1, 0) }\n\
              key 6 { root (0, 0) plus (1, 0) minus (1, 0) bone 1 turn 20 stretch 1 plus (1, 0) minus (1, 0) } }\n\
            motion half blend lean lean 0.5\n\
            skeleton arm { core (10, 40) (10, 10) plus (5, 40) (5, 10) minus (15, 40) (15, 10) }\n\
            skeleton figure { core (10, 40) (10, 10) plus (5, 40) (5, 10) minus (15, 40) (15, 10)\n\
              core attach 1.1 (10, 10) (30, 10) plus (10, 5) (30, 5) minus (10, 15) (30, 15) }\n\
            control swing from motion half on arm\n";
        let a = analysis(text);
        let used = text.find("blend lean").unwrap() + 7;
        assert_eq!(a.definition(used).map(|s| s.start as usize), text.find("lean {"));
        let lean = a
            .symbols()
            .iter()
            .find(|s| s.name == "lean")
            .expect("lean in the outline");
        assert_eq!(lean.children.len(), 2, "its control frames");
        let (_, hover) = a.hover(text.find("motion half").unwrap() + 8).unwrap();
        assert!(
            hover.contains("a blend: 50% `lean`, 50% `lean`") && hover.contains("`swing` on `arm`"),
            "{hover}"
        );
        let (_, hover) = a.hover(text.find("lean {").unwrap()).unwrap();
        assert!(hover.contains("1 piece of 2 nodes; control frames 0, 6"), "{hover}");
        let names = |at: &str| -> Vec<String> {
            let offset = text.find(at).unwrap() + at.len();
            a.completions(text, offset).into_iter().map(|c| c.label).collect()
        };
        assert_eq!(names("from motion "), vec!["lean", "half"]);
        assert_eq!(names("half on "), vec!["arm", "figure"]);
        let (_, hover) = a.hover(text.find("skeleton figure").unwrap() + 9).unwrap();
        assert!(hover.contains("attached: piece 2 on node C1 of piece 1"), "{hover}");
    }

    /// Indexing once cost a search of the scene per definition (8,000 cels: 5 times `check`, growing
    /// with the square of the scene); it is linear now. Timing one size against `check` was at the
    /// mercy of a loaded machine, so this compares indexing with itself at two sizes eight times
    /// apart: linear work grows about 8 times, the old search 64 times; the bound, 24, tells them
    /// apart with room for noise (benches/reference.rs `analysis_at_scale` measures the times).
    #[test]
    fn indexing_grows_linearly_with_the_scene() {
        let scene = |cels: usize| {
            let mut text = "film \"t\" { size 64 x 64 frames 10 }\ndrawing a { stroke (0,0) (1,1) }\n".to_string();
            for i in 0..cels {
                text.push_str(&format!("cel c{i} {{ key 0 a }}\n"));
            }
            text
        };
        let (small_text, large_text) = (scene(2_000), scene(16_000));
        let (small, large) = (
            crate::check("many.dope", &small_text),
            crate::check("many.dope", &large_text),
        );
        let time = |checked: &crate::Checked| {
            let start = std::time::Instant::now();
            drop(Analysis::new(&checked.ast, checked.sheet.as_ref()));
            start.elapsed()
        };
        // The sizes are timed in turn and the fastest of each kept, so that a busy spell of the
        // other tests running beside this one falls on both.
        let (mut t_small, mut t_large) = (std::time::Duration::MAX, std::time::Duration::MAX);
        for _ in 0..9 {
            t_small = t_small.min(time(&small));
            t_large = t_large.min(time(&large));
        }
        assert!(
            t_large < t_small * 24,
            "indexing 16,000 cels took {t_large:?}, 2,000 cels {t_small:?}: more than linear"
        );
        let a = Analysis::new(&large.ast, large.sheet.as_ref());
        let (_, hover) = a.hover(large_text.find("c15999").unwrap()).unwrap();
        assert!(
            hover.contains("level 15999") && hover.contains("key frames: 0 `a`"),
            "{hover}"
        );
    }

    #[test]
    fn the_frame_of_the_key_at_the_cursor() {
        let text = "film \"t\" {\n  size 64 x 48\n  frames 30\n}\n\
            drawing a {\n  stroke (8, 8) (40, 30)\n}\n\
            sequence bob length 4 {\n  key 0 a\n  key 2 a\n}\n\
            cel c {\n  key 3 a\n  key +4 a\n  play bob at 16\n}\n";
        let a = analysis(text);
        let at = |needle: &str, plus: usize| a.frame_at(text, text.find(needle).unwrap() + plus);
        assert_eq!(at("key 3", 2), Some(3));
        // Anywhere on a key's line, its indentation too; a key after a duration at its film frame.
        assert_eq!(at("key +4", 0), Some(7));
        assert_eq!(a.frame_at(text, text.find("key +4").unwrap() - 1), Some(7));
        // A sequence's key at the first frame it is played; the `play` at its first key's.
        assert_eq!(at("key 2", 3), Some(18));
        assert_eq!(at("play bob", 1), Some(16));
        assert_eq!(at("stroke", 0), None);
        // A control frame's.
        let control = include_str!("../../scenes/control_camera.dope");
        let c = analysis(control);
        assert_eq!(
            c.frame_at(control, control.find("key 27 arm_wave").unwrap() + 5),
            Some(27)
        );
        // While the scene does not check, the last checked frames stay.
        let mut broken = analysis("film \"t\" {\n  size 64 x 48\n  frames 30\n}\ncel c { key 3 nothing }\n");
        assert_eq!(broken.frame_at(text, text.find("key 3").unwrap()), None);
        broken.remember(&a);
        assert_eq!(broken.frame_at(text, text.find("key 3").unwrap()), Some(3));
    }

    #[test]
    fn a_half_typed_scene_still_navigates() {
        let text = format!("{SCENE}cel broken {{ key 0 }}\n");
        let a = analysis(&text);
        assert!(a.definition(text.find("use a").unwrap() + 4).is_some());
    }
}
