//! Cameras (the film's, and a control sequence's): keys of pan, tilt, zoom and rotation, where each key
//! keeps the settings it does not name from the key before it.

use super::Resolver;
use super::timeline::{Expanded, KeyKind, Wording};
use crate::diag::Span;
use crate::model::{Akima, Camera, CameraKey, MAX_ZOOM, MIN_ZOOM, Taper};
use crate::syntax::{CameraKeyAst, Spanned};
use std::sync::Arc;

/// A camera's timeline: the settings so far, carried from key to key.
pub(super) struct CameraKeys {
    current: CameraKey,
}

impl Default for CameraKeys {
    fn default() -> Self {
        CameraKeys {
            current: CameraKey {
                frame: 0,
                pan: 0.0,
                tilt: 0.0,
                zoom: 1.0,
                rotate: 0.0,
                taper: Taper::Linear,
            },
        }
    }
}

impl KeyKind for CameraKeys {
    type Ast = CameraKeyAst;
    type Payload = CameraKey;
    const WORDING: Wording = Wording {
        key: "camera key",
        previous: "the previous key",
        order_label: "keys must be in increasing frame order",
        previous_named: "the previous key",
        law: "the key's law",
        hold_needs: "a key",
        hold_hint: None,
    };

    fn key(&mut self, r: &mut Resolver, k: &CameraKeyAst) -> (CameraKey, bool) {
        let mut ok = true;
        let current = &mut self.current;
        if let Some(v) = r.single(&k.pans, "the key's `pan`") {
            current.pan = v.value;
        }
        if let Some(v) = r.single(&k.tilts, "the key's `tilt`") {
            current.tilt = v.value;
        }
        if let Some(v) = r.single(&k.zooms, "the key's `zoom`").cloned() {
            if !(MIN_ZOOM..=MAX_ZOOM).contains(&v.value) {
                r.error(v.span, format!("a zoom of {} is out of range", v.value))
                    .label(format!(
                        "expected a magnification from {MIN_ZOOM} to {MAX_ZOOM} (1 is no zoom)"
                    ));
                ok = false;
            }
            current.zoom = v.value;
        }
        if let Some(v) = r.single(&k.rotates, "the key's `rotate`") {
            current.rotate = v.value;
        }
        (*current, ok)
    }

    /// Unreachable from the grammar, which has no `play` in cameras.
    fn play(&mut self, _: &mut Resolver, _: &Spanned<String>) -> Option<Expanded<CameraKey>> {
        None
    }
}

impl Resolver {
    /// A camera's keys checked against the film, with Akima curves through its runs of `smooth` keys.
    pub(super) fn camera(&mut self, keys: Expanded<CameraKey>, frames: u32, frames_span: Option<Span>) -> Camera {
        let mut out = Vec::new();
        for e in keys.keys {
            if e.frame >= u64::from(frames) {
                self.past_end(e.placed, "the camera key at frame", e.frame, frames, frames_span);
                continue;
            }
            let Some(taper) = e.taper else { continue };
            out.push(CameraKey {
                frame: e.frame as u32,
                taper,
                ..e.payload
            });
        }
        let tapers: Vec<Taper> = out.iter().skip(1).zip(&out).map(|(_, a)| a.taper).collect();
        let mut smooth: Vec<Option<Arc<[Akima; 4]>>> = vec![None; tapers.len()];
        for (i, j) in crate::model::taper::smooth_runs(&tapers) {
            let run = &out[i..=j];
            let x: Vec<f64> = run.iter().map(|k| f64::from(k.frame)).collect();
            let channel = |f: fn(&CameraKey) -> f64| Akima::new(&x, &run.iter().map(f).collect::<Vec<_>>());
            let curves = Arc::new([
                channel(|k| k.pan),
                channel(|k| k.tilt),
                channel(|k| k.zoom.ln()),
                channel(|k| k.rotate),
            ]);
            for slot in &mut smooth[i..j] {
                *slot = Some(curves.clone());
            }
        }
        Camera { keys: out, smooth }
    }
}
