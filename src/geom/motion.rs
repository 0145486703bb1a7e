//! The library of movements' math (see `model::motion` for the normalized form): a control sequence's
//! poses normalized against a rest skeleton, and a motion applied to another skeleton with the same
//! connection of bones, keeping that skeleton's lengths and widths.

use crate::model::{BoneMotion, Motion, MotionKey, Piece, PieceMotion, Skeleton, Taper};
use glam::DVec2;

/// How a motion is applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Apply {
    /// Scales every change from rest (turns, root path, stretch and boundary ratios): 0 is the rest
    /// pose at every frame, 1 the motion as saved.
    pub amplitude: f64,
    /// The motion mirrored (see [`mirrored`]).
    pub mirror: bool,
}

impl Default for Apply {
    fn default() -> Apply {
        Apply {
            amplitude: 1.0,
            mirror: false,
        }
    }
}

/// The skeleton's size: the sum of its core bone lengths, over all pieces (the unit of `root`).
pub fn size(rest: &Skeleton) -> f64 {
    rest.pieces
        .iter()
        .flat_map(|p| p.core.windows(2).map(|w| w[0].distance(w[1])))
        .sum()
}

/// The bone whose frame node `j`'s boundary offsets are measured in: bone 0 for nodes 0 and 1.
fn bone_of(j: usize) -> usize {
    j.saturating_sub(1)
}

/// Angle in radians to the x axis, in the scene's coordinates (y down: positive is clockwise on screen).
fn angle(v: DVec2) -> f64 {
    v.y.atan2(v.x)
}

/// `a` wrapped to (−π, π].
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = a.rem_euclid(t);
    if r > std::f64::consts::PI { r - t } else { r }
}

fn cmul(a: DVec2, b: DVec2) -> DVec2 {
    DVec2::new(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x)
}

fn cdiv(a: DVec2, b: DVec2) -> DVec2 {
    let d = b.length_squared();
    DVec2::new(a.x * b.x + a.y * b.y, a.y * b.x - a.x * b.y) / d
}

/// The bone directions (unit) of a piece's core; a bone of zero length takes the previous one's (or x).
fn directions(core: &[DVec2]) -> Vec<DVec2> {
    let mut prev = DVec2::X;
    core.windows(2)
        .map(|w| {
            let d = w[1] - w[0];
            let l = d.length();
            if l > 0.0 {
                prev = d / l;
            }
            prev
        })
        .collect()
}

/// `v` in the frame of a bone with direction `u`: (along, across).
fn local(v: DVec2, u: DVec2) -> DVec2 {
    DVec2::new(v.dot(u), v.dot(u.perp()))
}

/// The inverse of [`local`].
fn global(v: DVec2, u: DVec2) -> DVec2 {
    u * v.x + u.perp() * v.y
}

/// A node's rest offset in its rest bone's frame: the unit of its ratio (the bone's rest length along
/// the bone where the offset has no length).
fn unit(offset: DVec2, u: DVec2, bone_length: f64, scale: f64) -> DVec2 {
    let o = local(offset, u);
    if o.length() > 1e-12 * scale {
        o
    } else {
        DVec2::new(bone_length.max(1e-300), 0.0)
    }
}

/// The control poses (frames and laws) as a motion, normalized against `rest` (same shape as every
/// pose). Frames are counted from the first pose's.
pub fn normalize(poses: &[(u32, Taper, &Skeleton)], rest: &Skeleton) -> Motion {
    let size = size(rest);
    let first = poses.first().map_or(0, |p| p.0);
    let keys = poses
        .iter()
        .map(|(frame, taper, pose)| MotionKey {
            frame: frame - first,
            taper: *taper,
            pieces: pose
                .pieces
                .iter()
                .zip(&rest.pieces)
                .map(|(p, r)| normalize_piece(p, r, size))
                .collect(),
        })
        .collect();
    Motion { keys }
}

fn normalize_piece(p: &Piece, r: &Piece, size: f64) -> PieceMotion {
    let (up, ur) = (directions(&p.core), directions(&r.core));
    let lengths = |c: &[DVec2]| c.windows(2).map(|w| w[0].distance(w[1])).collect::<Vec<_>>();
    let (lp, lr) = (lengths(&p.core), lengths(&r.core));
    let ratio = |j: usize, bp: DVec2, br: DVec2| {
        let b = bone_of(j);
        cdiv(local(bp - p.core[j], up[b]), unit(br - r.core[j], ur[b], lr[b], size))
    };
    let mut bones = Vec::new();
    for k in 0..up.len() {
        let rel = |u: &[DVec2]| angle(u[k]) - if k == 0 { 0.0 } else { angle(u[k - 1]) };
        let turn = -wrap(rel(&up) - rel(&ur)).to_degrees();
        bones.push(BoneMotion {
            turn,
            stretch: if lr[k] > 0.0 { lp[k] / lr[k] } else { 1.0 },
            plus: ratio(k + 1, p.plus[k + 1], r.plus[k + 1]),
            minus: ratio(k + 1, p.minus[k + 1], r.minus[k + 1]),
        });
    }
    PieceMotion {
        root: (p.core[0] - r.core[0]) / size,
        plus: ratio(0, p.plus[0], r.plus[0]),
        minus: ratio(0, p.minus[0], r.minus[0]),
        bones,
    }
}

/// The motion mirrored: every turn reversed, the root path reflected across the line of the rest
/// skeleton's first bone (`axis`, a unit direction), and `plus` and `minus` exchanging their ratios,
/// conjugated (a boundary node turned towards the core on one side turns so on the other). Mirrored twice
/// it is the motion itself.
pub fn mirrored(motion: &Motion, axis: DVec2) -> Motion {
    let conj = |v: DVec2| DVec2::new(v.x, -v.y);
    let mut m = motion.clone();
    for key in &mut m.keys {
        for p in &mut key.pieces {
            p.root = 2.0 * p.root.dot(axis) * axis - p.root;
            (p.plus, p.minus) = (conj(p.minus), conj(p.plus));
            for b in &mut p.bones {
                b.turn = -b.turn;
                (b.plus, b.minus) = (conj(b.minus), conj(b.plus));
            }
        }
    }
    m
}

/// The direction of the skeleton's first bone (the mirror's axis), x where it has no length.
pub fn first_bone(rest: &Skeleton) -> DVec2 {
    rest.pieces.first().map_or(DVec2::X, |p| directions(&p.core)[0])
}

/// The pose of `rest` (same shape as the motion) at each of the motion's control frames.
pub fn apply(motion: &Motion, rest: &Skeleton, how: Apply) -> Vec<Skeleton> {
    let motion = if how.mirror {
        mirrored(motion, first_bone(rest))
    } else {
        motion.clone()
    };
    let size = size(rest);
    let a = how.amplitude;
    let toward = |v: DVec2| DVec2::X + (v - DVec2::X) * a;
    motion
        .keys
        .iter()
        .map(|key| Skeleton {
            pieces: key
                .pieces
                .iter()
                .zip(&rest.pieces)
                .map(|(m, r)| {
                    let ur = directions(&r.core);
                    let lr: Vec<f64> = r.core.windows(2).map(|w| w[0].distance(w[1])).collect();
                    let mut core = vec![r.core[0] + m.root * size * a];
                    let mut dirs = Vec::new();
                    let mut theta = 0.0;
                    for (k, b) in m.bones.iter().enumerate() {
                        let rel = angle(ur[k]) - if k == 0 { 0.0 } else { angle(ur[k - 1]) };
                        theta += rel - (b.turn * a).to_radians();
                        let u = DVec2::new(theta.cos(), theta.sin());
                        let length = lr[k] * (1.0 + (b.stretch - 1.0) * a);
                        core.push(core[k] + u * length);
                        dirs.push(u);
                    }
                    let side = |j: usize, z: DVec2, rb: DVec2| {
                        let b = bone_of(j);
                        let o = cmul(unit(rb - r.core[j], ur[b], lr[b], size), toward(z));
                        core[j] + global(o, dirs[b])
                    };
                    let (mut plus, mut minus) = (vec![side(0, m.plus, r.plus[0])], vec![side(0, m.minus, r.minus[0])]);
                    for (k, b) in m.bones.iter().enumerate() {
                        plus.push(side(k + 1, b.plus, r.plus[k + 1]));
                        minus.push(side(k + 1, b.minus, r.minus[k + 1]));
                    }
                    Piece { core, plus, minus }
                })
                .collect(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm(x: f64, lengths: &[f64], width: f64) -> Skeleton {
        let mut core = vec![DVec2::new(x, 200.0)];
        for l in lengths {
            let last = *core.last().unwrap();
            core.push(last - DVec2::new(0.0, *l));
        }
        let plus = core.iter().map(|c| *c - DVec2::new(width, 0.0)).collect();
        let minus = core.iter().map(|c| *c + DVec2::new(width, 0.0)).collect();
        Skeleton {
            pieces: vec![Piece { core, plus, minus }],
        }
    }

    fn bent(rest: &Skeleton) -> Skeleton {
        let mut p = rest.pieces[0].clone();
        let t = glam::DAffine2::from_angle_translation(0.4, DVec2::new(3.0, -2.0));
        for v in p.core.iter_mut().chain(&mut p.plus).chain(&mut p.minus).skip(1) {
            *v = t.transform_point2(*v);
        }
        Skeleton { pieces: vec![p] }
    }

    fn close(a: &Skeleton, b: &Skeleton, tol: f64) -> bool {
        a.flatten().iter().zip(b.flatten()).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn size_is_the_sum_of_core_bone_lengths() {
        assert_eq!(size(&arm(0.0, &[60.0, 40.0], 10.0)), 100.0);
    }

    #[test]
    fn the_rest_pose_is_all_ones_and_zeros() {
        let rest = arm(100.0, &[60.0, 60.0, 60.0], 20.0);
        let m = normalize(&[(4, Taper::Linear, &rest)], &rest);
        assert_eq!(m.keys[0].frame, 0);
        let p = &m.keys[0].pieces[0];
        assert_eq!(p.root, DVec2::ZERO);
        for b in &p.bones {
            assert!(b.turn.abs() < 1e-12 && (b.stretch - 1.0).abs() < 1e-12);
            assert!((b.plus - DVec2::X).length() < 1e-12 && (b.minus - DVec2::X).length() < 1e-12);
        }
    }

    #[test]
    fn normalize_then_apply_reproduces_the_pose() {
        let rest = arm(100.0, &[60.0, 50.0, 40.0], 20.0);
        let pose = bent(&rest);
        let m = normalize(&[(0, Taper::Smooth, &pose)], &rest);
        assert!(close(&apply(&m, &rest, Apply::default())[0], &pose, 1e-9));
        assert!(close(
            &apply(
                &m,
                &rest,
                Apply {
                    amplitude: 0.0,
                    mirror: false
                }
            )[0],
            &rest,
            1e-9
        ));
    }

    #[test]
    fn a_turn_at_a_joint_is_counter_clockwise_on_screen() {
        let rest = arm(0.0, &[10.0, 10.0], 2.0);
        let mut pose = rest.clone();
        pose.pieces[0].core[2] = DVec2::new(-10.0, 190.0); // up, then left: a left (ccw) turn
        let m = normalize(&[(0, Taper::Linear, &pose)], &rest);
        assert!((m.keys[0].pieces[0].bones[1].turn - 90.0).abs() < 1e-9);
    }

    #[test]
    fn mirrored_twice_is_the_motion() {
        let rest = arm(100.0, &[60.0, 50.0], 20.0);
        let pose = bent(&rest);
        let m = normalize(&[(0, Taper::Linear, &pose)], &rest);
        let axis = first_bone(&rest);
        let twice = mirrored(&mirrored(&m, axis), axis);
        let (a, b) = (
            apply(&twice, &rest, Apply::default()),
            apply(&m, &rest, Apply::default()),
        );
        assert!(close(&a[0], &b[0], 1e-9));
    }
}
