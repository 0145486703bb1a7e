//! Drawings: pens, strokes, fills and `use` of other drawings, resolved once each (memoised), cycles
//! reported.

use super::Resolver;
use super::artwork::Imported;
use super::names::Defs;
use crate::model::{Drawing, Fill, MAX_DRAWING_POINTS, MAX_SCENE_POINTS, Rgba, Stroke};
use crate::syntax::{ArtworkAst, DrawingAst, DrawingStmt, FillAst, Spanned, StrokeAst};
use glam::DVec2;
use std::sync::Arc;

impl Resolver {
    /// What importing a drawing's artwork gave, keyed as `artwork::import_all` keyed it: `None` when
    /// the drawing has no artwork or none was imported (a scene checked without its files).
    pub(super) fn import_of(&self, ast: &DrawingAst) -> Option<&Option<Imported>> {
        let art = ast.artwork.as_ref()?;
        self.imports.get(&(ast.span, art.layer.clone().unwrap_or_default()))
    }

    /// Every drawing resolved, used or not, so errors show up while it is being drawn; in the order
    /// they are written.
    pub(super) fn drawings(&mut self, defs: &mut Defs) {
        let mut names: Vec<&str> = defs.drawings.keys().copied().collect();
        names.sort_by_key(|n| defs.drawings[n].0.span.start);
        for name in &names {
            let mut stack = Vec::new();
            self.drawing(defs, name, &mut stack);
        }
    }

    /// Resolves a drawing (and the drawings it uses), memoised; `None` if it has errors.
    pub(super) fn drawing(&mut self, defs: &mut Defs, name: &str, stack: &mut Vec<String>) -> Option<Arc<Drawing>> {
        let (ast, done) = defs.drawings.get(name)?;
        if let Some(d) = done {
            return d.clone();
        }
        let ast: &DrawingAst = ast;
        if let Some(art) = &ast.artwork {
            let imported = self.artwork_drawing(ast, art);
            defs.drawings.get_mut(name).expect("looked up above").1 = Some(imported.clone());
            return imported;
        }
        stack.push(name.to_string());
        let mut out = Drawing::default();
        let mut ok = true;
        let mut pen = Pen {
            width: 1.0,
            color: Rgba::BLACK,
        };
        for stmt in &ast.stmts {
            ok &= match stmt {
                DrawingStmt::Pen { widths, colors, .. } => self.pen(widths, colors, &mut pen),
                DrawingStmt::Stroke(s) => self.stroke(s, &pen, &mut out),
                DrawingStmt::Fill(f) => self.fill(f, &pen, &mut out),
                DrawingStmt::Use {
                    name: used, translate, ..
                } => self.use_drawing(defs, name, used, translate.as_ref(), stack, &mut out),
            };
        }
        stack.pop();
        let ok = ok && self.within_limits(ast, name, &out);
        let result = ok.then(|| Arc::new(out));
        if let Some(entry) = defs.drawings.get_mut(name) {
            entry.1 = Some(result.clone());
        }
        result
    }

    /// A drawing from SVG artwork: what importing it gave (`None`: the import failed and was
    /// reported), or an error when the scene has no file for the artwork to be read beside.
    fn artwork_drawing(&mut self, ast: &DrawingAst, art: &ArtworkAst) -> Option<Arc<Drawing>> {
        match self.import_of(ast) {
            Some(imported) => imported.as_ref().map(|i| i.drawing.clone()),
            None => {
                self.error(art.path.span, "artwork is read only from a scene saved as a file")
                    .label("this file is not read")
                    .hint("save the scene and check it as a file: paths are relative to it");
                None
            }
        }
    }

    /// `pen`: the width and colour of the strokes and fills after it; false when one is wrong (reported).
    fn pen(&mut self, widths: &[Spanned<f64>], colors: &[Spanned<String>], pen: &mut Pen) -> bool {
        let mut ok = true;
        if let Some(w) = self.single(widths, "the pen's `width`") {
            match self.width(&w.clone()) {
                Some(w) => pen.width = w,
                None => ok = false,
            }
        }
        if let Some(c) = self.single(colors, "the pen's `color`").cloned() {
            match self.color(&c) {
                Some(c) => pen.color = c,
                None => ok = false,
            }
        }
        ok
    }

    /// A stroke, in the pen's width and colour unless it names its own; false when it has errors
    /// (reported).
    fn stroke(&mut self, s: &StrokeAst, pen: &Pen, out: &mut Drawing) -> bool {
        let mut ok = true;
        let min = if s.closed { 3 } else { 2 };
        if s.points.len() < min {
            let kind = if s.closed { "a closed stroke" } else { "a stroke" };
            self.error(s.span, format!("{kind} needs at least {min} points"))
                .label(points_here(s.points.len()));
            ok = false;
        }
        let width = match self.single(&s.widths, "the stroke's `width`").cloned() {
            Some(w) => self.width(&w),
            None => Some(pen.width),
        };
        let color = match self.single(&s.colors, "the stroke's `color`").cloned() {
            Some(c) => self.color(&c),
            None => Some(pen.color),
        };
        match (width, color) {
            (Some(width), Some(color)) => out.strokes.push(Stroke {
                points: s.points.iter().map(|p| p.value).collect(),
                closed: s.closed,
                width,
                color,
                span: s.span,
            }),
            _ => ok = false,
        }
        ok
    }

    /// A fill, in the pen's colour unless it names its own; false when it has errors (reported).
    fn fill(&mut self, f: &FillAst, pen: &Pen, out: &mut Drawing) -> bool {
        let mut ok = true;
        if f.points.len() < 3 {
            self.error(f.span, "a fill needs at least 3 points")
                .label(points_here(f.points.len()));
            ok = false;
        }
        let color = match &f.color {
            Some(c) => self.color(c),
            None => Some(pen.color),
        };
        match color {
            Some(color) => out.fills.push(Fill {
                points: f.points.iter().map(|p| p.value).collect(),
                color,
                span: f.span,
            }),
            None => ok = false,
        }
        ok
    }

    /// `use` of another drawing in the drawing `name`: its strokes and fills spliced in, moved by
    /// `translate`; false when it has errors (reported): a cycle, an unknown name, too many points.
    fn use_drawing(
        &mut self,
        defs: &mut Defs,
        name: &str,
        used: &Spanned<String>,
        translate: Option<&Spanned<DVec2>>,
        stack: &mut Vec<String>,
        out: &mut Drawing,
    ) -> bool {
        if stack.contains(&used.value) {
            let cycle = stack.join("` → `");
            self.error(used.span, format!("the drawing `{}` uses itself", used.value))
                .label(format!("`{cycle}` → `{}`", used.value));
            return false;
        }
        if !defs.drawings.contains_key(used.value.as_str()) {
            self.unknown(used, "drawing", defs.drawings.keys().copied());
            return false;
        }
        match self.drawing(defs, &used.value, stack) {
            Some(d) if out.points().count() + d.points().count() > MAX_DRAWING_POINTS => {
                let total = out.points().count() + d.points().count();
                self.error(
                    used.span,
                    format!(
                        "this `use` makes `{name}` hold {total} points, more than a drawing may ({MAX_DRAWING_POINTS})"
                    ),
                )
                .label(format!("`{}` has {} points", used.value, d.points().count()));
                false
            }
            Some(d) => {
                let offset = translate.map_or(DVec2::ZERO, |t| t.value);
                out.strokes.extend(d.strokes.iter().map(|s| Stroke {
                    points: s.points.iter().map(|p| *p + offset).collect(),
                    ..s.clone()
                }));
                out.fills.extend(d.fills.iter().map(|f| Fill {
                    points: f.points.iter().map(|p| *p + offset).collect(),
                    ..f.clone()
                }));
                true
            }
            None => false,
        }
    }

    /// Whether a drawing free of errors stays within the limits: its own points, and the scene's, which
    /// it is counted into (reported when not).
    fn within_limits(&mut self, ast: &DrawingAst, name: &str, out: &Drawing) -> bool {
        let written = out.points().count();
        if written > MAX_DRAWING_POINTS {
            // Points written out in the file (or imported) count as much as points spliced in by `use`.
            self.error(
                ast.name.span,
                format!("the drawing `{name}` holds {written} points, more than a drawing may ({MAX_DRAWING_POINTS})"),
            )
            .label("this drawing passes the limit")
            .hint("split it into several drawings on several cels, or simplify its strokes");
            return false;
        }
        self.drawing_points += written;
        if self.drawing_points > MAX_SCENE_POINTS {
            self.error(
                ast.name.span,
                format!("with `{name}` the scene's drawings hold more than {MAX_SCENE_POINTS} points"),
            )
            .label("this drawing passes the limit")
            .hint("a drawing reused with `use` is counted each time it is spliced in");
            return false;
        }
        true
    }
}

/// The width and colour a drawing's strokes and fills take when they name none: the last `pen`'s.
struct Pen {
    width: f64,
    color: Rgba,
}

/// "1 point here", "2 points here".
fn points_here(n: usize) -> String {
    format!("{n} point{} here", if n == 1 { "" } else { "s" })
}
