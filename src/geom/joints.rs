//! Skeletons in-betweened as skeletons (`joints`): poses → joint values (the layout of
//! [`model::Joints`](crate::model::Joints)), computed once in `resolve`, and joint values → a pose,
//! per frame. Pieces are posed in order as [`super::motion::apply`] poses them, so an attached piece's
//! root and first bone follow its parent's posed node and bone.

use super::motion::{angle, bone_of, directions, global, local, wrap};
use crate::model::{Piece, PieceShape, Skeleton};
use glam::DVec2;

/// An offset shorter than this (scene pixels) has no angle of its own: it takes a neighbour pose's.
const NO_LENGTH: f64 = 1e-12;

/// Where piece `i`'s values start, for each piece of `shape` (6 values per core node), and the total.
fn starts(shape: &[PieceShape]) -> (Vec<usize>, usize) {
    let mut at = 0;
    let starts = shape
        .iter()
        .map(|p| {
            let s = at;
            at += 6 * p.nodes;
            s
        })
        .collect();
    (starts, at)
}

/// The values of one pose, each angle wrapped to (−π, π].
fn values(pose: &Skeleton) -> Vec<f64> {
    let dirs: Vec<Vec<DVec2>> = pose.pieces.iter().map(|p| directions(&p.core)).collect();
    let mut out = Vec::new();
    for (i, p) in pose.pieces.iter().enumerate() {
        let parent = p.attach.map_or(0.0, |a| angle(dirs[a.piece][bone_of(a.node)]));
        let u = &dirs[i];
        out.extend([p.core[0].x, p.core[0].y]);
        for k in 0..u.len() {
            let from = if k == 0 { parent } else { angle(u[k - 1]) };
            out.extend([wrap(angle(u[k]) - from), p.core[k].distance(p.core[k + 1])]);
        }
        for j in 0..p.core.len() {
            for side in [p.plus[j], p.minus[j]] {
                let o = local(side - p.core[j], u[bone_of(j)]);
                out.extend([o.length(), angle(o)]);
            }
        }
    }
    out
}

/// Whether value `v` of a piece of `nodes` core nodes (counted from the piece's start) is an angle, and
/// for an offset's angle, the index of its length (one before it).
fn kind(v: usize, nodes: usize) -> Slot {
    let bones_end = 2 + 2 * (nodes - 1);
    match v {
        0 | 1 => Slot::Plain,
        v if v < bones_end => {
            if v % 2 == 0 {
                Slot::Turn
            } else {
                Slot::Plain
            }
        }
        v if (v - bones_end) % 2 == 1 => Slot::OffsetAngle,
        _ => Slot::Plain,
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Slot {
    Plain,
    Turn,
    OffsetAngle,
}

/// The joint values of poses of one shape (the first's), in order: each angle unwrapped, so that it
/// moves less than half a turn from one pose to the next (exactly half a turn: clockwise on screen, the
/// positive way in the film's y-down coordinates) and the moves add up. An offset of no length takes
/// the angle of the nearest pose where it has one (the later first), so it grows out straight.
pub fn joint_values(poses: &[&Skeleton]) -> Vec<Vec<f64>> {
    let Some(first) = poses.first() else { return Vec::new() };
    let shape = first.shape();
    let (starts, _) = starts(&shape);
    let mut keys: Vec<Vec<f64>> = poses.iter().map(|p| values(p)).collect();
    for (p, start) in shape.iter().zip(&starts) {
        for v in 0..6 * p.nodes {
            let slot = start + v;
            match kind(v, p.nodes) {
                Slot::Plain => continue,
                Slot::OffsetAngle => fill_angles(&mut keys, slot),
                Slot::Turn => {}
            }
            for i in 1..keys.len() {
                let prev = keys[i - 1][slot];
                keys[i][slot] = prev + wrap(keys[i][slot] - prev);
            }
        }
    }
    keys
}

/// For the offset whose angle is value `slot` (its length the one before): where the offset has no
/// length, the angle of the nearest pose where it has (the later first), else 0.
fn fill_angles(keys: &mut [Vec<f64>], slot: usize) {
    let has = |k: &Vec<f64>| k[slot - 1] > NO_LENGTH;
    let given: Vec<usize> = (0..keys.len()).filter(|i| has(&keys[*i])).collect();
    for i in 0..keys.len() {
        if has(&keys[i]) {
            continue;
        }
        let nearest = given
            .iter()
            .min_by_key(|g| ((**g as i64 - i as i64).abs(), **g < i))
            .map_or(0.0, |g| keys[*g][slot]);
        keys[i][slot] = nearest;
    }
}

/// The pose of joint values `v` (laid out by `shape`): pieces in order, each free piece's root where
/// its values put it, an attached piece's on its parent's posed node, each bone turned from its parent
/// bone's posed direction.
pub fn pose_joints(shape: &[PieceShape], v: &[f64]) -> Skeleton {
    let (starts, _) = starts(shape);
    let mut pieces: Vec<Piece> = Vec::with_capacity(shape.len());
    let mut posed: Vec<Vec<DVec2>> = Vec::with_capacity(shape.len());
    for (p, start) in shape.iter().zip(starts) {
        let v = &v[start..start + 6 * p.nodes];
        let (root, mut theta) = match p.attach {
            Some(a) => (pieces[a.piece].core[a.node], angle(posed[a.piece][bone_of(a.node)])),
            None => (DVec2::new(v[0], v[1]), 0.0),
        };
        let mut core = Vec::with_capacity(p.nodes);
        let mut dirs = Vec::with_capacity(p.nodes - 1);
        core.push(root);
        for k in 0..p.nodes - 1 {
            theta += v[2 + 2 * k];
            let (sin, cos) = theta.sin_cos();
            let u = DVec2::new(cos, sin);
            core.push(core[k] + u * v[3 + 2 * k]);
            dirs.push(u);
        }
        let offsets = &v[2 * p.nodes..];
        let side = |j: usize, s: usize| {
            let (length, turn) = (offsets[4 * j + 2 * s], offsets[4 * j + 2 * s + 1]);
            let (sin, cos) = turn.sin_cos();
            core[j] + global(DVec2::new(cos, sin) * length, dirs[bone_of(j)])
        };
        let plus = (0..p.nodes).map(|j| side(j, 0)).collect();
        let minus = (0..p.nodes).map(|j| side(j, 1)).collect();
        pieces.push(Piece {
            core,
            plus,
            minus,
            attach: p.attach,
        });
        posed.push(dirs);
    }
    Skeleton { pieces }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Attach;

    fn piece(core: &[(f64, f64)], width: f64, attach: Option<Attach>) -> Piece {
        let core: Vec<DVec2> = core.iter().map(|(x, y)| DVec2::new(*x, *y)).collect();
        let dirs = directions(&core);
        let n = |j: usize| dirs[bone_of(j)].perp() * width;
        Piece {
            plus: core.iter().enumerate().map(|(j, c)| *c + n(j)).collect(),
            minus: core.iter().enumerate().map(|(j, c)| *c - n(j)).collect(),
            core,
            attach,
        }
    }

    #[test]
    fn values_then_pose_is_the_pose() {
        let s = Skeleton {
            pieces: vec![
                piece(&[(10.0, 10.0), (60.0, 20.0), (90.0, 70.0)], 5.0, None),
                piece(&[(60.0, 20.0), (40.0, -10.0)], 3.0, Some(Attach { piece: 0, node: 1 })),
            ],
        };
        let v = joint_values(&[&s]);
        let back = pose_joints(&s.shape(), &v[0]);
        for (a, b) in s.flatten().iter().zip(back.flatten()) {
            assert!((a - b).abs() < 1e-12, "{a} ≠ {b}");
        }
    }

    #[test]
    fn angles_unwrap_from_pose_to_pose() {
        let at = |deg: f64| {
            let (s, c) = deg.to_radians().sin_cos();
            Skeleton {
                pieces: vec![piece(&[(0.0, 0.0), (100.0 * c, 100.0 * s)], 5.0, None)],
            }
        };
        let poses = [at(0.0), at(120.0), at(240.0), at(360.0)];
        let v = joint_values(&poses.iter().collect::<Vec<_>>());
        let turns: Vec<f64> = v.iter().map(|k| k[2].to_degrees()).collect();
        for (t, want) in turns.iter().zip([0.0, 120.0, 240.0, 360.0]) {
            assert!((t - want).abs() < 1e-9, "{turns:?}");
        }
    }

    #[test]
    fn a_pointed_tip_takes_its_neighbours_angle() {
        let mut tip = piece(&[(0.0, 0.0), (100.0, 0.0)], 5.0, None);
        tip.plus[1] = tip.core[1];
        let wide = piece(&[(0.0, 0.0), (100.0, 0.0)], 5.0, None);
        let (a, b) = (Skeleton { pieces: vec![tip] }, Skeleton { pieces: vec![wide] });
        let v = joint_values(&[&a, &b]);
        // Node 1's plus offset: its length 0 in the first pose, its angle the second pose's.
        let at = 2 * 2 + 4;
        assert_eq!(v[0][at], 0.0);
        assert_eq!(v[0][at + 1], v[1][at + 1]);
    }
}
