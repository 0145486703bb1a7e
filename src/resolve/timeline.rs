//! The one timeline expander: the keys, holds and plays of any timeline — a cel, a sequence, a control
//! sequence, a camera — flattened into key events in time order, with one set of rules for timing
//! (`key 12`, `key +6`), order, holds and the longest film. What a key carries (a drawing, a pose, camera
//! settings) is the [`KeyKind`]'s business; everything about time is here.

use super::Resolver;
use crate::diag::Span;
use crate::model::{MAX_FRAMES, MAX_KEYS, Taper};
use crate::syntax::{Spanned, Time, Timed, TimelineStmt};

/// A key after expanding plays and holds; its frame is relative to the timeline's origin.
#[derive(Debug, Clone)]
pub(super) struct Event<P> {
    pub frame: u64,
    pub payload: P,
    /// The law from this key on; `None` when it was invalid (already reported).
    pub taper: Option<Taper>,
    /// The key statement (or the hold that copied it).
    pub origin: Span,
    /// Where it lands in this timeline: the key itself, or the `play` that brought it.
    pub placed: Span,
    /// Made by a `hold`.
    pub held: bool,
}

/// A timeline's events and where its cursor ends.
#[derive(Debug, Clone)]
pub(super) struct Expanded<P> {
    pub keys: Vec<Event<P>>,
    /// Where the timeline's cursor ends (after the last key, hold or play).
    pub end: u64,
    /// The sequence's length was written (`length N`).
    pub explicit_length: bool,
}

impl<P> Expanded<P> {
    /// The frames the timeline needs: past its last key, or to the end of its last hold or play.
    pub fn extent(&self) -> u64 {
        self.end.max(self.keys.last().map_or(0, |k| k.frame + 1))
    }
}

/// How a kind of key is named in messages.
pub(super) struct Wording {
    /// "key", "control frame", "camera key".
    pub key: &'static str,
    /// The previous key, as the out-of-order message calls it.
    pub previous: &'static str,
    pub order_label: &'static str,
    /// The previous key, as the related label calls it.
    pub previous_named: &'static str,
    /// The law of a key, as "given twice" calls it.
    pub law: &'static str,
    /// What a `hold` needs before it.
    pub hold_needs: &'static str,
    pub hold_hint: Option<&'static str>,
}

/// A kind of timeline: what its keys carry and how they are checked.
pub(super) trait KeyKind {
    type Ast: Timed;
    type Payload: Clone;
    const WORDING: Wording;
    /// What a key statement carries, and whether it is free of errors (reported here). A key with errors
    /// still takes its place, so that the keys around it are checked against it.
    fn key(&mut self, r: &mut Resolver, key: &Self::Ast) -> (Self::Payload, bool);
    /// A sequence played from this timeline, expanded (`None`: errors, reported). Only cels and
    /// sequences can play (the grammar has no `play` elsewhere).
    fn play(&mut self, r: &mut Resolver, name: &Spanned<String>) -> Option<Expanded<Self::Payload>>;
}

impl Resolver {
    /// Reports a timeline reaching past the longest film; true when `frame` is still inside it.
    pub(super) fn within_limit(&mut self, frame: u64, span: Span) -> bool {
        if frame < MAX_FRAMES {
            return true;
        }
        self.error(
            span,
            format!("this reaches frame {frame}, past the longest film ({MAX_FRAMES} frames)"),
        )
        .label("too far");
        false
    }

    /// Flattens keys, holds and plays into events in time order, checking order and references. Laws
    /// are checked here, once per statement, however often a sequence is played. `None` when the
    /// timeline has errors (reported).
    pub(super) fn expand<K: KeyKind>(
        &mut self,
        kind: &mut K,
        stmts: &[TimelineStmt<K::Ast>],
    ) -> Option<Expanded<K::Payload>> {
        let wording = &K::WORDING;
        let mut out = Expanded {
            keys: Vec::new(),
            end: 0,
            explicit_length: false,
        };
        let mut cursor: u64 = 0;
        let mut ok = true;
        for stmt in stmts {
            match stmt {
                TimelineStmt::Key(k) => {
                    let time = k.time();
                    let frame = match time.value {
                        Time::At(f) => f,
                        Time::After(d) => cursor + d,
                    };
                    let (payload, good) = kind.key(self, k);
                    ok &= good;
                    let law = self.single(k.laws(), wording.law).cloned();
                    let taper = self.taper(&law);
                    if let Some(prev) = out.keys.last()
                        && frame <= prev.frame
                    {
                        let (prev_frame, prev_span) = (prev.frame, prev.placed);
                        self.error(
                            time.span,
                            format!(
                                "this {} at frame {frame} is not after {} at frame {prev_frame}",
                                wording.key, wording.previous
                            ),
                        )
                        .label(wording.order_label)
                        .related_to(
                            prev_span,
                            format!("{} is at frame {prev_frame}", wording.previous_named),
                        );
                        ok = false;
                    }
                    if !self.within_limit(frame, time.span) {
                        return None;
                    }
                    out.keys.push(Event {
                        frame,
                        payload,
                        taper,
                        origin: k.span(),
                        placed: k.span(),
                        held: false,
                    });
                    cursor = frame;
                }
                TimelineStmt::Hold { span, frames } => {
                    let Some(prev) = out.keys.last().cloned() else {
                        let d = self
                            .error(*span, format!("`hold` needs {} before it", wording.hold_needs))
                            .label("nothing to hold yet");
                        if let Some(hint) = wording.hold_hint {
                            d.hint(hint);
                        }
                        ok = false;
                        continue;
                    };
                    if frames.value == 0 {
                        self.error(frames.span, "a hold of 0 frames holds nothing")
                            .label("expected 1 or more");
                        ok = false;
                        continue;
                    }
                    // The held image is a copy of the last key at the end of the hold; the law the key had
                    // applies from there to the next key, and the last key itself now holds.
                    let end = cursor + frames.value;
                    if !self.within_limit(end, *span) {
                        return None;
                    }
                    out.keys.last_mut().expect("checked above").taper = Some(Taper::Hold);
                    out.keys.push(Event {
                        frame: end,
                        origin: *span,
                        placed: *span,
                        held: true,
                        ..prev
                    });
                    cursor = end;
                }
                TimelineStmt::Play { span, name, at, times } => {
                    let Some(seq) = kind.play(self, name) else {
                        ok = false;
                        continue;
                    };
                    let start = at.as_ref().map_or(cursor, |a| a.value);
                    let repeat = times.as_ref().map_or(1, |t| t.value);
                    if repeat == 0 {
                        let t = times.as_ref().expect("repeat 0 comes from `times`");
                        self.error(t.span, "`times 0` plays nothing")
                            .label("expected 1 or more");
                        ok = false;
                        continue;
                    }
                    if repeat > 1 && seq.end == 0 {
                        let t = times.as_ref().expect("repeat > 1 comes from `times`");
                        self.error(t.span, format!("`{}` has no length to repeat by", name.value))
                            .label("each repetition would start on the same frame")
                            .hint(format!(
                                "give the sequence a length: `sequence {} length N {{ ... }}`",
                                name.value
                            ));
                        ok = false;
                        continue;
                    }
                    // Checked before expanding, so a huge `times` costs nothing.
                    let end = start + repeat * seq.end;
                    let last = start + (repeat - 1) * seq.end + seq.keys.last().map_or(0, |k| k.frame);
                    if !self.within_limit(end.max(last), *span) {
                        return None;
                    }
                    let adding = usize::try_from(repeat)
                        .unwrap_or(usize::MAX)
                        .saturating_mul(seq.keys.len());
                    if !self.keys_fit(adding, *span, &name.value, repeat) {
                        return None;
                    }
                    ok &= self.place_plays(&mut out, &seq, (*span, name), start, repeat);
                    cursor = end;
                }
            }
        }
        out.end = cursor;
        ok.then_some(out)
    }

    /// Whether `adding` more keys fit in the scene's [`MAX_KEYS`]; reported (once) at the play that
    /// passes it. Checked before expanding, so no play materialises more keys than the limit.
    fn keys_fit(&mut self, adding: usize, span: Span, name: &str, repeat: u64) -> bool {
        let total = self.keys_made.saturating_add(adding);
        if total <= MAX_KEYS {
            self.keys_made = total;
            return true;
        }
        if !self.keys_exceeded {
            self.keys_exceeded = true;
            let times = if repeat == 1 {
                String::new()
            } else {
                format!(" {repeat} times")
            };
            let before = self.keys_made;
            self.error(
                span,
                format!("playing `{name}`{times} makes {adding} keys, more than a scene may hold ({MAX_KEYS} in all)"),
            )
            .label(format!("{before} keys before this play"))
            .hint("a scene's timelines hold at most this many key frames once every `play` is expanded");
        }
        false
    }

    /// Puts `repeat` plays of a sequence into a timeline from `start`; false (reported) when a play
    /// would put a key at or before the key before it.
    fn place_plays<P: Clone>(
        &mut self,
        out: &mut Expanded<P>,
        seq: &Expanded<P>,
        (span, name): (Span, &Spanned<String>),
        start: u64,
        repeat: u64,
    ) -> bool {
        for r in 0..repeat {
            let offset = start + r * seq.end;
            for k in &seq.keys {
                let frame = offset + k.frame;
                if let Some(prev) = out.keys.last()
                    && frame <= prev.frame
                {
                    let (prev_frame, prev_span) = (prev.frame, prev.placed);
                    let d = self
                            .error(
                                span,
                                format!(
                                    "this play puts a key at frame {frame}, not after the previous key at frame {prev_frame}"
                                ),
                            )
                            .label(format!("`{}` starts at frame {offset}", name.value))
                            .related_to(k.origin, "this key of the sequence")
                            .related_to(prev_span, format!("the previous key is at frame {prev_frame}"));
                    if !seq.explicit_length {
                        d.hints.push(format!(
                            "give `{}` a `length` so that plays follow each other",
                            name.value
                        ));
                    }
                    return false;
                }
                out.keys.push(Event {
                    frame,
                    placed: span,
                    ..k.clone()
                });
            }
        }
        true
    }
}
