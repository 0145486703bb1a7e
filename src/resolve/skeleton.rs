//! Skeletons: pieces (core and boundaries of equal node counts), their attachments, and the words for
//! a connection of bones that shape mismatches are reported in.

use super::Resolver;
use crate::diag::Span;
use crate::model::{Attach, Piece, PieceShape, Skeleton};
use crate::syntax::{NodeRef, PieceAst, SkeletonAst, Spanned};
use glam::DVec2;
use std::collections::HashMap;
use std::sync::Arc;

/// Resolved skeletons by name, with where each is defined (`None`: had errors, already reported).
pub(super) type Skeletons = HashMap<String, (Span, Option<Arc<Skeleton>>)>;

/// A control frame's pose: `None` when it had errors (reported).
pub(super) type Pose = Option<Arc<Skeleton>>;

impl Resolver {
    /// Skeletons by name (a second definition reported), each checked.
    pub(super) fn skeletons(&mut self, asts: &[&SkeletonAst]) -> Skeletons {
        let mut skeletons: Skeletons = HashMap::new();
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
}

/// How far an attached piece's first core node may lie from its parent node (scene pixels): what the
/// same point typed twice, or exported with 12 decimals, may differ by.
const ATTACH_TOLERANCE: f64 = 1e-6;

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
