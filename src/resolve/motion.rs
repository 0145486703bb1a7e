//! The library of movements: `motion` blocks checked into `model::Motion`, and control sequences made
//! from them (`control bob_walk from motion walk on bob_rest …`), poses computed here once by
//! `geom::motion::apply` so that the rest of the pipeline sees an ordinary control sequence.

use super::Resolver;
use super::skeleton::{Pose, Skeletons, describe_shape, shape_difference};
use super::timeline::{Event, Expanded};
use crate::diag::{Diagnostic, Span, plural};
use crate::geom::motion::{Apply, apply, blend};
use crate::model::{Attach, BoneMotion, Motion, MotionKey, PieceMotion};
use crate::syntax::{BlendAst, ControlAst, MotionAst, MotionUseAst, NodeRef, Spanned};
use std::collections::HashMap;
use std::sync::Arc;

/// Resolved motions by name (`None`: had errors, already reported).
pub(super) type Motions = HashMap<String, (Span, Option<Arc<Motion>>)>;

/// "1 control frame", "3 control frames".
fn frames(n: usize) -> String {
    format!("{n} control frame{}", if n == 1 { "" } else { "s" })
}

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
            let name = &m.name.value;
            let applied = controls
                .iter()
                .any(|c| c.motion.as_ref().is_some_and(|u| u.motion.value == *name));
            let blended = motions.iter().any(|o| {
                o.blend
                    .as_ref()
                    .is_some_and(|b| b.a.value == *name || b.b.value == *name)
            });
            if !applied && !blended {
                self.diags.push(
                    Diagnostic::warning(m.name.span, format!("the motion `{}` is never used", m.name.value))
                        .with_label("no `control … from motion` applies it and no `blend` mixes it"),
                );
            }
        }
    }

    /// Motions by name (a second definition reported), each checked against its `nodes`; blends after
    /// the motions they mix, in any order of writing.
    pub(super) fn motions(&mut self, asts: &[&MotionAst]) -> Motions {
        let mut motions: Motions = HashMap::new();
        let mut blends: Vec<(&MotionAst, &BlendAst)> = Vec::new();
        for m in asts {
            if let Some((prev, _)) = motions.get(&m.name.value) {
                let first = *prev;
                self.defined_twice("motion", &m.name, first);
                continue;
            }
            if let Some(b) = &m.blend {
                blends.push((m, b));
                motions.insert(m.name.value.clone(), (m.name.span, None));
                continue;
            }
            let resolved = self.motion(m).map(Arc::new);
            motions.insert(m.name.value.clone(), (m.name.span, resolved));
        }
        // A blend waits for the blends it mixes; what is left when none can go on is a cycle.
        let mut done: std::collections::HashSet<String> = motions
            .keys()
            .filter(|n| !blends.iter().any(|(m, _)| m.name.value == **n))
            .cloned()
            .collect();
        while !blends.is_empty() {
            let ready = blends.iter().position(|(_, b)| {
                [&b.a, &b.b]
                    .iter()
                    .all(|n| done.contains(&n.value) || !motions.contains_key(&n.value))
            });
            let Some(i) = ready else {
                for (m, _) in &blends {
                    self.error(m.name.span, format!("the blend `{}` mixes itself", m.name.value))
                        .label("its motions are blends of it, in a cycle")
                        .hint("a blend mixes motions that are not made from it");
                }
                break;
            };
            let (m, b) = blends.remove(i);
            let resolved = self.blend(b, &motions).map(Arc::new);
            motions.insert(m.name.value.clone(), (m.name.span, resolved));
            done.insert(m.name.value.clone());
        }
        motions
    }

    /// `blend A B T`: two motions of one connection of bones and as many control frames, mixed.
    fn blend(&mut self, b: &BlendAst, motions: &Motions) -> Option<Motion> {
        let mut ok = true;
        if !(0.0..=1.0).contains(&b.t.value) {
            self.error(b.t.span, format!("a blend weight of {} is out of range", b.t.value))
                .label(format!("from 0 (all `{}`) to 1 (all `{}`)", b.a.value, b.b.value));
            ok = false;
        }
        let mut get = |r: &mut Resolver, n: &Spanned<String>| match motions.get(&n.value) {
            Some((span, resolved)) => resolved.clone().map(|m| (m, *span)),
            None => {
                r.unknown(n, "motion", motions.keys().map(String::as_str));
                ok = false;
                None
            }
        };
        let (a, bm) = (get(self, &b.a), get(self, &b.b));
        let ((a, a_span), (bm, b_span)) = (a?, bm?);
        let (sa, sb) = (a.shape(), bm.shape());
        if sa != sb {
            self.error(
                b.b.span,
                format!(
                    "the motion `{}` has {} but `{}` has {}",
                    b.b.value,
                    describe_shape(&sb),
                    b.a.value,
                    describe_shape(&sa)
                ),
            )
            .label(format!(
                "a different connection of bones: {}",
                shape_difference(&sb, &sa, &format!("`{}`", b.a.value))
            ))
            .related_to(a_span, format!("the motion `{}`", b.a.value))
            .related_to(b_span, format!("the motion `{}`", b.b.value))
            .hint("only motions of the same pieces, node counts and attachments blend");
            return None;
        }
        if a.keys.len() != bm.keys.len() {
            self.error(
                b.b.span,
                format!(
                    "the motion `{}` has {} but `{}` has {}",
                    b.b.value,
                    frames(bm.keys.len()),
                    b.a.value,
                    frames(a.keys.len())
                ),
            )
            .label("a blend mixes control frame with control frame")
            .related_to(a_span, format!("the motion `{}`", b.a.value))
            .related_to(b_span, format!("the motion `{}`", b.b.value))
            .hint("export both from control sequences with the same number of control frames");
            return None;
        }
        ok.then(|| blend(&a, &bm, b.t.value))
    }

    /// A motion block checked against its `nodes`.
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
        let mut attach = Vec::new();
        for (i, (n, at)) in m.nodes.iter().enumerate() {
            attach.push(at.as_ref().and_then(|at| self.motion_attachment(name, i, at, &m.nodes)));
            ok &= at.is_none() || attach[i].is_some();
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
        let nodes: Vec<u64> = m.nodes.iter().map(|(n, _)| n.value).collect();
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
                .related_to(m.nodes[0].0.span, "the connection of bones");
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
                            "piece {} of this control frame has {} but `nodes` gives it {bones}",
                            i + 1,
                            plural(p.bones.len(), "bone")
                        ),
                    )
                    .label(format!("{} are {}", plural(*n as usize, "node"), plural(bones, "bone")))
                    .related_to(m.nodes[i].0.span, "its node count");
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
                if attach[i].is_some() && p.root.value != glam::DVec2::ZERO {
                    self.error(
                        p.root.span,
                        format!(
                            "piece {} of `{name}` is attached, so its root follows its parent node",
                            i + 1
                        ),
                    )
                    .label("write `root (0, 0)`: an attached piece has no root path of its own")
                    .related_to(
                        m.nodes[i].1.as_ref().map_or(m.nodes[i].0.span, |a| a.span),
                        "the attachment",
                    );
                    ok = false;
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
        Some(Motion { keys, attach })
    }

    /// `attach P.N` on piece `i` of a motion's `nodes`: an earlier piece, one of its nodes.
    fn motion_attachment(
        &mut self,
        name: &str,
        i: usize,
        at: &Spanned<NodeRef>,
        nodes: &[(Spanned<u64>, Option<Spanned<NodeRef>>)],
    ) -> Option<Attach> {
        let NodeRef { piece, node } = at.value;
        if piece == 0 || piece as usize > i {
            self.error(
                at.span,
                format!(
                    "piece {} of the motion `{name}` is attached to piece {piece}, which is not an earlier piece",
                    i + 1
                ),
            )
            .label("a piece attaches to a node of a piece before it");
            return None;
        }
        let count = nodes[piece as usize - 1].0.value;
        if node >= count {
            self.error(
                at.span,
                format!("piece {piece} of the motion `{name}` has no node C{node}"),
            )
            .label(format!("its nodes are C0 to C{}", count.saturating_sub(1)));
            return None;
        }
        Some(Attach {
            piece: piece as usize - 1,
            node: node as usize,
        })
    }

    /// The control frames of `control NAME from motion …`: the motion's poses on the skeleton, placed,
    /// repeated and timed.
    pub(super) fn motion_events(
        &mut self,
        control: &str,
        m: &MotionUseAst,
        motions: &Motions,
        skeletons: &Skeletons,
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
            let differs = shape_difference(&have, &want, "the motion");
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
                    "a motion applies to skeletons with the same pieces, node counts and attachments as the one it was saved from",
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
                root: m.root_off.is_none(),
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
