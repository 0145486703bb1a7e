//! Control sequences: control frames (poses named or written in place, or made from a motion) and a
//! camera of their own, checked against the film.

use super::Resolver;
use super::camera::CameraKeys;
use super::motion::Motions;
use super::skeleton::{Pose, Skeletons, describe_shape, shape_difference};
use super::timeline::{Expanded, KeyKind, Wording};
use crate::diag::Span;
use crate::geom::joints::joint_values;
use crate::model::{CameraKey, Control, ControlCamera, ControlKey, Interpolation, Joints, PieceShape};
use crate::syntax::{ControlAst, ControlKeyAst, PoseAst, Spanned};
use std::collections::HashMap;
use std::sync::Arc;

/// A control sequence's timeline: poses named or written in place, all of the first pose's shape.
pub(super) struct ControlKeys<'a> {
    pub name: &'a str,
    pub skeletons: &'a Skeletons,
    /// The first good pose's shape and where it was written.
    pub first: Option<(Vec<PieceShape>, Span)>,
    /// Where `joints` is written, if it is.
    pub joints: Option<Span>,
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
                self.mismatch(r, k, &sk.shape(), shape, *first);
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

impl ControlKeys<'_> {
    /// A pose of another shape than the first pose's: an error naming the pose where `joints` asks to
    /// turn bone by bone.
    fn mismatch(&self, r: &mut Resolver, k: &ControlKeyAst, have: &[PieceShape], want: &[PieceShape], first: Span) {
        let Some(joints) = self.joints else {
            r.error(
                k.span,
                format!(
                    "this pose has {} but the first pose of `{}` has {}",
                    describe_shape(have),
                    self.name,
                    describe_shape(want)
                ),
            )
            .label("poses of a control sequence must match node for node")
            .related_to(first, "the first pose");
            return;
        };
        let pose = match &k.pose {
            PoseAst::Named(name) => format!("the pose `{}`", name.value),
            PoseAst::Inline { .. } => String::from("the pose written here"),
        };
        r.error(
            k.span,
            format!(
                "{pose} has {} but the first pose of `{}` has {}",
                describe_shape(have),
                self.name,
                describe_shape(want)
            ),
        )
        .label(format!(
            "a different connection of bones: {}",
            shape_difference(have, want, "the first pose")
        ))
        .related_to(first, "the first pose")
        .related_to(
            joints,
            "`joints` turns bone by bone: every pose needs one connection of bones",
        )
        .hint("give every pose the same pieces, node counts and attachments as the first");
    }
}

/// A control sequence's frames and its camera's keys, each `None` when it had errors (reported); the
/// camera `None` when there is none.
pub(super) type ControlTimeline = (Option<Expanded<Pose>>, Option<Option<Expanded<CameraKey>>>);

impl Resolver {
    /// Every control sequence's timeline and camera, expanded (`None` for a second definition).
    pub(super) fn control_timelines(
        &mut self,
        controls: &[&ControlAst],
        skeletons: &Skeletons,
        motions: &Motions,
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
                joints: c
                    .interpolation
                    .as_ref()
                    .filter(|i| i.value == Interpolation::Joints)
                    .map(|i| i.span),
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
        // A control sequence made from a motion in-betweens as the motion is written, by joints.
        let interpolation = c.interpolation.as_ref().map_or(
            if c.motion.is_some() {
                Interpolation::Joints
            } else {
                Interpolation::Positions
            },
            |i| i.value,
        );
        if interpolation == Interpolation::Joints {
            let poses: Vec<&crate::model::Skeleton> = control.keys.iter().map(|k| &*k.pose).collect();
            let frames: Vec<u32> = control.keys.iter().map(|k| k.frame).collect();
            let joints = Joints::new(
                control.keys[0].pose.shape(),
                joint_values(&poses),
                &frames,
                &control.tapers(),
            );
            control.joints = Some(Arc::new(joints));
        }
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
