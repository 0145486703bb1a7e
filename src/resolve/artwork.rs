//! Key drawings drawn in an SVG editor (Inkscape, Illustrator, Krita, Affinity): `drawing arm_up from
//! "art/arm.svg#arm_up"` takes one element (a layer or group, by `id` or `inkscape:label`) or the whole
//! document, `drawings from "art/arm.svg"` one drawing per top-level layer or group, named by its
//! Inkscape label when that is a name not taken by an earlier layer, else by its id (what lies outside
//! the layers is said, in no drawing). usvg does the SVG (styles, `use`, shapes to paths, units,
//! transforms); this module only turns its paths into the paper's strokes and fills, in document
//! order, which is the order in-betweening pairs them.
//!
//! Curves are flattened after every transform (the viewBox, nested groups, the scene's `scale` and
//! `translate`), so `tolerance` is in the scene's pixels. What a stroke-and-fill drawing cannot say
//! (gradients, patterns, text, images, clips, masks, filters, dashes, square joins and caps, holes cut
//! by a path's other subpaths) is a warning naming the element, never a silent change.
//!
//! Why an external image or font is never loaded: a scene may come from someone else, and its SVG must
//! not read the renderer's machine any more than its `include` may.

use super::files::Project;
use super::overlap::{self, Bounds};
use super::svg::{Document, Invalid, parse};
use crate::diag::{Diagnostic, Span};
use crate::model::{Drawing, Fill, Rgba, Stroke};
use crate::syntax::{ArtworkAst, DrawingAst, Item, SceneAst, Spanned};
use glam::DVec2;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

/// The default flattening tolerance, in the scene's pixels: the largest distance between a curve and
/// the polyline that stands for it.
pub const TOLERANCE: f64 = 0.25;

/// A drawing imported from SVG, with the element each stroke and fill came from (for the messages of
/// drawings that cannot be in-betweened).
#[derive(Debug, Clone)]
pub struct Imported {
    pub drawing: Arc<Drawing>,
    /// `art/arm.svg#arm_up`, as messages name the source.
    pub source: String,
    pub stroke_elements: Vec<String>,
    pub fill_elements: Vec<String>,
}

/// The key an imported drawing is found by: its item's span and, for `drawings from`, its layer's id.
pub type ImportKey = (Span, String);

/// A drawing an SVG file defines, for the language server: where the scene names it and where its
/// element lies in the SVG. Listed for every layer of a `drawings from` (used by a cel or not) and
/// every `drawing NAME from`, whether or not the scene checks.
#[derive(Debug, Clone, PartialEq)]
pub struct ArtworkDrawing {
    pub name: String,
    /// Where the scene defines the name: the path of `drawings from`, or the name of `drawing NAME from`.
    pub span: Span,
    /// Whether a `drawings from` made the name from a layer (else a `drawing` item wrote it).
    pub layer: bool,
    /// `art/arm.svg#arm_up`, as messages name the source.
    pub source: String,
    /// The SVG file as read (symbolic links resolved).
    pub file: PathBuf,
    /// The line and column (from 1) of the element's start tag in the SVG, when it is one element.
    pub at: Option<(u32, u32)>,
    /// Its strokes and fills, when it was imported (not after an error in its artwork).
    pub counts: Option<(usize, usize)>,
}

/// What [`import_all`] made: the scene with each `drawings from` replaced, the imports by key, the
/// drawings for the language server, and the diagnostics.
pub struct Artwork {
    pub ast: SceneAst,
    pub imports: HashMap<ImportKey, Option<Imported>>,
    pub drawings: Vec<ArtworkDrawing>,
    pub diags: Vec<Diagnostic>,
    /// Whether a `drawings from` file could not be read or parsed (reported): the drawings it would
    /// have made are unknown, and a use of one is no further error.
    pub lost: bool,
    /// Each layer named by its label, not its id: (id, name), for the hint at a use of the id.
    pub renamed: Vec<(String, String)>,
}

/// Replaces each `drawings from` by one drawing per layer and imports every drawing's artwork; the
/// imports are keyed by [`ImportKey`] (`None`: reported as an error).
pub fn import_all(project: &mut Project, ast: SceneAst) -> Artwork {
    let mut docs: HashMap<PathBuf, Option<Arc<Document>>> = HashMap::new();
    let mut imports = HashMap::new();
    let mut drawings = Vec::new();
    let mut diags = Vec::new();
    let mut lost = false;
    let mut renamed = Vec::new();
    let mut items = Vec::with_capacity(ast.items.len());
    let comments = ast.comments;
    for item in ast.items {
        match item {
            Item::Drawings(art) => {
                let (file, fragment) = split(&art.path.value);
                if let Some(fragment) = fragment {
                    diags.push(
                        Diagnostic::error(art.path.span, "`drawings from` takes a whole SVG file")
                            .with_label(format!("`#{fragment}` names one element"))
                            .with_hint(format!(
                                "write `drawing NAME from \"{}\"` for one element",
                                art.path.value
                            )),
                    );
                    continue;
                }
                let Some(doc) = document(project, &mut docs, &art, file, &mut diags) else {
                    lost = true;
                    continue;
                };
                if doc.layers.is_empty() {
                    diags.push(
                        Diagnostic::error(art.path.span, format!("`{file}` has no top-level layer or group"))
                            .with_label("no drawings here")
                            .with_hint("put each key drawing in its own layer (a `<g>` with an id under `<svg>`)"),
                    );
                }
                outside_layers(&doc, file, &art, &mut diags);
                let mut taken = std::collections::HashSet::new();
                for (id, label) in &doc.layers {
                    // The animator's label when it is a name (and not an earlier layer's), else the id.
                    let label = label.as_deref().filter(|l| !identifier(l).1 && !taken.contains(*l));
                    let (name, changed) = label.map_or_else(|| identifier(id), |l| (l.to_string(), false));
                    taken.insert(name.clone());
                    if name != *id && label.is_some() {
                        renamed.push((id.clone(), name.clone()));
                    }
                    if changed {
                        diags.push(
                            Diagnostic::warning(art.path.span, format!("the layer `{id}` is the drawing `{name}`"))
                                .with_label("from this file")
                                .with_hint("a drawing's name is its layer's Inkscape label when that is a name (letters, digits and `_`, not starting with a digit), else its id, with every character that cannot be in a name replaced by `_` (and `_` before a leading digit); label the layer `arm_up` to choose the name"),
                        );
                    }
                    let mut layer_art = art.clone();
                    layer_art.layer = Some(id.clone());
                    let key = (art.span, id.clone());
                    let result = import(&doc, file, Some(id), &layer_art, &mut diags);
                    drawings.push(ArtworkDrawing {
                        name: name.clone(),
                        span: art.path.span,
                        layer: true,
                        source: format!("{file}#{id}"),
                        file: doc.path.clone(),
                        at: doc.positions.get(id).copied(),
                        counts: result.as_ref().map(Imported::counts),
                    });
                    imports.insert(key, result);
                    items.push(Item::Drawing(DrawingAst {
                        span: art.span,
                        name: Spanned {
                            span: art.path.span,
                            value: name,
                        },
                        stmts: Vec::new(),
                        artwork: Some(layer_art),
                    }));
                }
            }
            Item::Drawing(d) if d.artwork.is_some() => {
                let art = d.artwork.as_ref().expect("matched");
                let (file, fragment) = split(&art.path.value);
                let result = document(project, &mut docs, art, file, &mut diags).and_then(|doc| {
                    let element = match fragment {
                        None => None,
                        Some(f) => Some(element_id(&doc, f, art, file, &mut diags)?),
                    };
                    drawings.push(ArtworkDrawing {
                        name: d.name.value.clone(),
                        span: d.name.span,
                        layer: false,
                        source: art.path.value.clone(),
                        file: doc.path.clone(),
                        at: element.as_ref().and_then(|id| doc.positions.get(id).copied()),
                        counts: None,
                    });
                    let imported = import(&doc, file, element.as_deref(), art, &mut diags);
                    if let (Some(last), Some(i)) = (drawings.last_mut(), &imported) {
                        last.counts = Some(i.counts());
                    }
                    imported
                });
                imports.insert((d.span, String::new()), result);
                items.push(Item::Drawing(d));
            }
            other => items.push(other),
        }
    }
    Artwork {
        ast: SceneAst { items, comments },
        imports,
        drawings,
        diags,
        lost,
        renamed,
    }
}

impl Imported {
    fn counts(&self) -> (usize, usize) {
        (self.drawing.strokes.len(), self.drawing.fills.len())
    }
}

/// Warns of what lies under `<svg>` outside every layer `drawings from` takes: shapes, layers without
/// an id. Each is in no drawing.
fn outside_layers(doc: &Document, file: &str, art: &ArtworkAst, diags: &mut Vec<Diagnostic>) {
    for (named, layer) in &doc.outside {
        let (message, hint) = if *layer {
            (
                format!("`{file}`: the layer {} has no id: it is in no drawing", named.trim_start_matches("the `<g>` ")),
                "`drawings from` makes a drawing of each top-level layer or group with an id: give it one (Inkscape: Object > Object Properties)".to_string(),
            )
        } else {
            (
                format!("`{file}`: {named} lies outside every layer: it is in no drawing"),
                format!(
                    "`drawings from` makes a drawing of each top-level layer or group: move it into a layer, or take it alone with `drawing NAME from \"{file}#ID\"`"
                ),
            )
        };
        diags.push(
            Diagnostic::warning(art.path.span, message)
                .with_label("from this file")
                .with_hint(hint),
        );
    }
}

/// `art/arm.svg#arm_up` → (`art/arm.svg`, `arm_up`).
fn split(path: &str) -> (&str, Option<&str>) {
    match path.split_once('#') {
        Some((file, fragment)) => (file, Some(fragment)),
        None => (path, None),
    }
}

/// A layer id as a drawing's name: characters a name cannot hold become `_`, a leading digit gets a
/// `_` before it. Returns whether it changed.
fn identifier(id: &str) -> (String, bool) {
    let mut name: String = id
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' })
        .collect();
    if !name.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        name.insert(0, '_');
    }
    let changed = name != id;
    (name, changed)
}

/// The file an artwork names, read and parsed once; `None` after reporting why it cannot be.
fn document(
    project: &mut Project,
    docs: &mut HashMap<PathBuf, Option<Arc<Document>>>,
    art: &ArtworkAst,
    file: &str,
    diags: &mut Vec<Diagnostic>,
) -> Option<Arc<Document>> {
    let written = Spanned {
        span: art.path.span,
        value: file.to_string(),
    };
    let located = match project.locate(&written) {
        Ok(l) => l,
        Err(d) => {
            diags.push(d);
            return None;
        }
    };
    if let Some(doc) = docs.get(&located.resolved) {
        return doc.clone();
    }
    let doc = match project.read(art.path.span, &located) {
        Ok(bytes) => parse(&bytes, &located.resolved).map_err(|Invalid { at, why }| {
            let at = at.map_or(String::new(), |(row, col)| format!(":{row}:{col}"));
            Diagnostic::error(
                art.path.span,
                format!("cannot import `{}{at}`: it is not valid SVG", located.shown.display()),
            )
            .with_label(why)
        }),
        Err(d) => Err(d),
    };
    let doc = match doc {
        Ok(doc) => Some(Arc::new(doc)),
        Err(d) => {
            diags.push(d);
            None
        }
    };
    docs.insert(located.resolved, doc.clone());
    doc
}

/// The id of the element `#fragment` names (by id, else by Inkscape label); `None` after reporting.
fn element_id(
    doc: &Document,
    fragment: &str,
    art: &ArtworkAst,
    file: &str,
    diags: &mut Vec<Diagnostic>,
) -> Option<String> {
    if doc.tree.node_by_id(fragment).is_some() {
        return Some(fragment.to_string());
    }
    if let Some(id) = doc.labels.get(fragment)
        && doc.tree.node_by_id(id).is_some()
    {
        return Some(id.clone());
    }
    let known: Vec<String> = doc
        .layers
        .iter()
        .map(|(id, label)| match label {
            Some(label) if label != id => format!("{id}` (labelled `{label}`)"),
            _ => format!("{id}`"),
        })
        .collect();
    let mut d = Diagnostic::error(art.path.span, format!("`{file}` has no element `{fragment}`"))
        .with_label("no element with this id or Inkscape label");
    if !known.is_empty() {
        d = d.with_hint(format!("its layers are `{}", known.join(", `")));
    }
    diags.push(d);
    None
}

/// The options of one artwork, checked: tolerance, scale, translation.
struct Placement {
    tolerance: f64,
    scale: f64,
    translate: DVec2,
}

fn placement(art: &ArtworkAst, diags: &mut Vec<Diagnostic>) -> Option<Placement> {
    let mut ok = true;
    let mut once = |values: usize, spans: Vec<Span>, what: &str| {
        if values > 1 {
            diags.push(
                Diagnostic::error(spans[1], format!("`{what}` is given twice"))
                    .with_related(spans[0], "first given here"),
            );
            ok = false;
        }
    };
    once(
        art.tolerances.len(),
        art.tolerances.iter().map(|t| t.span).collect(),
        "tolerance",
    );
    once(art.scales.len(), art.scales.iter().map(|t| t.span).collect(), "scale");
    once(
        art.translates.len(),
        art.translates.iter().map(|t| t.span).collect(),
        "translate",
    );
    let tolerance = art.tolerances.first().map_or(TOLERANCE, |t| t.value);
    if let Some(t) = art.tolerances.first()
        && !(t.value > 0.0 && t.value.is_finite())
    {
        diags.push(
            Diagnostic::error(t.span, "the tolerance must be more than 0")
                .with_label("the largest distance in pixels between a curve and its polyline")
                .with_hint(format!("the default is {TOLERANCE}")),
        );
        ok = false;
    }
    let scale = art.scales.first().map_or(1.0, |s| s.value);
    if let Some(s) = art.scales.first()
        && !(s.value > 0.0 && s.value.is_finite())
    {
        diags.push(
            Diagnostic::error(s.span, "the scale must be more than 0").with_label("SVG units to the scene's pixels"),
        );
        ok = false;
    }
    let translate = art.translates.first().map_or(DVec2::ZERO, |t| t.value);
    ok.then_some(Placement {
        tolerance,
        scale,
        translate,
    })
}

/// What is being built: the drawing, its elements, and what was dropped or approximated.
struct Import {
    placement: Placement,
    /// The path of the `drawings from` or `drawing … from`: what each stroke and fill is drawn by.
    span: Span,
    drawing: Drawing,
    stroke_elements: Vec<String>,
    fill_elements: Vec<String>,
    /// (element, what): warnings, one per element and kind of loss.
    lost: Vec<(String, String)>,
    count: usize,
    /// Each stroke's element, counted in document order.
    stroke_order: Vec<usize>,
    /// Each fill's element, counted alike, and half the width of that element's own stroke.
    fill_order: Vec<(usize, f64)>,
}

/// Imports the whole document (`element` = `None`) or one element; `None` after reporting.
fn import(
    doc: &Document,
    file: &str,
    element: Option<&str>,
    art: &ArtworkAst,
    diags: &mut Vec<Diagnostic>,
) -> Option<Imported> {
    let placement = placement(art, diags)?;
    let mut im = Import {
        placement,
        span: art.path.span,
        drawing: Drawing::default(),
        stroke_elements: Vec::new(),
        fill_elements: Vec::new(),
        lost: Vec::new(),
        count: 0,
        stroke_order: Vec::new(),
        fill_order: Vec::new(),
    };
    let source = match element {
        Some(id) => format!("{file}#{id}"),
        None => file.to_string(),
    };
    match element {
        None => im.group(doc.tree.root(), 1.0),
        Some(id) => match doc.tree.node_by_id(id) {
            Some(usvg::Node::Group(g)) => im.group(g, opacity_above(doc.tree.root(), id)),
            Some(usvg::Node::Path(p)) => im.path(p, opacity_above(doc.tree.root(), id)),
            Some(_) | None => {
                diags.push(
                    Diagnostic::error(art.path.span, format!("`{source}` is neither a group nor a shape"))
                        .with_label("nothing to draw here"),
                );
                return None;
            }
        },
    }
    for (named, what, ancestors) in &doc.dropped {
        if element.is_none_or(|id| ancestors.iter().any(|a| a == id)) {
            im.lost.push((named.clone(), what.clone()));
        }
    }
    for (i, (named, what)) in im.lost.iter().enumerate() {
        let mut d =
            Diagnostic::warning(art.path.span, format!("`{source}`: {named}: {what}")).with_label("in this artwork");
        // Said once an artwork: a column of the same hint hides the list.
        if i == 0 {
            d = d.with_hint("a drawing is strokes (width, colour, round joins and caps) and flat non-zero fills");
        }
        diags.push(d);
    }
    for (i, (later, earlier)) in im.covered_ink().iter().enumerate() {
        let (what, them) = match earlier.as_slice() {
            [one] => (format!("the stroke of {one}"), "it"),
            [rest @ .., last] if rest.len() < 4 => (format!("the strokes of {} and {last}", rest.join(", ")), "them"),
            many => (
                format!("the strokes of {} and {} more", many[..3].join(", "), many.len() - 3),
                "them",
            ),
        };
        let mut d = Diagnostic::warning(
            art.path.span,
            format!("`{source}`: {later}: its fill lies over {what} in the SVG, under {them} here"),
        )
        .with_label("in this artwork");
        if i == 0 {
            d = d.with_hint(
                "a drawing's fills all lie under its strokes (paint under ink, as on a cel); to keep the SVG's order, put the shapes that overlap in layers of their own and give each its own cel, the later one on a higher level",
            );
        }
        diags.push(d);
    }
    if im.drawing.strokes.is_empty() && im.drawing.fills.is_empty() {
        diags.push(
            Diagnostic::warning(art.path.span, format!("`{source}` has nothing to draw"))
                .with_label("no visible stroke or fill in this artwork"),
        );
    }
    Some(Imported {
        drawing: Arc::new(im.drawing),
        source,
        stroke_elements: im.stroke_elements,
        fill_elements: im.fill_elements,
    })
}

/// The product of the opacities of the groups around the element `id`.
fn opacity_above(group: &usvg::Group, id: &str) -> f32 {
    fn find(group: &usvg::Group, id: &str, above: f32) -> Option<f32> {
        for child in group.children() {
            if child.id() == id {
                return Some(above);
            }
            if let usvg::Node::Group(g) = child
                && let Some(found) = find(g, id, above * g.opacity().get())
            {
                return Some(found);
            }
        }
        None
    }
    find(group, id, 1.0).unwrap_or(1.0)
}

impl Import {
    fn named(&mut self, id: &str, what: &str) -> String {
        self.count += 1;
        if id.is_empty() {
            format!("an unnamed {what} (the {} element drawn)", ordinal(self.count))
        } else {
            format!("`{id}`")
        }
    }

    fn lose(&mut self, named: &str, what: impl Into<String>) {
        let what = what.into();
        if !self.lost.iter().any(|(n, w)| n == named && *w == what) {
            self.lost.push((named.to_string(), what));
        }
    }

    fn group(&mut self, group: &usvg::Group, opacity: f32) {
        let opacity = opacity * group.opacity().get();
        if !group.id().is_empty()
            || group.clip_path().is_some()
            || group.mask().is_some()
            || !group.filters().is_empty()
        {
            // usvg puts a shape with a filter, clip or mask in a group of its own, without an id:
            // the shape is what the animator named.
            let shape = group.children().iter().find_map(|child| match child {
                usvg::Node::Path(p) if !p.id().is_empty() => Some(p.id()),
                _ => None,
            });
            let named = match (group.id(), shape) {
                ("", Some(id)) => format!("`{id}`"),
                ("", None) => "an unnamed group".to_string(),
                (id, _) => format!("`{id}`"),
            };
            if group.clip_path().is_some() {
                self.lose(&named, "a clip path, ignored (drawn unclipped)");
            }
            if group.mask().is_some() {
                self.lose(&named, "a mask, ignored (drawn unmasked)");
            }
            let filters: Vec<String> = group
                .filters()
                .iter()
                .filter(|f| !f.id().is_empty())
                .map(|f| format!("`{}`", f.id()))
                .collect();
            match filters.as_slice() {
                [] if group.filters().is_empty() => {}
                [] => self.lose(&named, "a filter, ignored"),
                [one] => self.lose(&named, format!("the filter {one}, ignored")),
                many => self.lose(&named, format!("the filters {}, ignored", many.join(", "))),
            }
        }
        for child in group.children() {
            match child {
                usvg::Node::Group(g) => self.group(g, opacity),
                usvg::Node::Path(p) => self.path(p, opacity),
                // Images and text are found in the XML (usvg drops them here without a trace).
                usvg::Node::Image(_) | usvg::Node::Text(_) => {}
            }
        }
    }

    fn path(&mut self, path: &usvg::Path, opacity: f32) {
        if !path.is_visible() {
            return;
        }
        let named = self.named(path.id(), "path");
        let order = self.count;
        let transform = path.abs_transform();
        let subpaths = self.flatten(path.data(), transform);
        // A transform that scales the shape scales its stroke's width by the square root of its area ratio.
        let area = f64::from((transform.sx * transform.sy - transform.kx * transform.ky).abs());
        let scale = area.sqrt() * self.placement.scale;
        let width_of = |stroke: &usvg::Stroke| f64::from(stroke.width().get()) * scale;
        let outline = path.stroke().map_or(0.0, |stroke| width_of(stroke) / 2.0);
        if let Some(fill) = path.fill()
            && let Some(color) = self.paint(&named, fill.paint(), fill.opacity().get() * opacity, "fill")
        {
            let even_odd = fill.rule() == usvg::FillRule::EvenOdd;
            if even_odd {
                self.lose(&named, "an even-odd fill, filled non-zero");
            }
            let closed: Vec<_> = subpaths.iter().filter(|(points, _)| points.len() >= 3).collect();
            // Subpaths apart from each other (two ears) fill alike together or each on its own.
            let holes = closed
                .iter()
                .enumerate()
                .any(|(i, (a, _))| closed[i + 1..].iter().any(|(b, _)| overlap::cuts_hole(a, b, even_odd)));
            if holes {
                self.lose(
                    &named,
                    format!(
                        "a fill of {} subpaths, each filled on its own (holes are not cut)",
                        closed.len()
                    ),
                );
            }
            for (points, _) in closed {
                self.drawing.fills.push(Fill {
                    points: points.clone(),
                    color,
                    span: self.span,
                });
                self.fill_elements.push(named.clone());
                self.fill_order.push((order, outline));
            }
        }
        if let Some(stroke) = path.stroke()
            && let Some(color) = self.paint(&named, stroke.paint(), stroke.opacity().get() * opacity, "stroke")
        {
            if stroke.dasharray().is_some() {
                self.lose(&named, "a dashed stroke, drawn solid");
            }
            // A join's shape shows only at a corner; flattened curves turn by a few degrees a vertex.
            if stroke.linejoin() != usvg::LineJoin::Round && subpaths.iter().any(|(p, closed)| has_corner(p, *closed)) {
                self.lose(&named, "joins that are not round, drawn round");
            }
            if stroke.linecap() != usvg::LineCap::Round && subpaths.iter().any(|(_, closed)| !closed) {
                self.lose(&named, "caps that are not round, drawn round");
            }
            let width = width_of(stroke);
            for (points, closed) in &subpaths {
                let min = if *closed { 3 } else { 2 };
                if points.len() < min {
                    continue;
                }
                self.drawing.strokes.push(Stroke {
                    points: points.clone(),
                    closed: *closed,
                    width,
                    color,
                    span: self.span,
                });
                self.stroke_elements.push(named.clone());
                self.stroke_order.push(order);
            }
        }
    }

    /// Each element whose fill lies over the ink of earlier elements, with theirs: the SVG paints it
    /// over them, a drawing puts every fill under every stroke. Only ink that runs into the paint deeper
    /// than the flattening's tolerance and the element's own outline (which covers its paint's edge in
    /// either order) counts; boxes are compared first, so that shapes apart cost little.
    fn covered_ink(&self) -> Vec<(String, Vec<String>)> {
        let strokes = &self.drawing.strokes;
        let lines: Vec<Bounds> = strokes.iter().map(|s| Bounds::of(&s.points)).collect();
        let mut out: Vec<(String, Vec<String>)> = Vec::new();
        for (f, fill) in self.drawing.fills.iter().enumerate() {
            let (order, outline) = self.fill_order[f];
            if fill.color.a <= 0.0 {
                continue;
            }
            let paint = Bounds::of(&fill.points);
            let margin = self.placement.tolerance + outline;
            let later = &self.fill_elements[f];
            for (s, stroke) in strokes.iter().enumerate() {
                // Strokes are in document order: the rest are the element's own or later.
                if self.stroke_order[s] >= order {
                    break;
                }
                if !lines[s].meets(&paint) {
                    continue;
                }
                let earlier = &self.stroke_elements[s];
                let known = out.iter().any(|(n, list)| n == later && list.contains(earlier));
                if known || overlap::depth(&stroke.points, stroke.closed, &fill.points) <= margin {
                    continue;
                }
                match out.iter_mut().find(|(n, _)| n == later) {
                    Some((_, list)) => list.push(earlier.clone()),
                    None => out.push((later.clone(), vec![earlier.clone()])),
                }
            }
        }
        out
    }

    /// A flat colour for a paint, with its opacity as alpha; gradients by their first stop's colour,
    /// patterns dropped (each said).
    fn paint(&mut self, named: &str, paint: &usvg::Paint, opacity: f32, what: &str) -> Option<Rgba> {
        let rgb = |c: usvg::Color, a: f32| Rgba {
            r: f32::from(c.red) / 255.0,
            g: f32::from(c.green) / 255.0,
            b: f32::from(c.blue) / 255.0,
            a: a.clamp(0.0, 1.0),
        };
        match paint {
            usvg::Paint::Color(c) => Some(rgb(*c, opacity)),
            usvg::Paint::LinearGradient(g) => self.gradient(named, g.stops(), opacity, what, rgb),
            usvg::Paint::RadialGradient(g) => self.gradient(named, g.stops(), opacity, what, rgb),
            usvg::Paint::Pattern(_) => {
                self.lose(named, format!("a pattern {what}, dropped"));
                None
            }
        }
    }

    fn gradient(
        &mut self,
        named: &str,
        stops: &[usvg::Stop],
        opacity: f32,
        what: &str,
        rgb: impl Fn(usvg::Color, f32) -> Rgba,
    ) -> Option<Rgba> {
        let first = stops.first()?;
        self.lose(named, format!("a gradient {what}, drawn in its first stop's colour"));
        Some(rgb(first.color(), opacity * first.opacity().get()))
    }

    /// The path's subpaths as polylines in the scene's pixels, each with whether it is closed. Curves
    /// are cut into as many equal-parameter pieces as Wang's formula asks for the tolerance.
    fn flatten(&self, data: &usvg::tiny_skia_path::Path, transform: usvg::Transform) -> Vec<(Vec<DVec2>, bool)> {
        let p = &self.placement;
        let map = |pt: usvg::tiny_skia_path::Point| {
            let mut pt = pt;
            transform.map_point(&mut pt);
            DVec2::new(f64::from(pt.x), f64::from(pt.y)) * p.scale + p.translate
        };
        let mut out: Vec<(Vec<DVec2>, bool)> = Vec::new();
        let mut current: Vec<DVec2> = Vec::new();
        let finish = |current: &mut Vec<DVec2>, closed: bool, out: &mut Vec<(Vec<DVec2>, bool)>| {
            let mut points = std::mem::take(current);
            points.dedup();
            if closed && points.len() > 1 && points.first() == points.last() {
                points.pop();
            }
            if !points.is_empty() {
                out.push((points, closed));
            }
        };
        for segment in data.segments() {
            use usvg::tiny_skia_path::PathSegment as S;
            match segment {
                S::MoveTo(a) => {
                    finish(&mut current, false, &mut out);
                    current.push(map(a));
                }
                S::LineTo(a) => current.push(map(a)),
                S::QuadTo(b, c) => {
                    let a = current.last().copied().unwrap_or_default();
                    let (b, c) = (map(b), map(c));
                    let n = pieces((a - 2.0 * b + c).length() * 0.25, p.tolerance);
                    for i in 1..=n {
                        let t = i as f64 / n as f64;
                        let u = 1.0 - t;
                        current.push(a * (u * u) + b * (2.0 * u * t) + c * (t * t));
                    }
                }
                S::CubicTo(b, c, d) => {
                    let a = current.last().copied().unwrap_or_default();
                    let (b, c, d) = (map(b), map(c), map(d));
                    let dd = (a - 2.0 * b + c).length().max((b - 2.0 * c + d).length());
                    let n = pieces(dd * 0.75, p.tolerance);
                    for i in 1..=n {
                        let t = i as f64 / n as f64;
                        let u = 1.0 - t;
                        current.push(a * (u * u * u) + b * (3.0 * u * u * t) + c * (3.0 * u * t * t) + d * (t * t * t));
                    }
                }
                S::Close => {
                    let start = current.first().copied();
                    finish(&mut current, true, &mut out);
                    // A segment after `Z` without a move starts at the closed subpath's start.
                    current.extend(start);
                }
            }
        }
        finish(&mut current, false, &mut out);
        // A lone point left after a close is not a subpath.
        out.retain(|(points, closed)| *closed || points.len() > 1);
        out
    }
}

/// Whether a polyline turns by more than 30° at some vertex.
fn has_corner(points: &[DVec2], closed: bool) -> bool {
    let n = points.len();
    let turns = |i: usize, j: usize, k: usize| {
        let (a, b) = (points[j] - points[i], points[k] - points[j]);
        a.length() > 0.0 && b.length() > 0.0 && a.normalize().dot(b.normalize()) < 30f64.to_radians().cos()
    };
    if closed && n >= 3 {
        (0..n).any(|j| turns((j + n - 1) % n, j, (j + 1) % n))
    } else {
        (1..n.saturating_sub(1)).any(|j| turns(j - 1, j, j + 1))
    }
}

/// Wang's formula: the pieces of a Bézier curve whose polyline stays within `tolerance`, given its
/// degree's bound (`d(d-1)/8 · max |second difference|`).
fn pieces(bound: f64, tolerance: f64) -> usize {
    let n = (bound / tolerance).sqrt().ceil();
    if n.is_finite() { (n as usize).clamp(1, 4096) } else { 1 }
}

fn ordinal(n: usize) -> String {
    let suffix = match (n % 10, n % 100) {
        (1, 11) | (2, 12) | (3, 13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wangs_formula_keeps_a_quarter_circle_within_the_tolerance() {
        // A cubic quarter circle of radius 100, flattened: every polyline vertex lies on the curve
        // and every chord's midpoint within the tolerance of the circle.
        let k = 0.552_284_75 * 100.0;
        let (a, b, c, d) = (
            DVec2::new(100.0, 0.0),
            DVec2::new(100.0, k),
            DVec2::new(k, 100.0),
            DVec2::new(0.0, 100.0),
        );
        let dd = (a - 2.0 * b + c).length().max((b - 2.0 * c + d).length());
        for tolerance in [0.05, 0.25, 1.0] {
            let n = pieces(dd * 0.75, tolerance);
            let at = |t: f64| {
                let u = 1.0 - t;
                a * (u * u * u) + b * (3.0 * u * u * t) + c * (3.0 * u * t * t) + d * (t * t * t)
            };
            for i in 0..n {
                let (t0, t1) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
                let mid_curve = at((t0 + t1) / 2.0);
                let mid_chord = (at(t0) + at(t1)) / 2.0;
                assert!(
                    (mid_curve - mid_chord).length() <= tolerance,
                    "tolerance {tolerance}, piece {i} of {n}"
                );
            }
            // And no more pieces than about twice what is needed.
            assert!(
                n <= 2 * pieces(dd * 0.75 * 0.25, tolerance) + 2,
                "{n} pieces for {tolerance}"
            );
        }
    }

    #[test]
    fn layer_ids_become_names() {
        assert_eq!(identifier("arm_up"), ("arm_up".to_string(), false));
        assert_eq!(identifier("arm-up 2"), ("arm_up_2".to_string(), true));
        assert_eq!(identifier("2up"), ("_2up".to_string(), true));
    }
}
