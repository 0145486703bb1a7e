//! Names: definitions of drawings and sequences, unknown names (with a suggestion), and what is
//! defined but never used.

use super::Resolver;
use crate::diag::{Diagnostic, Span, edit_distance};
use crate::model::Drawing;
use crate::syntax::{
    CelAst, ControlAst, ControlKeyAst, DrawingAst, DrawingStmt, PoseAst, SequenceAst, SkeletonAst, Spanned,
    TimelineStmt,
};
use std::collections::HashMap;
use std::sync::Arc;

pub(super) type DrawingSlot<'a> = (&'a DrawingAst, Option<Option<Arc<Drawing>>>);

pub(super) struct Defs<'a> {
    pub drawings: HashMap<&'a str, DrawingSlot<'a>>,
    pub sequences: HashMap<&'a str, &'a SequenceAst>,
}

impl Resolver {
    /// The one "defined twice" error of every kind of name: at the second definition, pointing at the
    /// first (which is the one that counts).
    pub(super) fn defined_twice(&mut self, kind: &str, name: &Spanned<String>, first: Span) {
        self.error(name.span, format!("the {kind} `{}` is defined twice", name.value))
            .label("second definition")
            .related_to(first, "first definition");
    }

    /// Drawings and sequences by name (a second definition reported); [`Resolver::drawings`] resolves
    /// the drawings.
    pub(super) fn definitions<'a>(&mut self, drawings: &[&'a DrawingAst], sequences: &[&'a SequenceAst]) -> Defs<'a> {
        let mut defs = Defs {
            drawings: HashMap::new(),
            sequences: HashMap::new(),
        };
        for d in drawings {
            if let Some((prev, _)) = defs.drawings.get(d.name.value.as_str()) {
                let first = prev.name.span;
                self.defined_twice("drawing", &d.name, first);
            } else {
                defs.drawings.insert(&d.name.value, (d, None));
            }
        }
        for s in sequences {
            if let Some(prev) = defs.sequences.get(s.name.value.as_str()) {
                let first = prev.name.span;
                self.defined_twice("sequence", &s.name, first);
            } else {
                defs.sequences.insert(&s.name.value, s);
            }
        }
        defs
    }

    pub(super) fn unused(
        &mut self,
        drawings: &[&DrawingAst],
        sequences: &[&SequenceAst],
        cels: &[&CelAst],
        defs: &Defs,
    ) {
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
            let mapped = c.lipsyncs.iter().flat_map(|l| &l.map).map(|(_, d)| d.value.clone());
            used_drawings.extend(mapped);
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

    pub(super) fn unknown<'n>(&mut self, name: &Spanned<String>, what: &str, known: impl Iterator<Item = &'n str>) {
        if self.lost.hides(what) {
            // A file that could not be read (reported) may have defined it.
            return;
        }
        let mut known: Vec<&str> = known.collect();
        known.sort();
        let close = known
            .iter()
            .copied()
            .filter(|k| edit_distance(k, &name.value) <= 2)
            .min_by_key(|k| edit_distance(k, &name.value));
        let renamed = self.renamed.get(&name.value).filter(|_| what == "drawing").cloned();
        let d = self
            .error(name.span, format!("there is no {what} named `{}`", name.value))
            .label(format!("unknown {what}"));
        if let Some(label) = renamed {
            d.hints.push(format!(
                "`{}` is the id of the SVG layer labelled `{label}`, and a layer's drawing takes its label's name: write `{label}`",
                name.value
            ));
        } else if let Some(c) = close {
            d.hints.push(format!("did you mean `{c}`?"));
        } else if known.is_empty() {
            d.hints.push(format!("the scene defines no {what}s"));
        } else {
            let list: Vec<String> = known.iter().take(8).map(|k| format!("`{k}`")).collect();
            d.hints.push(format!("the {what}s are {}", list.join(", ")));
        }
    }

    pub(super) fn unused_rigs(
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
            used_skeletons.extend(c.motion.iter().map(|m| m.skeleton.value.as_str()));
            for stmt in &c.stmts {
                if let TimelineStmt::Key(ControlKeyAst {
                    pose: PoseAst::Named(n),
                    ..
                }) = stmt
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
}
