//! Binding cels to skeletons: every key drawing of a bound cel densified and converted to relative
//! coordinates once, here; the reference skeletons checked, and the poses that mirror them warned about.

use super::Resolver;
use super::sequence::CelKey;
use super::shared::{BoundDrawing, identity};
use super::skeleton::{Skeletons, describe_shape};
use super::timeline::Expanded;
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

impl Resolver {
    /// Binds a cel's keys to their reference skeletons: every key drawing (and every resampled pair)
    /// converted to relative coordinates once. `None` when there are errors (reported).
    pub(super) fn bind(
        &mut self,
        cel: &CelAst,
        timeline: &Expanded<CelKey>,
        rigs: &Rigs,
        keys: &mut [Key],
    ) -> Option<Option<Arc<Control>>> {
        let cel_skeleton = self.single(&cel.skeletons, "the cel's `skeleton`").cloned();
        let control_name = self.single(&cel.controls, "the cel's `control`").cloned();
        let keyed = timeline.keys.iter().any(|k| k.payload.skeleton.is_some());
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
        let mut standard: Option<(Vec<PieceShape>, String, Span)> = match (&control, &control_name, &cel_skeleton) {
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
        if let (Some(r), Some((shape, what, span)), Some(sn)) = (&reference, &standard, &cel_skeleton)
            && r.shape() != *shape
        {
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
        // The reference skeletons the cel's drawings are converted on: what a control pose's sides must
        // agree with. Each with how messages name it and where.
        let mut references: Vec<(Arc<Skeleton>, String, Span)> = Vec::new();
        for (key, event) in keys.iter_mut().zip(&timeline.keys) {
            let own = match &event.payload.skeleton {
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
                ok = false;
                continue;
            };
            // Rubber-sheet mapping moves points, so long straight segments are split first: then lines
            // bend with the skeleton instead of cutting across its bends. Once per key, here; the
            // intervals split their corresponded pairs alike (`Resolver::cel`).
            let drawn = key.pose.drawing.clone();
            let binding = self
                .shared
                .bindings
                .entry((identity(&drawn), identity(&own)))
                .or_insert_with(|| {
                    let drawing = Arc::new(densify(&drawn, bind_step(&drawn, &own)));
                    let rel = relative(&drawing, &own);
                    BoundDrawing {
                        inside: rel.iter().any(|r| matches!(r, Rel::Inside { .. })),
                        _keep: (drawn.clone(), own.clone()),
                        drawing,
                        rel: Arc::new(rel),
                    }
                });
            key.pose.drawing = binding.drawing.clone();
            let (rel, inside) = (binding.rel.clone(), binding.inside);
            if !references.iter().any(|(r, _, _)| Arc::ptr_eq(r, &own)) {
                let named = event.payload.skeleton.as_ref().or(cel_skeleton.as_ref());
                let (what, span) = match (named, &control) {
                    (Some(n), _) => (format!("the reference skeleton `{}`", n.value), n.span),
                    (None, Some(c)) => (
                        format!("`{}`'s first pose (the cel's reference)", c.name),
                        c.keys[0].span,
                    ),
                    (None, None) => (String::from("the reference skeleton"), event.placed),
                };
                references.push((own.clone(), what, span));
            }
            any_inside |= inside;
            key.bound = Some(Bound { reference: own, rel });
        }
        if !ok {
            return None;
        }
        if let Some(c) = &control {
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
        Some(control)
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
