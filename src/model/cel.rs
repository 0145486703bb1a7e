//! Cels and their timelines: key frames, the intervals between them (corresponding drawings), and the
//! binding of a cel to skeleton control.

use super::{Akima, Control, Drawing, Rel, Skeleton, Taper};
use crate::diag::Span;
use glam::DVec2;
use std::sync::Arc;

#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    pub drawing: Arc<Drawing>,
    pub angle: f64,
    pub pivot: DVec2,
}

/// A key frame of a cel.
#[derive(Debug, Clone)]
pub struct Key {
    pub frame: u32,
    pub drawing_name: String,
    pub pose: Pose,
    /// The law from this key to the next.
    pub taper: Taper,
    /// The key statement (inside a sequence, for played keys).
    pub span: Span,
    /// Where the key lands in the cel's timeline: the key itself, or the `play` that brought it.
    pub placed: Span,
    /// For a skeleton-bound cel: the key drawing's reference skeleton and the relative coordinates of
    /// its points on it (in [`tween::flatten`] order), converted once here.
    pub bound: Option<Bound>,
}

/// A drawing's points in relative coordinates on its reference skeleton.
#[derive(Debug, Clone)]
pub struct Bound {
    pub reference: Arc<Skeleton>,
    pub rel: Arc<Vec<Rel>>,
}

/// The in-betweens from key `i` to key `i + 1` of a cel: both drawings resampled to corresponding points.
#[derive(Debug, Clone)]
pub struct Interval {
    pub start: u32,
    pub end: u32,
    pub taper: Taper,
    /// Shared by every cel that in-betweens the same pair of drawings (on the same reference skeletons).
    pub from: Arc<Drawing>,
    pub to: Arc<Drawing>,
    pub angle: (f64, f64),
    pub pivot: (DVec2, DVec2),
    /// For `smooth` runs: Akima curves through the run's keys, one per point coordinate (x then y,
    /// strokes then fills, in order), over absolute frame numbers; `None` for pairwise laws.
    pub smooth: Option<Arc<SmoothRun>>,
    /// For a skeleton-bound cel: relative coordinates of `from` and `to` on their keys' reference
    /// skeletons, and those skeletons (a cel without a control sequence shows their in-between).
    pub bound: Option<(Bound, Bound)>,
}

/// Akima curves through three or more keys, for every point of corresponding drawings.
#[derive(Debug, Clone)]
pub struct SmoothRun {
    /// One curve per coordinate, in the order of [`tween::flatten`].
    pub curves: Vec<Akima>,
    /// The same resampled layout all keys of the run share (point counts, widths and colours of the
    /// first key; widths and colours still interpolate pairwise).
    pub layout: Drawing,
}

/// One plane of the cel sandwich.
#[derive(Debug, Clone)]
pub struct Cel {
    pub name: String,
    pub level: u32,
    pub span: Span,
    pub keys: Vec<Key>,
    /// `intervals[i]` runs from `keys[i]` to `keys[i + 1]`.
    pub intervals: Vec<Interval>,
    /// The control sequence giving a skeleton-bound cel's skeleton at every frame.
    pub control: Option<Arc<Control>>,
    /// Whether the cel is bound to a skeleton (then every key has `bound`).
    pub rigged: bool,
    /// `joints` on a bound cel without a control sequence: its keys' reference skeletons as joint
    /// values (one per key), in-betweened so; `None` in-betweens them node by node (`positions`).
    pub joints: Option<Arc<super::Joints>>,
}
