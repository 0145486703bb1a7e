//! Skeletons, control sequences and the binding of cels to them: every key drawing of a bound cel
//! converted to relative coordinates once, here.

use super::Resolver;
use super::camera::CameraKeys;
use super::cel::CelKey;
use super::timeline::{Expanded, KeyKind, Wording};
use crate::diag::{Diagnostic, Span};
use crate::geom::rubber::{RubberSheet, relative};
use crate::geom::{densify, total_length};
use crate::model::{
    Attach, Bound, CameraKey, Control, ControlCamera, ControlKey, Drawing, Key, MAX_BOUND_POINTS, Piece, PieceShape,
    Rel, Skeleton,
};
use crate::syntax::{CelAst, ControlAst, ControlKeyAst, NodeRef, PieceAst, PoseAst, SkeletonAst, Spanned};
use glam::DVec2;
use std::collections::HashMap;
use std::sync::Arc;

/// What resolving computes once and every cel that needs it shares, keyed by the identity of the
/// drawings and skeletons it was computed from (the `Arc`s kept in the value, so an address is never
/// reused while the entry lives).
#[derive(Default)]
pub(super) struct Shared {
    /// (drawing, reference skeleton) → the drawing densified for binding and its relative coordinates.
    bindings: HashMap<(usize, usize), Binding>,
    /// (drawing from, drawing to, their reference skeletons or 0) → the corresponded, densified pair and
    /// its relative coordinates.
    pub(super) pairs: HashMap<(usize, usize, usize, usize), Pair>,
}

struct Binding {
    _keep: (Arc<Drawing>, Arc<Skeleton>),
    drawing: Arc<Drawing>,
    rel: Arc<Vec<Rel>>,
    inside: bool,
}

/// A corresponded pair of key drawings, as [`crate::model::Interval`] holds it.
pub(super) struct Pair {
    pub(super) _keep: (Arc<Drawing>, Arc<Drawing>),
    pub(super) from: Arc<Drawing>,
    pub(super) to: Arc<Drawing>,
    pub(super) bound: Option<(Bound, Bound)>,
}

/// The identity of an `Arc` as a map key.
pub(super) fn identity<T>(a: &Arc<T>) -> usize {
    Arc::as_ptr(a) as usize
}

/// A control frame's pose: `None` when it had errors (reported).
pub(super) type Pose = Option<Arc<Skeleton>>;

/// Resolved skeletons and control sequences by name (`None`: had errors, already reported).
pub(super) struct Rigs<'a> {
    pub skeletons: &'a HashMap<String, (Span, Option<Arc<Skeleton>>)>,
    pub controls: &'a HashMap<String, Option<Arc<Control>>>,
}

/// A control sequence's timeline: poses named or written in place, all of the first pose's shape.
pub(super) struct ControlKeys<'a> {
    pub name: &'a str,
    pub skeletons: &'a HashMap<String, (Span, Option<Arc<Skeleton>>)>,
    /// The first good pose's shape and where it was written.
    pub first: Option<(Vec<PieceShape>, Span)>,
}

impl KeyKind for ControlKeys<'_> {
    type Ast = ControlKeyAst;
    type Payload = Pose;
    const WORDING: Wording = Wording {
        key: "control frame",
        previous: "the previous one",
        order_label: "control frames must be in increasing frame order",
        previous_named: "the previous control frame",
        law: "the control frame's law",
        hold_needs: "a control frame",
        hold_hint: None,
    };

    fn key(&mut self, r: &mut Resolver, k: &ControlKeyAst) -> (Pose, bool) {
        let skeleton = match &k.pose {
            PoseAst::Named(name) => match self.skeletons.get(&name.value) {
                Some((_, resolved)) => resolved.clone(),
                None => {
                    r.unknown(name, "skeleton", self.skeletons.keys().map(String::as_str));
                    None
                }
            },
            PoseAst::Inline { span, pieces } => r
                .pieces(pieces, *span, &format!("this pose of `{}`", self.name))
                .map(Arc::new),
        };
        let Some(sk) = skeleton else { return (None, false) };
        match &self.first {
            Some((shape, first)) if *shape != sk.shape() => {
                r.error(
                    k.span,
                    format!(
                        "this pose has {} but the first pose of `{}` has {}",
                        describe_shape(&sk.shape()),
                        self.name,
                        describe_shape(shape)
                    ),
                )
                .label("poses of a control sequence must match node for node")
                .related_to(*first, "the first pose");
                (Some(sk), false)
            }
            Some(_) => (Some(sk), true),
            None => {
                self.first = Some((sk.shape(), k.span));
                (Some(sk), true)
            }
        }
    }

    /// Unreachable from the grammar, which has no `play` in control sequences.
    fn play(&mut self, _: &mut Resolver, _: &Spanned<String>) -> Option<Expanded<Pose>> {
        None
    }
}

/// A control sequence's frames and its camera's keys, each `None` when it had errors (reported); the
/// camera `None` when there is none.
pub(super) type ControlTimeline = (Option<Expanded<Pose>>, Option<Option<Expanded<CameraKey>>>);

impl Resolver {
    /// Skeletons by name (a second definition reported), each checked.
    pub(super) fn skeletons(&mut self, asts: &[&SkeletonAst]) -> HashMap<String, (Span, Option<Arc<Skeleton>>)> {
        let mut skeletons: HashMap<String, (Span, Option<Arc<Skeleton>>)> = HashMap::new();
        for k in asts {
            if let Some((prev, _)) = skeletons.get(&k.name.value) {
                let first = *prev;
                self.defined_twice("skeleton", &k.name, first);
                continue;
            }
            let resolved = self.pieces(&k.pieces, k.name.span, &format!("the skeleton `{}`", k.name.value));
            skeletons.insert(k.name.value.clone(), (k.name.span, resolved.map(Arc::new)));
        }
        skeletons
    }

    /// Every control sequence's timeline and camera, expanded (`None` for a second definition).
    pub(super) fn control_timelines(
        &mut self,
        controls: &[&ControlAst],
        skeletons: &HashMap<String, (Span, Option<Arc<Skeleton>>)>,
        motions: &super::motion::Motions,
    ) -> Vec<Option<ControlTimeline>> {
        let mut control_events = Vec::new();
        let mut first_of_name: HashMap<&str, Span> = HashMap::new();
        for c in controls {
            let first = *first_of_name.entry(c.name.value.as_str()).or_insert(c.name.span);
            if first != c.name.span {
                self.defined_twice("control sequence", &c.name, first);
                control_events.push(None);
                continue;
            }
            let mut kind = ControlKeys {
                name: &c.name.value,
                skeletons,
                first: None,
            };
            let events = match &c.motion {
                Some(m) => self.motion_events(&c.name.value, m, motions, skeletons),
                None => self.expand(&mut kind, &c.stmts),
            };
            let events = events.and_then(|e| {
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
        control_events
    }

    /// Checks skeleton pieces: equal node counts (at least 2) in core and boundaries, no degenerate quad.
    pub(super) fn pieces(&mut self, pieces: &[PieceAst], span: Span, what: &str) -> Option<Skeleton> {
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
            // After an earlier piece failed, piece numbers no longer line up with `out`: the skeleton is
            // reported already, and an attachment checked now would only add a misleading error.
            let attach = match &p.attach {
                Some(_) if !ok => None,
                Some(at) => match self.attachment(at, &out, p, what) {
                    Some(a) => Some(a),
                    None => {
                        ok = false;
                        continue;
                    }
                },
                None => None,
            };
            let v = |pts: &[Spanned<DVec2>]| pts.iter().map(|p| p.value).collect::<Vec<_>>();
            out.pieces.push(Piece {
                core: v(&p.core),
                plus: v(&p.plus),
                minus: v(&p.minus),
                attach,
            });
        }
        if !ok {
            return None;
        }
        Some(out)
    }

    /// Checks `attach P.N` on a piece: P an earlier piece (so the connection of bones is a tree), N one
    /// of its nodes, and the piece's first core node on that node (within [`ATTACH_TOLERANCE`]). The
    /// piece is not moved there: a pose is the animator's drawing, and a root off its node is a typing
    /// mistake to be shown, not a drawing to be changed silently.
    fn attachment(&mut self, at: &Spanned<NodeRef>, earlier: &Skeleton, p: &PieceAst, what: &str) -> Option<Attach> {
        let this = earlier.pieces.len() + 1;
        let NodeRef { piece, node } = at.value;
        if piece == 0 || piece as usize >= this {
            let label = if piece as usize == this {
                "a piece cannot be attached to itself".to_string()
            } else if this == 1 {
                "the first piece has no piece before it to attach to".to_string()
            } else if this == 2 {
                "only piece 1 comes before it".to_string()
            } else {
                format!("pieces 1 to {} come before it", this - 1)
            };
            self.error(
                at.span,
                format!("{what}: piece {this} is attached to piece {piece}, which is not an earlier piece"),
            )
            .label(label)
            .hint("a piece attaches to a node of a piece written before it (`attach 1.2`: piece 1, node C2)");
            return None;
        }
        let parent = &earlier.pieces[piece as usize - 1];
        let Some(&target) = parent.core.get(node as usize) else {
            self.error(at.span, format!("{what}: piece {piece} has no node C{node}"))
                .label(format!("its nodes are C0 to C{}", parent.core.len() - 1));
            return None;
        };
        let root = &p.core[0];
        if root.value.distance(target) > ATTACH_TOLERANCE {
            self.error(
                root.span,
                format!(
                    "{what}: piece {this} is attached to node C{node} of piece {piece} at ({}, {}) but starts at ({}, {})",
                    target.x, target.y, root.value.x, root.value.y
                ),
            )
            .label("an attached piece's first core node must be its parent node")
            .related_to(at.span, "the attachment");
            return None;
        }
        Some(Attach {
            piece: piece as usize - 1,
            node: node as usize,
        })
    }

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
                    Binding {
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

    /// A control sequence from its expanded control frames and camera keys, checked against the film.
    pub(super) fn control(
        &mut self,
        c: &ControlAst,
        events: Expanded<Pose>,
        camera: Option<Expanded<CameraKey>>,
        (frames, frames_span): (u32, Option<Span>),
    ) -> Option<Control> {
        if let Some(e) = events.keys.iter().find(|e| e.frame >= u64::from(frames)) {
            let (span, frame) = (e.placed, e.frame);
            self.past_end(span, "the control frame at frame", frame, frames, frames_span);
            return None;
        }
        let mut keys = Vec::new();
        for e in events.keys {
            keys.push(ControlKey {
                frame: e.frame as u32,
                pose: e.payload?,
                taper: e.taper?,
                span: e.origin,
            });
        }
        let mut control = Control::new(c.name.value.clone(), keys);
        if let (Some(cam), Some(events)) = (c.cameras.first(), camera) {
            let camera = self.camera(events, frames, frames_span);
            let pivot = cam
                .about
                .as_ref()
                .map_or_else(|| control.keys[0].pose.pieces[0].core[0], |p| p.value);
            control.camera = Some(ControlCamera { camera, pivot });
        }
        Some(control)
    }
}

/// How far an attached piece's first core node may lie from its parent node (scene pixels): what the
/// same point typed twice, or exported with 12 decimals, may differ by.
const ATTACH_TOLERANCE: f64 = 1e-6;

/// The longest segment binding leaves in a drawing bound to `reference`: an eighth of its shortest
/// bone, at least a pixel, and never more than a million points per drawing (a longer drawing gets
/// proportionally longer pieces).
pub(super) fn bind_step(drawing: &Drawing, reference: &Skeleton) -> f64 {
    (reference.shortest_bone() / 8.0)
        .max(1.0)
        .max(total_length(drawing) / MAX_BOUND_POINTS as f64)
}

/// "3 pieces of 4, 2 and 2 nodes, piece 2 attached to 1.1", for shape mismatches.
pub(super) fn describe_shape(shape: &[PieceShape]) -> String {
    let counts = match shape {
        [n] => format!("{} nodes", n.nodes),
        _ => format!(
            "{} pieces of {} nodes",
            shape.len(),
            shape.iter().map(|p| p.nodes.to_string()).collect::<Vec<_>>().join(", ")
        ),
    };
    let attached: Vec<String> = shape
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.attach.map(|a| format!("piece {} attached to {a}", i + 1)))
        .collect();
    if attached.is_empty() {
        counts
    } else {
        format!("{counts} ({})", attached.join(", "))
    }
}

/// What differs between two connections of bones, first difference first: "it has 2 pieces, the
/// motion 3", "piece 2 has 3 nodes, the motion's has 4", "piece 2 is attached to 1.1, the motion's to 1.2".
pub(super) fn shape_difference(have: &[PieceShape], want: &[PieceShape], other: &str) -> String {
    if have.len() != want.len() {
        return format!("it has {} pieces, {other} {}", have.len(), want.len());
    }
    let Some(i) = have.iter().zip(want).position(|(a, b)| a != b) else {
        return "nothing".into();
    };
    let (h, w) = (have[i], want[i]);
    if h.nodes != w.nodes {
        return format!("piece {} has {} nodes, {other}'s has {}", i + 1, h.nodes, w.nodes);
    }
    let says = |a: Option<Attach>| {
        a.map_or_else(
            || "free (attached to nothing)".to_string(),
            |a| format!("attached to {a}"),
        )
    };
    format!("piece {} is {}, {other}'s is {}", i + 1, says(h.attach), says(w.attach))
}
