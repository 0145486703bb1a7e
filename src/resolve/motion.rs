//! The library of movements: `motion` blocks checked into `model::Motion`, and control sequences made
//! from them (`control bob_walk from motion walk on bob_rest …`), poses computed here once by
//! `geom::motion::apply` so that the rest of the pipeline sees an ordinary control sequence.

use super::Resolver;
use super::rig::{Pose, describe_shape};
use super::timeline::{Event, Expanded};
use crate::diag::{Diagnostic, Span};
use crate::geom::motion::{Apply, apply};
use crate::model::{BoneMotion, Motion, MotionKey, PieceMotion, Skeleton};
use crate::syntax::{ControlAst, MotionAst, MotionUseAst};
use std::collections::HashMap;
use std::sync::Arc;

/// Resolved motions by name (`None`: had errors, already reported).
pub(super) type Motions = HashMap<String, (Span, Option<Arc<Motion>>)>;

/// The most a stretch ratio may be.
const MAX_STRETCH: f64 = 1000.0;
/// `speed` is from more than 0 to this.
const MAX_SPEED: f64 = 100.0;
/// `amplitude` is from 0 to this.
const MAX_AMPLITUDE: f64 = 10.0;
/// `times` is from 1 to this.
const MAX_TIMES: u64 = 1000;

impl Resolver {
    /// A motion no control sequence applies is a warning.
    pub(super) fn unused_motions(&mut self, motions: &[&MotionAst], controls: &[&ControlAst]) {
        for m in motions {
            if !controls
                .iter()
                .any(|c| c.motion.as_ref().is_some_and(|u| u.motion.value == m.name.value))
            {
                self.diags.push(
                    Diagnostic::warning(m.name.span, format!("the motion `{}` is never used", m.name.value))
                        .with_label("no `control … from motion` applies it"),
                );
            }
        }
    }

    /// Motions by name (a second definition reported), each checked against its `nodes`.
    pub(super) fn motions(&mut self, asts: &[&MotionAst]) -> Motions {
        let mut motions: Motions = HashMap::new();
        for m in asts {
            if let Some((prev, _)) = motions.get(&m.name.value) {
                let first = *prev;
                self.defined_twice("motion", &m.name, first);
                continue;
            }
            let resolved = self.motion(m).map(Arc::new);
            motions.insert(m.name.value.clone(), (m.name.span, resolved));
        }
        motions
    }

    fn motion(&mut self, m: &MotionAst) -> Option<Motion> {
        let name = &m.name.value;
        if m.from.is_some() {
            return None; // not read (reported by `include`)
        }
        let mut ok = true;
        if m.nodes.is_empty() {
            self.error(m.name.span, format!("the motion `{name}` has no `nodes`"))
                .label("its connection of bones is not given")
                .hint("write `nodes 4` (the core node count of each piece) first in the block");
            return None;
        }
        for n in &m.nodes {
            if n.value < 2 {
                self.error(n.span, format!("a piece of the motion `{name}` has {} nodes", n.value))
                    .label("one bone needs two nodes");
                ok = false;
            }
        }
        if m.keys.is_empty() {
            self.error(m.name.span, format!("the motion `{name}` has no control frames"))
                .label("no `key`")
                .hint("export one from a control sequence: `inbetween motion export SCENE --control NAME -o FILE`");
            return None;
        }
        let nodes: Vec<u64> = m.nodes.iter().map(|n| n.value).collect();
        let mut keys = Vec::new();
        let mut previous: Option<(u64, Span)> = None;
        for k in &m.keys {
            if let Some((frame, span)) = previous
                && k.frame.value <= frame
            {
                self.error(
                    k.frame.span,
                    format!(
                        "this control frame of `{name}` is at {} but the previous one is at {frame}",
                        k.frame.value
                    ),
                )
                .label("control frames must be in increasing frame order")
                .related_to(span, "the previous control frame");
                ok = false;
            }
            previous = Some((k.frame.value, k.frame.span));
            let law = self.single(&k.laws, "the control frame's law").cloned();
            let taper = self.taper(&law);
            if k.pieces.len() != nodes.len() {
                self.error(
                    k.span,
                    format!(
                        "this control frame of `{name}` has {} pieces but `nodes` gives {}",
                        k.pieces.len(),
                        nodes.len()
                    ),
                )
                .label("one `root …` line per piece")
                .related_to(m.nodes[0].span, "the connection of bones");
                ok = false;
                continue;
            }
            let mut pieces = Vec::new();
            for (i, (p, n)) in k.pieces.iter().zip(&nodes).enumerate() {
                let bones = (*n as usize).saturating_sub(1);
                if p.bones.len() != bones {
                    self.error(
                        p.span,
                        format!(
                            "piece {} of this control frame has {} bones but `nodes` gives it {bones}",
                            i + 1,
                            p.bones.len()
                        ),
                    )
                    .label(format!("{n} nodes are {bones} bones"))
                    .related_to(m.nodes[i].span, "its node count");
                    ok = false;
                    continue;
                }
                let mut out = Vec::new();
                for (j, b) in p.bones.iter().enumerate() {
                    if b.index.value != j as u64 + 1 {
                        self.error(
                            b.index.span,
                            format!("expected bone {}, found bone {}", j + 1, b.index.value),
                        )
                        .label("bones are numbered 1, 2, … in order along the core");
                        ok = false;
                    }
                    if !(b.stretch.value > 0.0 && b.stretch.value <= MAX_STRETCH) {
                        self.error(
                            b.stretch.span,
                            format!("a stretch of {} is out of range", b.stretch.value),
                        )
                        .label(format!(
                            "a bone's length over its rest length, more than 0 and at most {MAX_STRETCH}"
                        ));
                        ok = false;
                    }
                    out.push(BoneMotion {
                        turn: b.turn.value,
                        stretch: b.stretch.value,
                        plus: b.plus.value,
                        minus: b.minus.value,
                    });
                }
                pieces.push(PieceMotion {
                    root: p.root.value,
                    plus: p.plus.value,
                    minus: p.minus.value,
                    bones: out,
                });
            }
            keys.push((k.frame.value, taper, pieces));
        }
        if !ok {
            return None;
        }
        let first = keys[0].0;
        let keys = keys
            .into_iter()
            .map(|(frame, taper, pieces)| {
                Some(MotionKey {
                    frame: u32::try_from(frame - first).ok()?,
                    taper: taper?,
                    pieces,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        Some(Motion { keys })
    }

    /// The control frames of `control NAME from motion …`: the motion's poses on the skeleton, placed,
    /// repeated and timed.
    pub(super) fn motion_events(
        &mut self,
        control: &str,
        m: &MotionUseAst,
        motions: &Motions,
        skeletons: &HashMap<String, (Span, Option<Arc<Skeleton>>)>,
    ) -> Option<Expanded<Pose>> {
        let motion = match motions.get(&m.motion.value) {
            Some((_, resolved)) => resolved.clone(),
            None => {
                self.unknown(&m.motion, "motion", motions.keys().map(String::as_str));
                None
            }
        };
        let skeleton = match skeletons.get(&m.skeleton.value) {
            Some((_, resolved)) => resolved.clone(),
            None => {
                self.unknown(&m.skeleton, "skeleton", skeletons.keys().map(String::as_str));
                None
            }
        };
        let mut ok = true;
        let speed_given = self.single(&m.speed, "`speed`").cloned();
        let amplitude_given = self.single(&m.amplitude, "`amplitude`").cloned();
        let times_given = self.single(&m.times, "`times`").cloned();
        let at_given = self.single(&m.at, "`at`").cloned();
        let speed = speed_given.as_ref().map_or(1.0, |s| s.value);
        if let Some(s) = &speed_given
            && !(s.value > 0.0 && s.value <= MAX_SPEED)
        {
            self.error(s.span, format!("a speed of {} is out of range", s.value))
                .label(format!(
                    "more than 0 and at most {MAX_SPEED}: 2 plays the motion twice as fast"
                ));
            ok = false;
        }
        let amplitude = amplitude_given.as_ref().map_or(1.0, |a| a.value);
        if let Some(a) = &amplitude_given
            && !(0.0..=MAX_AMPLITUDE).contains(&a.value)
        {
            self.error(a.span, format!("an amplitude of {} is out of range", a.value))
                .label(format!(
                    "from 0 (the rest pose) to {MAX_AMPLITUDE}; 1 is the motion as saved"
                ));
            ok = false;
        }
        let times = times_given.as_ref().map_or(1, |t| t.value);
        if let Some(t) = &times_given
            && !(1..=MAX_TIMES).contains(&t.value)
        {
            self.error(t.span, format!("`times {}` is out of range", t.value))
                .label(format!("from 1 to {MAX_TIMES}"));
            ok = false;
        }
        let (motion, skeleton) = (motion?, skeleton?);
        let (want, have) = (motion.shape(), skeleton.shape());
        if want != have {
            let differs = if want.len() != have.len() {
                format!("it has {} pieces, the motion {}", have.len(), want.len())
            } else {
                let i = want.iter().zip(&have).position(|(a, b)| a != b).unwrap_or(0);
                format!("piece {} has {} nodes, the motion's has {}", i + 1, have[i], want[i])
            };
            let motion_span = motions.get(&m.motion.value).map(|(s, _)| *s);
            let d = self
                .error(
                    m.skeleton.span,
                    format!(
                        "the skeleton `{}` has {} but the motion `{}` has {}",
                        m.skeleton.value,
                        describe_shape(&have),
                        m.motion.value,
                        describe_shape(&want)
                    ),
                )
                .label(format!("a different connection of bones: {differs}"))
                .hint(
                    "a motion applies to skeletons with the same pieces and node counts as the one it was saved from",
                );
            if let Some(span) = motion_span {
                d.related_to(span, "the motion");
            }
            return None;
        }
        if !ok {
            return None;
        }
        let poses = apply(
            &motion,
            &skeleton,
            Apply {
                amplitude,
                mirror: m.mirror.is_some(),
            },
        );
        let at = at_given.as_ref().map_or(0, |a| a.value);
        let period = u64::from(motion.keys.last().map_or(0, |k| k.frame));
        let mut keys: Vec<Event<Pose>> = Vec::new();
        for r in 0..times {
            for (k, pose) in motion.keys.iter().zip(&poses) {
                let t = (r * period + u64::from(k.frame)) as f64 / speed;
                let frame = at + t.round() as u64;
                let event = Event {
                    frame,
                    payload: Some(Arc::new(pose.clone())),
                    taper: Some(k.taper),
                    origin: m.span,
                    placed: m.span,
                    held: false,
                };
                match keys.last() {
                    // A cycle's last pose and the next repetition's first share a frame: the next one's.
                    Some(last) if last.frame == frame && r > 0 && k.frame == 0 => {
                        keys.pop();
                    }
                    Some(last) if last.frame >= frame => {
                        let speed_span = speed_given.as_ref().map_or(m.span, |s| s.span);
                        self.error(
                            speed_span,
                            format!(
                                "at speed {speed} two control frames of `{}` fall on frame {frame}",
                                m.motion.value
                            ),
                        )
                        .label(format!("the control sequence `{control}` needs a frame for each"))
                        .hint("use a lower speed, or a motion with control frames further apart");
                        return None;
                    }
                    _ => {}
                }
                keys.push(event);
            }
        }
        let end = keys.last().map_or(0, |k| k.frame);
        Some(Expanded {
            keys,
            end,
            explicit_length: false,
        })
    }
}
