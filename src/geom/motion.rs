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
    /// The free pieces' roots follow the motion's root path (`root off` clears it: the roots stay
    /// where the skeleton has them, the bones still turn and stretch).
    pub root: bool,
}

impl Default for Apply {
    fn default() -> Apply {
        Apply {
            amplitude: 1.0,
            mirror: false,
            root: true,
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
pub(super) fn bone_of(j: usize) -> usize {
    j.saturating_sub(1)
}

/// Angle in radians to the x axis, in the scene's coordinates (y down: positive is clockwise on screen).
pub(super) fn angle(v: DVec2) -> f64 {
    v.y.atan2(v.x)
}

/// `a` wrapped to (−π, π].
pub(super) fn wrap(a: f64) -> f64 {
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

/// The bone lengths of a piece's core.
fn lengths(core: &[DVec2]) -> Vec<f64> {
    core.windows(2).map(|w| w[0].distance(w[1])).collect()
}

/// The bone directions (unit) of a piece's core; a bone of zero length takes the previous one's (or x).
pub(super) fn directions(core: &[DVec2]) -> Vec<DVec2> {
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
pub(super) fn local(v: DVec2, u: DVec2) -> DVec2 {
    DVec2::new(v.dot(u), v.dot(u.perp()))
}

/// The inverse of [`local`].
pub(super) fn global(v: DVec2, u: DVec2) -> DVec2 {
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
    let rest_dirs: Vec<Vec<DVec2>> = rest.pieces.iter().map(|r| directions(&r.core)).collect();
    let keys = poses
        .iter()
        .map(|(frame, taper, pose)| {
            let dirs: Vec<Vec<DVec2>> = pose.pieces.iter().map(|p| directions(&p.core)).collect();
            MotionKey {
                frame: frame - first,
                taper: *taper,
                pieces: pose
                    .pieces
                    .iter()
                    .zip(&rest.pieces)
                    .enumerate()
                    .map(|(i, (p, r))| {
                        // The parent bone's angle, in the pose and at rest: the film's x axis for a free piece.
                        let parent = |d: &[Vec<DVec2>]| r.attach.map_or(0.0, |a| angle(d[a.piece][bone_of(a.node)]));
                        normalize_piece(p, r, size, [parent(&dirs), parent(&rest_dirs)], &dirs[i], &rest_dirs[i])
                    })
                    .collect(),
            }
        })
        .collect();
    Motion {
        keys,
        attach: rest.pieces.iter().map(|p| p.attach).collect(),
    }
}

/// One piece of a pose in normalized form; `parent` is the angle of the bone its first bone turns
/// relative to, in the pose and at rest; `up`, `ur` its bone directions in the pose and at rest.
fn normalize_piece(p: &Piece, r: &Piece, size: f64, parent: [f64; 2], up: &[DVec2], ur: &[DVec2]) -> PieceMotion {
    let (lp, lr) = (lengths(&p.core), lengths(&r.core));
    let ratio = |j: usize, bp: DVec2, br: DVec2| {
        let b = bone_of(j);
        cdiv(local(bp - p.core[j], up[b]), unit(br - r.core[j], ur[b], lr[b], size))
    };
    let mut bones = Vec::new();
    for k in 0..up.len() {
        let rel = |u: &[DVec2], parent: f64| angle(u[k]) - if k == 0 { parent } else { angle(u[k - 1]) };
        let turn = -wrap(rel(up, parent[0]) - rel(ur, parent[1])).to_degrees();
        bones.push(BoneMotion {
            turn,
            stretch: if lr[k] > 0.0 { lp[k] / lr[k] } else { 1.0 },
            plus: ratio(k + 1, p.plus[k + 1], r.plus[k + 1]),
            minus: ratio(k + 1, p.minus[k + 1], r.minus[k + 1]),
        });
    }
    PieceMotion {
        root: if r.attach.is_some() {
            DVec2::ZERO
        } else {
            (p.core[0] - r.core[0]) / size
        },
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

/// The pose of `rest` (same shape as the motion) at each of the motion's control frames. Pieces are
/// posed in order, so an attached piece's root and first bone follow its parent's posed node and bone.
pub fn apply(motion: &Motion, rest: &Skeleton, how: Apply) -> Vec<Skeleton> {
    let motion = if how.mirror {
        mirrored(motion, first_bone(rest))
    } else {
        motion.clone()
    };
    let size = size(rest);
    let a = how.amplitude;
    let root = if how.root { size * a } else { 0.0 };
    let toward = |v: DVec2| DVec2::X + (v - DVec2::X) * a;
    let rest_dirs: Vec<Vec<DVec2>> = rest.pieces.iter().map(|r| directions(&r.core)).collect();
    let rest_lengths: Vec<Vec<f64>> = rest.pieces.iter().map(|r| lengths(&r.core)).collect();
    motion
        .keys
        .iter()
        .map(|key| {
            let mut pieces: Vec<Piece> = Vec::with_capacity(rest.pieces.len());
            let mut posed_dirs: Vec<Vec<DVec2>> = Vec::with_capacity(rest.pieces.len());
            for (i, (m, r)) in key.pieces.iter().zip(&rest.pieces).enumerate() {
                let (ur, lr) = (&rest_dirs[i], &rest_lengths[i]);
                // Where the root is and the angle its first bone turns from: the parent's posed node
                // and bone for an attached piece, the rest root moved along the root path otherwise.
                let (start, mut theta, parent_rest) = match r.attach {
                    Some(at) => {
                        let bone = bone_of(at.node);
                        (
                            pieces[at.piece].core[at.node],
                            angle(posed_dirs[at.piece][bone]),
                            angle(rest_dirs[at.piece][bone]),
                        )
                    }
                    None => (r.core[0] + m.root * root, 0.0, 0.0),
                };
                let mut core = vec![start];
                let mut dirs = Vec::new();
                for (k, b) in m.bones.iter().enumerate() {
                    let rel = angle(ur[k]) - if k == 0 { parent_rest } else { angle(ur[k - 1]) };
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
                pieces.push(Piece {
                    core,
                    plus,
                    minus,
                    attach: r.attach,
                });
                posed_dirs.push(dirs);
            }
            Skeleton { pieces }
        })
        .collect()
}

/// Two motions of the same connection of bones and control-frame count mixed by `t` (0: `a`, 1: `b`):
/// frames interpolated and rounded (they stay increasing), turns as angles the shorter way, stretches
/// and the root path linearly, boundary ratios by magnitude and angle (the shorter way); each control
/// frame takes the law of the nearer motion (`a`'s up to one half).
pub fn blend(a: &Motion, b: &Motion, t: f64) -> Motion {
    let lerp = |x: f64, y: f64| x + (y - x) * t;
    let degrees = |x: f64, y: f64| x + wrap((y - x).to_radians()).to_degrees() * t;
    let ratio = |x: DVec2, y: DVec2| {
        let (mx, my) = (x.length(), y.length());
        if mx == 0.0 || my == 0.0 {
            return x.lerp(y, t);
        }
        let (ax, ay) = (angle(x), angle(y));
        let th = ax + wrap(ay - ax) * t;
        DVec2::new(th.cos(), th.sin()) * lerp(mx, my)
    };
    let keys = a
        .keys
        .iter()
        .zip(&b.keys)
        .map(|(ka, kb)| MotionKey {
            frame: lerp(f64::from(ka.frame), f64::from(kb.frame)).round() as u32,
            taper: if t <= 0.5 { ka.taper } else { kb.taper },
            pieces: ka
                .pieces
                .iter()
                .zip(&kb.pieces)
                .map(|(pa, pb)| PieceMotion {
                    root: pa.root.lerp(pb.root, t),
                    plus: ratio(pa.plus, pb.plus),
                    minus: ratio(pa.minus, pb.minus),
                    bones: pa
                        .bones
                        .iter()
                        .zip(&pb.bones)
                        .map(|(ba, bb)| BoneMotion {
                            turn: degrees(ba.turn, bb.turn),
                            stretch: lerp(ba.stretch, bb.stretch),
                            plus: ratio(ba.plus, bb.plus),
                            minus: ratio(ba.minus, bb.minus),
                        })
                        .collect(),
                })
                .collect(),
        })
        .collect();
    Motion {
        keys,
        attach: a.attach.clone(),
    }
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
            pieces: vec![Piece {
                core,
                plus,
                minus,
                attach: None,
            }],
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
                    ..Apply::default()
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
