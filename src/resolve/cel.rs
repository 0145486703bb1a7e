//! Cels: their keys (drawings inside the film, pivots), binding, correspondence of consecutive key
//! drawings and smooth runs.

use super::Resolver;
use super::artwork::Imported;
use super::bind::{Binding, Rigs, bind_step};
use super::names::Defs;
use super::sequence::CelKey;
use super::shared::{Pair, identity};
use super::timeline::{Event, Expanded};
use crate::diag::Diagnostic;
use crate::diag::Span;
use crate::geom::joints::joint_values;
use crate::geom::rubber::relative;
use crate::geom::{Mismatch, correspond, densify_pair, smooth_run};
use crate::model::{Bound, Cel, Drawing, Interpolation, Interval, Joints, Key, Pose, Skeleton, Taper};
use crate::syntax::CelAst;
use glam::DVec2;
use std::collections::hash_map::Entry;
use std::sync::Arc;

impl Resolver {
    /// A cel from its expanded timeline: its keys, bound to skeletons, and the intervals between them.
    /// `None` when there are errors (reported).
    pub(super) fn cel(
        &mut self,
        cel: &CelAst,
        level: u32,
        timeline: Expanded<CelKey>,
        defs: &Defs,
        rigs: &Rigs,
        film_frames: (u32, Option<Span>),
    ) -> Option<Cel> {
        let mut keys = self.keys(cel, &timeline, defs, film_frames)?;
        // Binding densifies the key drawings; intervals correspond the drawings as drawn, so that equal
        // point counts pair by index, and densify each pair alike.
        let drawn: Vec<Arc<Drawing>> = keys.iter().map(|k| k.pose.drawing.clone()).collect();
        let binding = self.bind(cel, &timeline, rigs, &mut keys)?;
        let mut intervals = self.intervals(&keys, &drawn, defs)?;
        let rigged = !matches!(binding, Binding::Unbound);
        if rigged {
            self.smooth_bound(&keys);
        } else {
            self.smooth_runs(&keys, &mut intervals);
        }
        let joints = self.cel_joints(cel, &binding, &keys);
        let control = match binding {
            Binding::Controlled(control) => Some(control),
            Binding::Unbound | Binding::Skeletons => None,
        };
        Some(Cel {
            name: cel.name.value.clone(),
            level,
            span: cel.span,
            keys,
            intervals,
            control,
            rigged,
            joints,
        })
    }

    /// `joints` on a cel shown on its keys' reference skeletons: their joint values, one per key.
    /// `joints` or `positions` on a cel without reference skeletons or driven by a control sequence
    /// (which says how it in-betweens) is an error.
    fn cel_joints(&mut self, cel: &CelAst, binding: &Binding, keys: &[Key]) -> Option<Arc<Joints>> {
        let asked = self
            .single(&cel.interpolations, "the cel's `joints` or `positions`")?
            .clone();
        let word = match asked.value {
            Interpolation::Joints => "joints",
            Interpolation::Positions => "positions",
        };
        match binding {
            Binding::Unbound => {
                self.error(
                    asked.span,
                    format!("the cel `{}` is bound to no skeleton", cel.name.value),
                )
                .label(format!("`{word}` says how a cel's reference skeletons in-between"))
                .hint("bind it: `cel NAME skeleton REST joints { … }`, or leave the word out");
                None
            }
            Binding::Controlled(control) => {
                self.error(
                    asked.span,
                    format!(
                        "the cel `{}` is driven by the control sequence `{}`, which says how it in-betweens",
                        cel.name.value, control.name
                    ),
                )
                .label(format!("`{word}` here has no effect"))
                .hint(format!(
                    "write it on the control sequence: `control {} {word} {{ … }}`",
                    control.name
                ));
                None
            }
            Binding::Skeletons if asked.value == Interpolation::Positions => None,
            Binding::Skeletons => {
                let poses: Vec<&Skeleton> = keys
                    .iter()
                    .filter_map(|k| k.bound.as_ref())
                    .map(|b| &*b.reference)
                    .collect();
                let first = poses.first()?.shape();
                let values = joint_values(&poses);
                let smooth = vec![None; values.len().saturating_sub(1)];
                Some(Arc::new(Joints {
                    shape: first,
                    keys: values,
                    smooth,
                }))
            }
        }
    }

    /// A cel's keys: each inside the film, its drawing resolved, with its pivot. `None` when there are
    /// errors (reported).
    fn keys(
        &mut self,
        cel: &CelAst,
        timeline: &Expanded<CelKey>,
        defs: &Defs,
        (frames, frames_span): (u32, Option<Span>),
    ) -> Option<Vec<Key>> {
        if timeline.keys.is_empty() {
            if self.lipsync_failed.contains(&cel.span) {
                return None;
            }
            self.error(cel.name.span, format!("the cel `{}` has no key frames", cel.name.value))
                .label("nothing to show")
                .hints
                .push("give it a drawing: `key 0 drawing_name`".into());
            return None;
        }
        if self.keys_past_end(cel, timeline, frames, frames_span) {
            return None;
        }
        let mut ok = true;
        let mut keys = Vec::new();
        // Pivot rule: a key without `about` takes the previous key's pivot, else the next key's that names
        // one, else the centre of its drawing's bounding box.
        let named_pivots: Vec<Option<DVec2>> = timeline
            .keys
            .iter()
            .map(|k| k.payload.rotate.and_then(|r| r.1))
            .collect();
        let mut last_pivot: Option<DVec2> = None;
        for (i, k) in timeline.keys.iter().enumerate() {
            let drawing = defs
                .drawings
                .get(k.payload.drawing.value.as_str())
                .and_then(|(_, d)| d.clone().flatten());
            let (Some(taper), Some(drawing)) = (k.taper, drawing) else {
                ok = false;
                continue;
            };
            let pivot = named_pivots[i]
                .or(last_pivot)
                .or_else(|| named_pivots[i..].iter().flatten().next().copied())
                .unwrap_or_else(|| drawing.bbox_centre());
            last_pivot = Some(pivot);
            let angle = k.payload.rotate.map_or(0.0, |r| r.0);
            keys.push(Key {
                frame: k.frame as u32,
                drawing_name: k.payload.drawing.value.clone(),
                pose: Pose { drawing, angle, pivot },
                taper,
                span: k.origin,
                placed: k.placed,
                bound: None,
            });
        }
        ok.then_some(keys)
    }

    /// Reports the first key of a cel at or after the film's end (with how many more there are);
    /// whether there was one.
    fn keys_past_end(
        &mut self,
        cel: &CelAst,
        timeline: &Expanded<CelKey>,
        frames: u32,
        frames_span: Option<Span>,
    ) -> bool {
        let past: Vec<&Event<CelKey>> = timeline.keys.iter().filter(|k| k.frame >= u64::from(frames)).collect();
        let Some(first) = past.first() else { return false };
        let (span, frame) = (first.placed, first.frame);
        self.past_end(span, "the key at frame", frame, frames, frames_span);
        if past.len() > 1 {
            self.diags.last_mut().expect("just reported").hints.push(format!(
                "{} more key{} of `{}` come after it",
                past.len() - 1,
                if past.len() == 2 { "" } else { "s" },
                cel.name.value
            ));
        }
        true
    }

    /// The intervals between consecutive keys, from their drawings as drawn (`drawn`). `None` when two
    /// drawings do not correspond (reported once a cel for each pair of drawings).
    fn intervals(&mut self, keys: &[Key], drawn: &[Arc<Drawing>], defs: &Defs) -> Option<Vec<Interval>> {
        let mut ok = true;
        let mut intervals = Vec::new();
        let mut reported: Vec<(Span, Span)> = Vec::new();
        let mut reported_pairs: Vec<(String, String)> = Vec::new();
        for (i, pair) in keys.windows(2).enumerate() {
            let (a, b) = (&pair[0], &pair[1]);
            match self.pair(a, b, &drawn[i], &drawn[i + 1]) {
                Ok(pair) => intervals.push(Interval {
                    start: a.frame,
                    end: b.frame,
                    taper: a.taper,
                    from: pair.from.clone(),
                    to: pair.to.clone(),
                    angle: (a.pose.angle, b.pose.angle),
                    pivot: (a.pose.pivot, b.pose.pivot),
                    smooth: None,
                    bound: pair.bound.clone(),
                }),
                Err(mismatch) => {
                    // A sequence played many times repeats the same pair, and keys going A, B, A meet
                    // the pair both ways: report each pair of drawings once a cel.
                    let pair = if a.drawing_name <= b.drawing_name {
                        (a.drawing_name.clone(), b.drawing_name.clone())
                    } else {
                        (b.drawing_name.clone(), a.drawing_name.clone())
                    };
                    if !reported.contains(&(a.span, b.span)) && !reported_pairs.contains(&pair) {
                        reported.push((a.span, b.span));
                        reported_pairs.push(pair);
                        self.mismatch(a, b, defs, &mismatch);
                    }
                    ok = false;
                }
            }
        }
        ok.then_some(intervals)
    }

    /// The key drawings `da` and `db` of consecutive keys `a` and `b`, corresponded, once however many
    /// cels show them in a row.
    fn pair(&mut self, a: &Key, b: &Key, da: &Arc<Drawing>, db: &Arc<Drawing>) -> Result<&Pair, Mismatch> {
        let skeleton = |b: &Option<Bound>| b.as_ref().map_or(0, |b| identity(&b.reference));
        let key = (identity(da), identity(db), skeleton(&a.bound), skeleton(&b.bound));
        match self.shared.pairs.entry(key) {
            Entry::Occupied(pair) => Ok(pair.into_mut()),
            Entry::Vacant(slot) => Ok(slot.insert(corresponded(a, b, da, db)?)),
        }
    }

    /// Warns at the first `smooth` key of a skeleton-bound cel (but its last), which in-betweens
    /// linearly.
    fn smooth_bound(&mut self, keys: &[Key]) {
        if let Some(k) = keys
            .iter()
            .take(keys.len().saturating_sub(1))
            .find(|k| k.taper == Taper::Smooth)
        {
            self.diags.push(
                Diagnostic::warning(k.placed, "`smooth` keys of a skeleton-bound cel in-between linearly")
                    .with_label("bound to a skeleton")
                    .with_hint("smooth the motion in the cel's control sequence: `key F pose smooth`"),
            );
        }
    }

    /// Builds Akima curves for each run of `smooth` keys (see [`crate::model::taper::smooth_runs`]).
    fn smooth_runs(&mut self, keys: &[Key], intervals: &mut [Interval]) {
        let tapers: Vec<Taper> = intervals.iter().map(|iv| iv.taper).collect();
        for (i, j) in crate::model::taper::smooth_runs(&tapers) {
            let drawings: Vec<&Drawing> = keys[i..=j].iter().map(|k| &*k.pose.drawing).collect();
            let frames: Vec<f64> = keys[i..=j].iter().map(|k| f64::from(k.frame)).collect();
            if let Some(run) = smooth_run(&drawings, &frames) {
                let run = Arc::new(run);
                for interval in &mut intervals[i..j] {
                    interval.smooth = Some(run.clone());
                }
            }
        }
    }

    fn mismatch(&mut self, a: &Key, b: &Key, defs: &Defs, m: &Mismatch) {
        let def_span = |name: &str| defs.drawings.get(name).map(|(d, _)| d.name.span);
        let (na, nb) = (&a.drawing_name, &b.drawing_name);
        let message = match m {
            Mismatch::Strokes(x, y) => {
                format!("the key drawings `{na}` and `{nb}` have different stroke counts ({x} and {y})")
            }
            Mismatch::Fills(x, y) => {
                format!("the key drawings `{na}` and `{nb}` have different fill counts ({x} and {y})")
            }
            Mismatch::Closed(k) => format!(
                "stroke {} is {} in `{na}` but {} in `{nb}`",
                k + 1,
                if a.pose.drawing.strokes[*k].closed {
                    "closed"
                } else {
                    "open"
                },
                if b.pose.drawing.strokes[*k].closed {
                    "closed"
                } else {
                    "open"
                },
            ),
        };
        let d = self
            .error(b.span, message)
            .label(format!("in-betweening from `{na}` to `{nb}` here"))
            .related_to(a.span, format!("the previous key shows `{na}`"));
        if b.placed != b.span {
            d.related.push((b.placed, "played here".into()));
        }
        if let Some(s) = def_span(na) {
            d.related.push((s, format!("`{na}` is drawn here")));
        }
        if let Some(s) = def_span(nb)
            && na != nb
        {
            d.related.push((s, format!("`{nb}` is drawn here")));
        }
        d.hints.push(
            "stroke k of one key drawing is in-betweened with stroke k of the next: draw both with the same strokes and fills, in the same order"
                .into(),
        );
        if let Some(hint) = self.unpartnered(defs, na, nb, m) {
            self.diags.last_mut().expect("just pushed").hints.push(hint);
        }
    }

    /// For key drawings imported from SVG: the element of the first stroke or fill that has no partner
    /// (or whose partner differs), so the animator knows which shape to fix in the editor.
    fn unpartnered(&self, defs: &Defs, na: &str, nb: &str, m: &Mismatch) -> Option<String> {
        let imported = |name: &str| {
            let (ast, _) = defs.drawings.get(name)?;
            self.import_of(ast)?.as_ref()
        };
        let (ia, ib) = (imported(na), imported(nb));
        let element = |i: Option<&Imported>, fill: bool, k: usize| {
            let i = i?;
            let list = if fill { &i.fill_elements } else { &i.stroke_elements };
            Some(format!("{} in `{}`", list.get(k)?, i.source))
        };
        let describe = |fill: bool, x: usize, y: usize| {
            let what = if fill { "fill" } else { "stroke" };
            let k = x.min(y);
            let (longer, name, other) = if x > y { (ia, na, nb) } else { (ib, nb, na) };
            element(longer, fill, k)
                .map(|e| format!("{what} {} of `{name}` is {e}; it has no partner in `{other}`", k + 1))
        };
        match m {
            Mismatch::Strokes(x, y) => describe(false, *x, *y),
            Mismatch::Fills(x, y) => describe(true, *x, *y),
            Mismatch::Closed(k) => {
                let (ea, eb) = (element(ia, false, *k), element(ib, false, *k));
                (ea.is_some() || eb.is_some()).then(|| {
                    format!(
                        "stroke {} is {} and {}",
                        k + 1,
                        ea.unwrap_or_else(|| format!("drawn in `{na}`")),
                        eb.unwrap_or_else(|| format!("drawn in `{nb}`"))
                    )
                })
            }
        }
    }
}

/// Two key drawings corresponded: resampled to the same points, and for bound keys densified alike
/// and converted to relative coordinates on each key's reference skeleton (bound cels in-between in
/// relative coordinates).
fn corresponded(a: &Key, b: &Key, da: &Arc<Drawing>, db: &Arc<Drawing>) -> Result<Pair, Mismatch> {
    let (from, to) = correspond(da, db)?;
    let (from, to, bound) = match (&a.bound, &b.bound) {
        (Some(ba), Some(bb)) => {
            let (sa, sb) = (bind_step(da, &ba.reference), bind_step(db, &bb.reference));
            let (from, to) = densify_pair(&from, &to, sa, sb);
            let bound = (
                Bound {
                    reference: ba.reference.clone(),
                    rel: Arc::new(relative(&from, &ba.reference)),
                },
                Bound {
                    reference: bb.reference.clone(),
                    rel: Arc::new(relative(&to, &bb.reference)),
                },
            );
            (from, to, Some(bound))
        }
        _ => (from, to, None),
    };
    Ok(Pair {
        _keep: (da.clone(), db.clone()),
        from: Arc::new(from),
        to: Arc::new(to),
        bound,
    })
}
