//! Cel and sequence timelines: what a cel's key carries (a drawing, a rotation, its own reference
//! skeleton), and sequences, each expanded once however often it is played.

use super::Resolver;
use super::names::Defs;
use super::timeline::{Expanded, KeyKind, Wording};
use crate::syntax::{KeyAst, Spanned};
use glam::DVec2;
use std::collections::HashMap;

/// What a cel's key carries: its drawing, rotation and own reference skeleton, by name.
#[derive(Debug, Clone)]
pub(super) struct CelKey {
    pub drawing: Spanned<String>,
    pub rotate: Option<(f64, Option<DVec2>)>,
    /// `skeleton name` on the key: its drawing's own reference skeleton.
    pub skeleton: Option<Spanned<String>>,
}

/// Cel and sequence timelines: drawings are looked up in `defs`; sequences are expanded once each.
pub(super) struct CelKeys<'d, 'a> {
    pub defs: &'d Defs<'a>,
    pub cache: HashMap<String, Option<Expanded<CelKey>>>,
    /// The sequences being expanded, outermost first (a play of one of them is a cycle).
    pub stack: Vec<String>,
}

impl KeyKind for CelKeys<'_, '_> {
    type Ast = KeyAst;
    type Payload = CelKey;
    const WORDING: Wording = Wording {
        key: "key",
        previous: "the previous key",
        order_label: "keys must be in increasing frame order",
        previous_named: "the previous key",
        law: "the key's law",
        hold_needs: "a key",
        hold_hint: Some("put a `key FRAME drawing` before the hold"),
    };

    fn key(&mut self, r: &mut Resolver, k: &KeyAst) -> (CelKey, bool) {
        let known = self.defs.drawings.contains_key(k.drawing.value.as_str());
        if !known {
            r.unknown(&k.drawing, "drawing", self.defs.drawings.keys().copied());
        }
        let key = CelKey {
            drawing: k.drawing.clone(),
            rotate: r.single_rotate(k),
            skeleton: r.single(&k.skeletons, "the key's `skeleton`").cloned(),
        };
        (key, known)
    }

    fn play(&mut self, r: &mut Resolver, name: &Spanned<String>) -> Option<Expanded<CelKey>> {
        if self.stack.contains(&name.value) {
            let cycle = self.stack.join("` → `");
            r.error(name.span, format!("the sequence `{}` plays itself", name.value))
                .label(format!("`{cycle}` → `{}`", name.value));
            return None;
        }
        if !self.defs.sequences.contains_key(name.value.as_str()) {
            r.unknown(name, "sequence", self.defs.sequences.keys().copied());
            return None;
        }
        self.sequence(r, &name.value)
    }
}

impl CelKeys<'_, '_> {
    /// A sequence's timeline, expanded once however often it is played (`None`: errors, reported).
    pub(super) fn sequence(&mut self, r: &mut Resolver, name: &str) -> Option<Expanded<CelKey>> {
        if let Some(done) = self.cache.get(name) {
            return done.clone();
        }
        let ast = *self.defs.sequences.get(name)?;
        self.stack.push(name.to_string());
        let expanded = r.expand(self, &ast.stmts);
        self.stack.pop();
        let expanded = expanded.and_then(|mut e| {
            let Some(len) = &ast.length else { return Some(e) };
            if len.value == 0 {
                r.error(len.span, "a sequence's length must be at least 1 frame")
                    .label("expected 1 or more");
                return None;
            }
            if let Some(k) = e.keys.iter().find(|k| k.frame >= len.value) {
                let (span, frame) = (k.placed, k.frame);
                let what = if k.held {
                    "this hold runs to frame"
                } else {
                    "this key at frame"
                };
                r.error(
                    span,
                    format!("{what} {frame}, outside the sequence's length of {} frames", len.value),
                )
                .label(format!("frame {frame} of `{name}`"))
                .related_to(len.span, format!("`{name}` is {} frames long", len.value))
                .hint("a sequence's keys lie at frames 0 to length - 1; the next play starts at its length");
                return None;
            }
            if e.end > len.value {
                r.error(
                    len.span,
                    format!(
                        "the sequence `{name}` runs for {} frames, longer than its length",
                        e.end
                    ),
                )
                .label(format!("length {}", len.value));
                return None;
            }
            e.end = len.value;
            e.explicit_length = true;
            Some(e)
        });
        self.cache.insert(name.to_string(), expanded.clone());
        expanded
    }
}

impl Resolver {
    fn single_rotate(&mut self, k: &KeyAst) -> Option<(f64, Option<DVec2>)> {
        for extra in k.rotates.iter().skip(1) {
            let first = k.rotates[0].span;
            self.error(extra.span, "the key's `rotate` is given twice")
                .label("given again here")
                .related_to(first, "first given here");
        }
        k.rotates
            .first()
            .map(|r| (r.degrees.value, r.about.as_ref().map(|p| p.value)))
    }
}
