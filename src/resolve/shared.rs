//! What resolving computes once and every cel that needs it shares: each key drawing bound to a
//! reference skeleton (`bind`), each corresponded pair of key drawings (`cel`).

use crate::model::{Bound, Drawing, Rel, Skeleton};
use std::collections::HashMap;
use std::sync::Arc;

/// What resolving computes once and every cel that needs it shares, keyed by the identity of the
/// drawings and skeletons it was computed from (the `Arc`s kept in the value, so an address is never
/// reused while the entry lives).
#[derive(Default)]
pub(super) struct Shared {
    /// (drawing, reference skeleton) → the drawing densified for binding and its relative coordinates.
    pub(super) bindings: HashMap<(usize, usize), BoundDrawing>,
    /// (drawing from, drawing to, their reference skeletons or 0) → the corresponded, densified pair and
    /// its relative coordinates.
    pub(super) pairs: HashMap<(usize, usize, usize, usize), Pair>,
}

/// A key drawing bound to a reference skeleton: densified for binding, with its relative coordinates
/// and whether any of its points lies inside the skeleton.
pub(super) struct BoundDrawing {
    pub(super) _keep: (Arc<Drawing>, Arc<Skeleton>),
    pub(super) drawing: Arc<Drawing>,
    pub(super) rel: Arc<Vec<Rel>>,
    pub(super) inside: bool,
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
