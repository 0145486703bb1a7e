//! Skeletons and control sequences: the paper's rubber sheet as data. A skeleton is one or more
//! pieces; a piece is a core polyline `C0..Cn` (the L axis, W = 0) with a positive boundary `B+0..B+n`
//! (W = +1) and a negative one `B-0..B-n` (W = −1). The coordinate math is in `geom::rubber`, the
//! skeleton of a frame in `frame::skeleton`.

use super::{Akima, Camera, Taper};
use crate::diag::Span;
use glam::DVec2;
use std::sync::Arc;

/// One unbroken piece of a skeleton: core and boundaries with equal node counts (at least 2).
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    pub core: Vec<DVec2>,
    pub plus: Vec<DVec2>,
    pub minus: Vec<DVec2>,
    /// The node of an earlier piece this piece's first core node is attached to (`core attach 1.2`):
    /// the connection of bones that makes a character a tree of chains. The piece keeps its own L
    /// space; the attachment is what a motion (`geom::motion`) turns it about.
    pub attach: Option<Attach>,
}

/// A piece's attachment: node `node` (C0 = 0) of piece `piece` (0-based), an earlier piece.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Attach {
    pub piece: usize,
    pub node: usize,
}

impl std::fmt::Display for Attach {
    /// As a scene writes it: `1.2` is piece 1 (counted from 1, as messages count pieces), node C2.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}", self.piece + 1, self.node)
    }
}

/// The connection of bones of one piece: its core node count and its attachment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PieceShape {
    pub nodes: usize,
    pub attach: Option<Attach>,
}

/// A skeleton: its pieces. Poses of one skeleton share its structure (pieces and node counts).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Skeleton {
    pub pieces: Vec<Piece>,
}

/// Where a point lies on a skeleton.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rel {
    /// In piece `piece` at `l` (quad index + fraction along it) and `w` (−1..1 across it).
    Inside { piece: u32, l: f64, w: f64 },
    /// In no quad: the point keeps its absolute position.
    Outside,
}

impl Skeleton {
    /// The structure (the connection of bones): node count and attachment of each piece.
    pub fn shape(&self) -> Vec<PieceShape> {
        self.pieces
            .iter()
            .map(|p| PieceShape {
                nodes: p.core.len(),
                attach: p.attach,
            })
            .collect()
    }

    /// Node-wise `self + (other − self)·s` (same shape).
    pub fn lerp(&self, other: &Skeleton, s: f64) -> Skeleton {
        let mix = |a: &[DVec2], b: &[DVec2]| a.iter().zip(b).map(|(p, q)| p.lerp(*q, s)).collect();
        Skeleton {
            pieces: self
                .pieces
                .iter()
                .zip(&other.pieces)
                .map(|(a, b)| Piece {
                    core: mix(&a.core, &b.core),
                    plus: mix(&a.plus, &b.plus),
                    minus: mix(&a.minus, &b.minus),
                    attach: a.attach,
                })
                .collect(),
        }
    }

    /// Every node coordinate in one list (piece by piece: core, plus, minus; x then y).
    pub fn flatten(&self) -> Vec<f64> {
        self.pieces
            .iter()
            .flat_map(|p| p.core.iter().chain(&p.plus).chain(&p.minus))
            .flat_map(|v| [v.x, v.y])
            .collect()
    }

    /// The same shape with node coordinates taken from a flat list (the inverse of [`Skeleton::flatten`]).
    pub fn with_coords(&self, coords: &[f64]) -> Skeleton {
        let mut it = coords.chunks_exact(2).map(|c| DVec2::new(c[0], c[1]));
        let mut take = |n: usize| (0..n).map(|_| it.next().unwrap_or(DVec2::ZERO)).collect::<Vec<_>>();
        Skeleton {
            pieces: self
                .pieces
                .iter()
                .map(|p| {
                    let n = p.core.len();
                    Piece {
                        core: take(n),
                        plus: take(n),
                        minus: take(n),
                        attach: p.attach,
                    }
                })
                .collect(),
        }
    }

    /// Every node moved by an affine transform.
    pub fn transformed(&self, t: &glam::DAffine2) -> Skeleton {
        let map = |pts: &[DVec2]| pts.iter().map(|p| t.transform_point2(*p)).collect();
        Skeleton {
            pieces: self
                .pieces
                .iter()
                .map(|p| Piece {
                    core: map(&p.core),
                    plus: map(&p.plus),
                    minus: map(&p.minus),
                    attach: p.attach,
                })
                .collect(),
        }
    }

    /// The length of the shortest core edge (bone).
    pub fn shortest_bone(&self) -> f64 {
        self.pieces
            .iter()
            .flat_map(|p| p.core.windows(2).map(|w| w[0].distance(w[1])))
            .fold(f64::INFINITY, f64::min)
    }
}

/// A skeleton pose at a control frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlKey {
    pub frame: u32,
    pub pose: Arc<Skeleton>,
    /// The law from this control frame to the next.
    pub taper: Taper,
    /// The control frame's statement (or the hold that copied it), for warnings about its pose.
    pub span: Span,
}

/// How skeleton poses in-between (`positions` or `joints`, written after a control sequence's name or
/// among a cel's options).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// The paper's: every node (core and boundaries) in a straight line, x and y with the law.
    #[default]
    Positions,
    /// As a skeleton: each bone turns about its joint (the shorter way from pose to pose) and keeps its
    /// length times its in-betweened stretch (see [`Joints`]).
    Joints,
}

/// Poses in-betweened by joints, in the terms of a motion (`geom::joints` computes them once in
/// `resolve`; a frame only evaluates and poses them). Per pose, per piece of `n` core nodes, `6n`
/// values: its root (`x`, `y`: the first core node; an attached piece's follows its parent node), per
/// bone its angle relative to its parent bone (radians; for bone 1 the parent piece's bone into the
/// node it is attached to, or the film's x axis) and its length, per core node the offset of its `plus`
/// and of its `minus` node in its bone's frame (nodes 0 and 1 in bone 1's), as a length and an angle.
/// Each angle is unwrapped from pose to pose: it goes the shorter way (less than half a turn) from one
/// pose to the next, and the steps add up, so poses a third of a turn apart make a full turn.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Joints {
    /// The connection of bones the values are laid out by.
    pub shape: Vec<PieceShape>,
    /// Per pose, the values.
    pub keys: Vec<Vec<f64>>,
    /// Per interval: Akima curves of every value through its run of three or more `smooth` poses.
    pub smooth: Vec<Option<Arc<Vec<Akima>>>>,
}

impl Joints {
    /// Joint values of poses at `frames`, with the laws from each to the next (smooth runs built).
    pub fn new(shape: Vec<PieceShape>, keys: Vec<Vec<f64>>, frames: &[u32], tapers: &[Taper]) -> Joints {
        let smooth = smooth_curves(frames, tapers, &keys);
        Joints { shape, keys, smooth }
    }

    /// The values at `frame` in interval `i` (from pose `i` to `i + 1`), `s` the law's weight there.
    pub fn values(&self, i: usize, frame: f64, s: f64) -> Vec<f64> {
        if let Some(Some(curves)) = self.smooth.get(i) {
            return curves.iter().map(|c| c.eval(frame)).collect();
        }
        let (a, b) = (&self.keys[i], &self.keys[i + 1]);
        a.iter().zip(b).map(|(x, y)| x + (y - x) * s).collect()
    }
}

/// Per interval of keys at `frames` with the laws `tapers` (interval `i` from key `i` to `i + 1`): the
/// Akima curves of every value through its run of three or more `smooth` keys, if it is in one.
fn smooth_curves(frames: &[u32], tapers: &[Taper], values: &[Vec<f64>]) -> Vec<Option<Arc<Vec<Akima>>>> {
    let mut smooth = vec![None; tapers.len()];
    for (i, j) in super::taper::smooth_runs(tapers) {
        let x: Vec<f64> = frames[i..=j].iter().map(|f| f64::from(*f)).collect();
        let run = &values[i..=j];
        let curves: Vec<Akima> = (0..run[0].len())
            .map(|c| Akima::new(&x, &run.iter().map(|k| k[c]).collect::<Vec<_>>()))
            .collect();
        let curves = Arc::new(curves);
        for slot in &mut smooth[i..j] {
            *slot = Some(curves.clone());
        }
    }
    smooth
}

/// A control sequence: skeleton poses at control frames, checked to share one shape.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Control {
    pub name: String,
    pub keys: Vec<ControlKey>,
    /// Per interval: Akima curves of every node coordinate through its run of three or more `smooth`
    /// control frames, if it is in one.
    pub smooth: Vec<Option<Arc<Vec<Akima>>>>,
    /// Camera moves applied to the skeleton (the paper's proposed extension): the poses are moved,
    /// so every image bound to the sequence follows without its drawings being touched.
    pub camera: Option<ControlCamera>,
    /// `joints`: the poses as joint values, in-betweened so; `None` for `positions` (node by node).
    pub joints: Option<Arc<Joints>>,
}

/// A camera on a control sequence: its keys, and the pivot its zoom and rotation turn about.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ControlCamera {
    pub camera: Camera,
    pub pivot: DVec2,
}

impl Control {
    /// Builds the smooth runs (see [`super::taper::smooth_runs`]); in-betweened by `positions`.
    pub fn new(name: String, keys: Vec<ControlKey>) -> Control {
        let tapers: Vec<Taper> = keys.iter().skip(1).zip(&keys).map(|(_, a)| a.taper).collect();
        let frames: Vec<u32> = keys.iter().map(|k| k.frame).collect();
        let coords: Vec<Vec<f64>> = keys.iter().map(|k| k.pose.flatten()).collect();
        let smooth = smooth_curves(&frames, &tapers, &coords);
        Control {
            name,
            keys,
            smooth,
            camera: None,
            joints: None,
        }
    }

    /// The laws of the intervals (interval `i` from control frame `i` to `i + 1`).
    pub fn tapers(&self) -> Vec<Taper> {
        self.keys.iter().skip(1).zip(&self.keys).map(|(_, a)| a.taper).collect()
    }
}
