//! Binding cels to skeletons: every key drawing of a bound cel densified and converted to relative
//! coordinates once, here; the reference skeletons checked, and the poses that mirror them warned about.

use super::Resolver;
use super::sequence::CelKey;
use super::shared::{BoundDrawing, identity};
use super::skeleton::{Skeletons, describe_shape};
use super::timeline::{Event, Expanded};
use crate::diag::{Diagnostic, Span};
use crate::geom::rubber::{RubberSheet, relative};
use crate::geom::{densify, total_length};
use crate::model::{Bound, Control, Drawing, Key, MAX_BOUND_POINTS, PieceShape, Rel, Skeleton};
use crate::syntax::{CelAst, Spanned};
use std::collections::HashMap;
use std::sync::Arc;

/// Resolved skeletons and control sequences by name (`None`: had errors, already reported).
pub(super) struct Rigs<'a> {
    pub skeletons: &'a Skeletons,
    pub controls: &'a HashMap<String, Option<Arc<Control>>>,
}

/// How a cel is tied to skeletons, as binding found it.
pub(super) enum Binding {
    /// No skeleton and no control sequence: the keys in-between as drawn.
    Unbound,
    /// Bound to reference skeletons and driven by no control sequence: shown on the in-between of its
    /// keys' reference skeletons.
    Skeletons,
    /// Bound and driven by a control sequence: shown on its pose at each frame.
    Controlled(Arc<Control>),
}

/// A shape every skeleton of a cel must match, with how messages describe it and where it is written.
struct Standard {
    shape: Vec<PieceShape>,
    /// "the control sequence `walk` poses", "the cel's skeleton `rest` has", …
    what: String,
    span: Span,
}

/// What a cel's own `skeleton` and `control` give its keys.
struct CelRig<'c> {
    /// The cel's `skeleton`, as written.
    skeleton: Option<&'c Spanned<String>>,
    control: Option<Arc<Control>>,
    /// The reference skeleton of every key that names none: the cel's `skeleton`, else its control
    /// sequence's first pose.
    reference: Option<Arc<Skeleton>>,
    /// What every skeleton of the cel must match: the control sequence's poses, else the cel's
    /// skeleton, else the first key's own (set when binding meets it).
    standard: Option<Standard>,
}

impl CelRig<'_> {
    /// How messages name the reference skeleton of a key, and where it is written.
    fn named(&self, event: &Event<CelKey>) -> (String, Span) {
        let named = event.payload.skeleton.as_ref().or(self.skeleton);
        match (named, &self.control) {
            (Some(n), _) => (format!("the reference skeleton `{}`", n.value), n.span),
            (None, Some(c)) => (
                format!("`{}`'s first pose (the cel's reference)", c.name),
                c.keys[0].span,
            ),
            (None, None) => (String::from("the reference skeleton"), event.placed),
        }
    }
}

impl Resolver {
    /// Binds a cel's keys to their reference skeletons: every key drawing (and every resampled pair)
    /// converted to relative coordinates once. `None` when there are errors (reported).
    pub(super) fn bind(
        &mut self,
        cel: &CelAst,
        timeline: &Expanded<CelKey>,
        rigs: &Rigs,
        keys: &mut [Key],
    ) -> Option<Binding> {
        let cel_skeleton = self.single(&cel.skeletons, "the cel's `skeleton`").cloned();
        let control_name = self.single(&cel.controls, "the cel's `control`").cloned();
        let keyed = timeline.keys.iter().any(|k| k.payload.skeleton.is_some());
        if cel_skeleton.is_none() && control_name.is_none() && !keyed {
            return Some(Binding::Unbound);
        }
        // Errors about a key's `skeleton` are reported once per statement, however often it is played.
        let mut reported: Vec<Span> = Vec::new();
        let (mut rig, mut ok) = self.cel_rig(cel, cel_skeleton.as_ref(), control_name.as_ref(), rigs, &mut reported)?;
        let mut any_inside = false;
        // The reference skeletons the cel's drawings are converted on: what a control pose's sides must
        // agree with. Each with how messages name it and where.
        let mut references: Vec<(Arc<Skeleton>, String, Span)> = Vec::new();
        for (key, event) in keys.iter_mut().zip(&timeline.keys) {
            let Some(own) = self.key_reference(&mut rig, event, timeline, rigs, &mut reported) else {
                ok = false;
                continue;
            };
            if !references.iter().any(|(r, _, _)| Arc::ptr_eq(r, &own)) {
                let (what, span) = rig.named(event);
                references.push((own.clone(), what, span));
            }
            any_inside |= self.bind_key(key, own);
        }
        if !ok {
            return None;
        }
        if let Some(c) = &rig.control {
            self.mirroring_poses(c, &references);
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
        Some(rig.control.map_or(Binding::Skeletons, Binding::Controlled))
    }

    /// The cel's own `skeleton` and `control` looked up and checked against each other (`None` when
    /// either has errors, reported), with whether its reference skeleton can carry relative
    /// coordinates (reported when not).
    fn cel_rig<'c>(
        &mut self,
        cel: &CelAst,
        skeleton: Option<&'c Spanned<String>>,
        control_name: Option<&Spanned<String>>,
        rigs: &Rigs,
        reported: &mut Vec<Span>,
    ) -> Option<(CelRig<'c>, bool)> {
        let mut ok = true;
        let reference = match skeleton {
            Some(n) => {
                let r = self.skeleton_named(n, rigs, reported);
                ok &= r.is_some();
                r
            }
            None => None,
        };
        let control = match control_name {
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
        let standard = match (&control, control_name, skeleton) {
            (Some(c), Some(cn), _) => Some(Standard {
                shape: c.keys[0].pose.shape(),
                what: format!("the control sequence `{}` poses", cn.value),
                span: cn.span,
            }),
            (_, _, Some(sn)) => reference.as_ref().map(|r| Standard {
                shape: r.shape(),
                what: format!("the cel's skeleton `{}` has", sn.value),
                span: sn.span,
            }),
            _ => None,
        };
        if let (Some(r), Some(standard), Some(sn)) = (&reference, &standard, skeleton)
            && r.shape() != standard.shape
        {
            self.unlike(sn, r, standard)
                .label("not compatible with the cel's control sequence")
                .related_to(standard.span, "the control sequence");
            return None;
        }
        // Without `skeleton`, the reference is the control sequence's first pose.
        let reference = reference.or_else(|| control.as_ref().map(|c| c.keys[0].pose.clone()));
        let convertible = match &reference {
            Some(r) => {
                let span = skeleton.or(control_name).map_or(cel.name.span, |n| n.span);
                self.convertible(r, span)
            }
            None => true,
        };
        let rig = CelRig {
            skeleton,
            control,
            reference,
            standard,
        };
        Some((rig, convertible))
    }

    /// The reference skeleton of one key: its own `skeleton`, else the cel's. `None` when it has none
    /// or its own has errors (reported once per place).
    fn key_reference(
        &mut self,
        rig: &mut CelRig,
        event: &Event<CelKey>,
        timeline: &Expanded<CelKey>,
        rigs: &Rigs,
        reported: &mut Vec<Span>,
    ) -> Option<Arc<Skeleton>> {
        match &event.payload.skeleton {
            Some(n) => self.own_reference(n, &mut rig.standard, rigs, reported),
            None if rig.reference.is_some() => rig.reference.clone(),
            None => {
                self.no_reference(event, timeline, reported);
                None
            }
        }
    }

    /// A key's own `skeleton`: matching the cel's standard shape (or setting it, for the first key
    /// when the cel has none) and able to carry relative coordinates; `None` when not (reported once
    /// per statement).
    fn own_reference(
        &mut self,
        name: &Spanned<String>,
        standard: &mut Option<Standard>,
        rigs: &Rigs,
        reported: &mut Vec<Span>,
    ) -> Option<Arc<Skeleton>> {
        let s = self.skeleton_named(name, rigs, reported)?;
        match standard {
            Some(standard) if s.shape() != standard.shape => {
                if !reported.contains(&name.span) {
                    reported.push(name.span);
                    self.unlike(name, &s, standard)
                        .label("the skeletons of a cel must match node for node")
                        .related_to(standard.span, "the skeleton it must match");
                }
                return None;
            }
            Some(_) => {}
            None => {
                *standard = Some(Standard {
                    shape: s.shape(),
                    what: format!("the first key's skeleton `{}` has", name.value),
                    span: name.span,
                })
            }
        }
        if !reported.contains(&name.span) && !self.convertible(&s, name.span) {
            reported.push(name.span);
            return None;
        }
        Some(s)
    }

    /// "The skeleton `NAME` has … but (the standard) …", at the name.
    fn unlike(&mut self, name: &Spanned<String>, skeleton: &Skeleton, standard: &Standard) -> &mut Diagnostic {
        self.error(
            name.span,
            format!(
                "the skeleton `{}` has {} but {} {}",
                name.value,
                describe_shape(&skeleton.shape()),
                standard.what,
                describe_shape(&standard.shape)
            ),
        )
    }

    /// Reports a key without a reference skeleton in a cel whose other keys are bound, once per place.
    fn no_reference(&mut self, event: &Event<CelKey>, timeline: &Expanded<CelKey>, reported: &mut Vec<Span>) {
        if reported.contains(&event.placed) {
            return;
        }
        reported.push(event.placed);
        let first = timeline
            .keys
            .iter()
            .find_map(|k| k.payload.skeleton.as_ref().map(|s| s.span));
        let d = self
            .error(event.placed, "this key has no reference skeleton")
            .label("other keys of the cel are bound to skeletons")
            .hint("give the cel one: `cel name skeleton rest_pose { ... }`, or the key: `key F drawing skeleton rest_pose`");
        if let Some(f) = first {
            d.related.push((f, "this key is bound".into()));
        }
    }

    /// Binds a key to its reference skeleton: its drawing densified and converted to relative
    /// coordinates, once however many cels show it. Whether any of its points lies inside.
    fn bind_key(&mut self, key: &mut Key, reference: Arc<Skeleton>) -> bool {
        // Rubber-sheet mapping moves points, so long straight segments are split first: then lines
        // bend with the skeleton instead of cutting across its bends. Once per key, here; the
        // intervals split their corresponded pairs alike (`Resolver::intervals`).
        let drawn = key.pose.drawing.clone();
        let bound = self
            .shared
            .bindings
            .entry((identity(&drawn), identity(&reference)))
            .or_insert_with(|| {
                let drawing = Arc::new(densify(&drawn, bind_step(&drawn, &reference)));
                let rel = relative(&drawing, &reference);
                BoundDrawing {
                    inside: rel.iter().any(|r| matches!(r, Rel::Inside { .. })),
                    _keep: (drawn.clone(), reference.clone()),
                    drawing,
                    rel: Arc::new(rel),
                }
            });
        key.pose.drawing = bound.drawing.clone();
        key.bound = Some(Bound {
            reference,
            rel: bound.rel.clone(),
        });
        bound.inside
    }

    /// Warns at each pose of a control sequence that mirrors the drawings converted on one of the
    /// `references`: a boundary on the other side of the core (`plus` and `minus` swapped, most likely).
    /// Once per control frame, however many cels the sequence drives; a pose shown at several control
    /// frames (named, or held) once, at the first.
    fn mirroring_poses(&mut self, control: &Control, references: &[(Arc<Skeleton>, String, Span)]) {
        for (k, key) in control.keys.iter().enumerate() {
            if self.mirrored.contains(&key.span) || control.keys[..k].iter().any(|e| Arc::ptr_eq(&e.pose, &key.pose)) {
                continue;
            }
            let Some((flipped, what, at)) = references.iter().find_map(|(r, what, at)| {
                Some((key.pose.flipped_boundaries(r), what, *at)).filter(|f| !f.0.is_empty())
            }) else {
                continue;
            };
            self.mirrored.insert(key.span);
            let (piece, plus, minus) = flipped[0];
            let piece = if key.pose.pieces.len() > 1 {
                format!(" in piece {}", piece + 1)
            } else {
                String::new()
            };
            let (message, label) = match (plus, minus) {
                (true, true) => (
                    format!(
                        "this pose has `plus` and `minus` swapped{piece}: each lies on the other side of its core than in {what}"
                    ),
                    "the drawing is mirrored across the core here".to_string(),
                ),
                _ => {
                    let side = if plus { "plus" } else { "minus" };
                    (
                        format!(
                            "the `{side}` boundary of this pose{piece} lies on the other side of its core than in {what}"
                        ),
                        format!("the drawing on the `{side}` side is mirrored across the core here"),
                    )
                }
            };
            self.diags.push(
                Diagnostic::warning(key.span, message)
                    .with_label(label)
                    .with_related(at, "drawings are converted to relative coordinates on this skeleton")
                    .with_hint("`plus`, written first, is the W = +1 boundary: keep each boundary on the same side of the core as in the reference skeleton"),
            );
        }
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
}

/// The longest segment binding leaves in a drawing bound to `reference`: an eighth of its shortest
/// bone, at least a pixel, and never more than a million points per drawing (a longer drawing gets
/// proportionally longer pieces).
pub(super) fn bind_step(drawing: &Drawing, reference: &Skeleton) -> f64 {
    (reference.shortest_bone() / 8.0)
        .max(1.0)
        .max(total_length(drawing) / MAX_BOUND_POINTS as f64)
}
