//! A library of movements (the paper's last proposed extension): a control sequence saved in
//! normalized form, so that it can be superimposed on any skeleton with the same connection of bones
//! (pieces and node counts). The math is in `geom::motion`.
//!
//! Per control frame, per piece:
//! - `root`: the move of the first core node from its rest position, in units of the skeleton's
//!   **size**, the sum of the rest skeleton's core bone lengths over all its pieces (x right, y down);
//!   `(0, 0)` for an attached piece, whose root follows the node it is attached to;
//! - per bone `k` (1-based, from core node `k − 1` to `k`): `turn`, its angle relative to its parent
//!   bone (bone `k − 1`; for bone 1 the parent piece's bone into the node it is attached to — its bone 1
//!   at node C0 — or the film's x axis for a free piece) as a change from the rest skeleton, in degrees
//!   counter-clockwise on screen; `stretch`, its length over its rest length;
//! - per boundary node (`plus`, `minus`): its offset from its core node, in the frame of its bone (node
//!   0 and node 1 in bone 1's, node `k` in bone `k`'s), as a multiple of the rest offset in the rest
//!   bone's frame — a complex ratio `(along, across)`: `(1, 0)` is as at rest, `(2, 0)` twice as wide,
//!   `(0, 1)` turned a quarter. A rest offset of zero length (a pointed tip) has the bone's rest length
//!   along the bone as its unit instead.

use super::{Attach, PieceShape, Taper};
use glam::DVec2;

/// One bone at a control frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoneMotion {
    /// Degrees counter-clockwise on screen, relative to the parent bone, as a change from rest.
    pub turn: f64,
    /// Length over rest length.
    pub stretch: f64,
    /// The bone's end node's `plus` boundary node, as a complex ratio of its rest offset.
    pub plus: DVec2,
    /// The same for `minus`.
    pub minus: DVec2,
}

/// One piece at a control frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PieceMotion {
    /// The first core node's move from rest, in units of the skeleton's size.
    pub root: DVec2,
    /// The first node's boundary nodes, as ratios in bone 1's frame.
    pub plus: DVec2,
    pub minus: DVec2,
    pub bones: Vec<BoneMotion>,
}

/// A control frame in normalized form.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionKey {
    /// Frames after the motion's first control frame (which is 0).
    pub frame: u32,
    /// The law to the next control frame.
    pub taper: Taper,
    pub pieces: Vec<PieceMotion>,
}

/// A movement: control frames in normalized form, all of one shape, frames increasing from 0.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Motion {
    pub keys: Vec<MotionKey>,
    /// Per piece, the node of an earlier piece it is attached to.
    pub attach: Vec<Option<Attach>>,
}

impl Motion {
    /// The connection of bones: node count and attachment of each piece (as [`super::Skeleton::shape`]).
    pub fn shape(&self) -> Vec<PieceShape> {
        self.keys
            .first()
            .map(|k| {
                k.pieces
                    .iter()
                    .enumerate()
                    .map(|(i, p)| PieceShape {
                        nodes: p.bones.len() + 1,
                        attach: self.attach.get(i).copied().flatten(),
                    })
                    .collect()
            })
            .unwrap_or_default()
    }

    /// The motion as a `motion NAME { … }` block of the dope-sheet language, every number explained by a
    /// comment; `note` is a comment line on where it came from. Numbers keep 12 decimals.
    pub fn to_text(&self, name: &str, note: &str) -> String {
        let mut s = String::new();
        s.push_str(&format!("# {note}\n"));
        s.push_str(
            "# A movement in normalized form (inbetween's library of movements). Per control frame and piece:\n",
        );
        s.push_str("#   root (dx, dy): the first core node's move from rest, in units of the skeleton's size\n");
        s.push_str("#     (the sum of its rest core bone lengths), x right, y down;\n");
        s.push_str("#   plus / minus (along, across): a boundary node's offset from its core node as a complex\n");
        s.push_str("#     multiple of its rest offset, in its bone's own frame ((1, 0): as at rest);\n");
        s.push_str("#   bone K: turn = degrees counter-clockwise relative to its parent bone, a change from rest;\n");
        s.push_str("#     stretch = length / rest length; plus / minus of the bone's end node.\n");
        let shape: Vec<String> = self
            .shape()
            .iter()
            .map(|p| match p.attach {
                Some(a) => format!("{} attach {a}", p.nodes),
                None => p.nodes.to_string(),
            })
            .collect();
        let attached = if self.attach.iter().any(Option::is_some) {
            " (`attach P.N`: its first node on node CN of piece P)"
        } else {
            ""
        };
        s.push_str(&format!(
            "motion {name} {{\n  nodes {}  # core nodes of each piece{attached}\n",
            shape.join(" ")
        ));
        for key in &self.keys {
            s.push_str(&format!("  key {} {} {{\n", key.frame, key.taper.text()));
            for (i, p) in key.pieces.iter().enumerate() {
                let follows = match self.attach.get(i).copied().flatten() {
                    Some(a) => format!(
                        " (attached: its root follows node C{} of piece {})",
                        a.node,
                        a.piece + 1
                    ),
                    None => String::new(),
                };
                s.push_str(&format!(
                    "    root {} plus {} minus {}  # piece {}{follows}\n",
                    pt(p.root),
                    pt(p.plus),
                    pt(p.minus),
                    i + 1
                ));
                for (k, b) in p.bones.iter().enumerate() {
                    s.push_str(&format!(
                        "    bone {} turn {} stretch {} plus {} minus {}\n",
                        k + 1,
                        num(b.turn),
                        num(b.stretch),
                        pt(b.plus),
                        pt(b.minus)
                    ));
                }
            }
            s.push_str("  }\n");
        }
        s.push_str("}\n");
        s
    }
}

/// A number with at most 12 decimals, trailing zeros dropped, never `-0`.
fn num(x: f64) -> String {
    let t = format!("{x:.12}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" || t.is_empty() {
        "0".into()
    } else {
        t.into()
    }
}

fn pt(p: DVec2) -> String {
    format!("({}, {})", num(p.x), num(p.y))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_exact_to_12_decimals() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(-0.0000000000001), "0");
        assert_eq!(num(0.1 + 0.2), "0.3");
        assert_eq!(num(-12.5), "-12.5");
    }
}
