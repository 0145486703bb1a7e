//! The library of movements, as properties over random skeletons and poses (a seeded generator, so
//! every run checks the same cases): export then apply reproduces a control sequence; applied to a
//! skeleton of other proportions, a motion keeps that skeleton's lengths and widths and the source's
//! joint angles; `mirror` twice is the identity; amplitude 0 is the rest pose at every frame; `blend a
//! a t` is `a`; `root off` keeps the roots at rest. Random skeletons are trees: a piece may be attached
//! to a node of an earlier one. In-betweening by `joints`: every bone at every frame is its rest
//! length times its stretch in-betweened with the law (Akima's curve for `smooth`), its joint angle
//! the control frames' in-betweened the shorter way; a motion retargeted to other proportions keeps
//! the source's joint angles and stretches at every frame; `positions` is the paper's in-between, bit
//! for bit.

use glam::DVec2;
use inbetween::geom::motion::{Apply, apply, blend, first_bone, mirrored, normalize, size};
use inbetween::model::{Akima, Attach, Motion, Piece, Skeleton, Taper};

/// A small deterministic generator (SplitMix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / u64::MAX as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

/// A chain from `start` with these bone lengths and joint turns (radians) from the direction `from`,
/// boundaries `width` across.
fn chain(start: DVec2, from: f64, lengths: &[f64], turns: &[f64], widths: &[f64]) -> Piece {
    let mut core = vec![start];
    let mut theta = from;
    let mut dirs = Vec::new();
    for (l, t) in lengths.iter().zip(turns) {
        theta += t;
        let u = DVec2::new(theta.cos(), theta.sin());
        core.push(*core.last().unwrap() + u * *l);
        dirs.push(u);
    }
    let normal = |j: usize| dirs[j.saturating_sub(1)].perp();
    let plus = (0..core.len()).map(|j| core[j] + normal(j) * widths[j]).collect();
    let minus = (0..core.len()).map(|j| core[j] - normal(j) * widths[j]).collect();
    Piece {
        core,
        plus,
        minus,
        attach: None,
    }
}

/// Where piece `attach` of `s` (built so far) puts a new piece's root, and the angle of its parent bone
/// (straight up for a free piece).
fn socket(s: &Skeleton, attach: Option<Attach>, free: DVec2) -> (DVec2, f64) {
    match attach {
        Some(a) => {
            let core = &s.pieces[a.piece].core;
            let b = a.node.saturating_sub(1);
            let d = core[b + 1] - core[b];
            (core[a.node], d.y.atan2(d.x))
        }
        None => (free, -std::f64::consts::FRAC_PI_2),
    }
}

/// A random skeleton of `shape`, and a second one with the same joint angles but other lengths and widths.
fn skeletons(rng: &mut Rng, shape: &[(usize, Option<Attach>)]) -> (Skeleton, Skeleton) {
    let (mut a, mut b) = (Skeleton::default(), Skeleton::default());
    for (i, (n, attach)) in shape.iter().enumerate() {
        let turns: Vec<f64> = (1..*n).map(|_| rng.range(-0.6, 0.6)).collect();
        let la: Vec<f64> = (1..*n).map(|_| rng.range(20.0, 60.0)).collect();
        let lb: Vec<f64> = la.iter().map(|l| l * rng.range(0.4, 2.5)).collect();
        let wa: Vec<f64> = (0..*n).map(|_| rng.range(4.0, 20.0)).collect();
        let wb: Vec<f64> = wa.iter().map(|w| w * rng.range(0.3, 3.0)).collect();
        let start = DVec2::new(100.0 + 80.0 * i as f64, 200.0);
        let (sa, fa) = socket(&a, *attach, start);
        let (sb, fb) = socket(&b, *attach, start + DVec2::new(300.0, 0.0));
        a.pieces.push(Piece {
            attach: *attach,
            ..chain(sa, fa, &la, &turns, &wa)
        });
        b.pieces.push(Piece {
            attach: *attach,
            ..chain(sb, fb, &lb, &turns, &wb)
        });
    }
    (a, b)
}

/// A random pose of `rest`: its bones turned, stretched, its boundary nodes moved, its root moved.
fn pose(rng: &mut Rng, rest: &Skeleton) -> Skeleton {
    let mut out = Skeleton::default();
    for p in &rest.pieces {
        let n = p.core.len();
        let lengths: Vec<f64> = p
            .core
            .windows(2)
            .map(|w| w[0].distance(w[1]) * rng.range(0.7, 1.4))
            .collect();
        let turns: Vec<f64> = (1..n).map(|_| rng.range(-1.5, 1.5)).collect();
        let widths: Vec<f64> = (0..n).map(|_| rng.range(3.0, 25.0)).collect();
        let free = p.core[0] + DVec2::new(rng.range(-30.0, 30.0), rng.range(-30.0, 30.0));
        let (start, from) = socket(&out, p.attach, free);
        let mut q = chain(start, from + rng.range(-0.5, 0.5), &lengths, &turns, &widths);
        for v in q.plus.iter_mut().chain(&mut q.minus) {
            *v += DVec2::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
        }
        q.attach = p.attach;
        out.pieces.push(q);
    }
    out
}

/// One to three pieces of 2 to 5 nodes; a later piece is attached to a random node of an earlier one
/// two times in three.
fn shape(rng: &mut Rng) -> Vec<(usize, Option<Attach>)> {
    let pieces = 1 + (rng.next() * 3.0) as usize;
    let mut out: Vec<(usize, Option<Attach>)> = Vec::new();
    for i in 0..pieces {
        let n = 2 + (rng.next() * 4.0) as usize;
        let attach = (i > 0 && rng.next() < 0.67).then(|| {
            let piece = (rng.next() * i as f64) as usize;
            let node = (rng.next() * out[piece].0 as f64) as usize;
            Attach { piece, node }
        });
        out.push((n, attach));
    }
    out
}

fn max_gap(a: &Skeleton, b: &Skeleton) -> f64 {
    a.flatten()
        .iter()
        .zip(b.flatten())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn point(p: DVec2) -> String {
    format!("({}, {})", p.x, p.y)
}

fn skeleton_text(name: &str, s: &Skeleton) -> String {
    let list = |v: &[DVec2]| v.iter().map(|p| point(*p)).collect::<Vec<_>>().join(" ");
    let pieces: Vec<String> = s
        .pieces
        .iter()
        .map(|p| {
            let attach = p.attach.map_or(String::new(), |a| format!("attach {a} "));
            format!(
                "core {attach}{} plus {} minus {}",
                list(&p.core),
                list(&p.plus),
                list(&p.minus)
            )
        })
        .collect();
    format!("skeleton {name} {{ {} }}\n", pieces.join("\n"))
}

/// The poses of the control sequence `c` of a scene that checks.
fn control_poses(text: &str) -> Vec<(u32, Skeleton)> {
    let checked = inbetween::check("test.dope", text);
    let errors = checked.sources.render(&checked.diagnostics, false);
    let sheet = checked.sheet.unwrap_or_else(|| panic!("{errors}\n{text}"));
    let c = sheet
        .controls
        .iter()
        .find(|c| c.name == "c")
        .expect("the control sequence c");
    c.keys.iter().map(|k| (k.frame, (*k.pose).clone())).collect()
}

#[test]
fn export_then_apply_reproduces_every_control_pose() {
    let mut rng = Rng(13);
    for case in 0..40 {
        let shape = shape(&mut rng);
        let (rest, _) = skeletons(&mut rng, &shape);
        let poses: Vec<Skeleton> = (0..4).map(|_| pose(&mut rng, &rest)).collect();
        let frames = [3u32, 9, 10, 20];
        let keyed: Vec<(u32, Taper, &Skeleton)> =
            frames.iter().zip(&poses).map(|(f, p)| (*f, Taper::Smooth, p)).collect();
        let motion = normalize(&keyed, &rest);
        // Through the file's text, as `motion export` writes it and a scene reads it.
        let text = format!(
            "film \"t\" {{ size 320 x 240  frames 30 }}\n{}{}control c from motion m on rest at 3\n",
            skeleton_text("rest", &rest),
            motion.to_text("m", "a test")
        );
        let got = control_poses(&text);
        assert_eq!(got.len(), 4, "case {case}");
        let scale = size(&rest);
        for ((frame, pose), (want_frame, want)) in got.iter().zip(frames.iter().zip(&poses)) {
            assert_eq!(frame, want_frame);
            let gap = max_gap(pose, want);
            assert!(
                gap <= 1e-9 * scale,
                "case {case}: a pose is {gap} px off (size {scale})"
            );
        }
    }
}

/// The angle from bone `k − 1` to bone `k` of piece `i` (for bone 0: from the parent bone of an
/// attached piece, from the x axis for a free one), wrapped to (−π, π].
fn joint(s: &Skeleton, i: usize, k: usize) -> f64 {
    let core = &s.pieces[i].core;
    let a = |i: usize| {
        let d = core[i + 1] - core[i];
        d.y.atan2(d.x)
    };
    let parent = socket(s, s.pieces[i].attach, DVec2::ZERO).1;
    let parent = if s.pieces[i].attach.is_some() { parent } else { 0.0 };
    let rel = a(k) - if k == 0 { parent } else { a(k - 1) };
    let r = rel.rem_euclid(std::f64::consts::TAU);
    if r > std::f64::consts::PI {
        r - std::f64::consts::TAU
    } else {
        r
    }
}

#[test]
fn applied_to_other_proportions_a_motion_keeps_them_and_the_joint_angles() {
    let mut rng = Rng(1976);
    for case in 0..60 {
        let shape = shape(&mut rng);
        let (rest_a, rest_b) = skeletons(&mut rng, &shape);
        let source = pose(&mut rng, &rest_a);
        let motion = normalize(&[(0, Taper::Linear, &source)], &rest_a);
        let target = &apply(&motion, &rest_b, Apply::default())[0];
        for (i, ((s, ra), (t, rb))) in source
            .pieces
            .iter()
            .zip(&rest_a.pieces)
            .zip(target.pieces.iter().zip(&rest_b.pieces))
            .enumerate()
        {
            for k in 0..s.core.len() - 1 {
                let stretch = s.core[k].distance(s.core[k + 1]) / ra.core[k].distance(ra.core[k + 1]);
                let length = t.core[k].distance(t.core[k + 1]);
                let want = rb.core[k].distance(rb.core[k + 1]) * stretch;
                assert!(
                    (length - want).abs() < 1e-9 * want,
                    "case {case} piece {i} bone {k}: length {length} ≠ {want}"
                );
                let (ja, jb) = (joint(&source, i, k), joint(target, i, k));
                let d = (ja - jb).rem_euclid(std::f64::consts::TAU);
                assert!(
                    d.min(std::f64::consts::TAU - d) < 1e-9,
                    "case {case} piece {i} bone {k}: joint {ja} ≠ {jb}"
                );
            }
            for j in 0..s.core.len() {
                for (sp, rap, tp, rbp) in [
                    (&s.plus, &ra.plus, &t.plus, &rb.plus),
                    (&s.minus, &ra.minus, &t.minus, &rb.minus),
                ] {
                    let ratio = (sp[j] - s.core[j]).length() / (rap[j] - ra.core[j]).length();
                    let width = (tp[j] - t.core[j]).length();
                    let want = (rbp[j] - rb.core[j]).length() * ratio;
                    assert!(
                        (width - want).abs() < 1e-9 * want,
                        "case {case} piece {i} node {j}: width {width} ≠ {want}"
                    );
                }
            }
        }
    }
}

fn random_motion(rng: &mut Rng) -> (Skeleton, Motion) {
    let shape = shape(rng);
    let (rest, _) = skeletons(rng, &shape);
    let poses: Vec<Skeleton> = (0..3).map(|_| pose(rng, &rest)).collect();
    let keyed: Vec<(u32, Taper, &Skeleton)> = poses
        .iter()
        .enumerate()
        .map(|(i, p)| (i as u32 * 6, Taper::Linear, p))
        .collect();
    let motion = normalize(&keyed, &rest);
    (rest, motion)
}

#[test]
fn mirror_twice_is_the_identity() {
    let mut rng = Rng(7);
    for case in 0..40 {
        let (rest, motion) = random_motion(&mut rng);
        let axis = first_bone(&rest);
        let once = apply(
            &motion,
            &rest,
            Apply {
                mirror: true,
                ..Apply::default()
            },
        );
        let twice = apply(
            &mirrored(&motion, axis),
            &rest,
            Apply {
                mirror: true,
                ..Apply::default()
            },
        );
        let plain = apply(&motion, &rest, Apply::default());
        for (a, b) in twice.iter().zip(&plain) {
            assert!(max_gap(a, b) < 1e-9 * size(&rest), "case {case}");
        }
        // Mirroring changes a motion that is not symmetric.
        assert!(
            once.iter().zip(&plain).any(|(a, b)| max_gap(a, b) > 1e-6),
            "case {case}"
        );
    }
}

#[test]
fn amplitude_zero_is_the_rest_pose_at_every_frame() {
    let mut rng = Rng(0);
    for case in 0..20 {
        let (rest, motion) = random_motion(&mut rng);
        let text = format!(
            "film \"t\" {{ size 320 x 240  frames 49 }}\n{}{}control c from motion m on rest times 2 speed 0.5 amplitude 0 mirror\n",
            skeleton_text("rest", &rest),
            motion.to_text("m", "a test")
        );
        let got = control_poses(&text);
        // Two repetitions of keys at 0, 6, 12 at half speed: 0, 12, 24 (the next one's 0), 36, 48.
        assert_eq!(
            got.iter().map(|(f, _)| *f).collect::<Vec<_>>(),
            vec![0, 12, 24, 36, 48],
            "case {case}"
        );
        for (_, pose) in &got {
            assert!(max_gap(pose, &rest) < 1e-9 * size(&rest), "case {case}");
        }
    }
}

#[test]
fn a_motion_blended_with_itself_is_itself_and_a_blend_ends_at_its_motions() {
    let mut rng = Rng(31);
    for case in 0..30 {
        let (rest, a) = random_motion(&mut rng);
        let b = normalize(
            &(0..3)
                .map(|i| (i * 5, Taper::Linear, pose(&mut rng, &rest)))
                .collect::<Vec<_>>()
                .iter()
                .map(|(f, t, p)| (*f, *t, p))
                .collect::<Vec<_>>(),
            &rest,
        );
        let scale = size(&rest);
        let posed = |m: &Motion| apply(m, &rest, Apply::default());
        for t in [0.0, 0.3, 0.5, 1.0] {
            for (x, y) in posed(&blend(&a, &a, t)).iter().zip(&posed(&a)) {
                assert!(max_gap(x, y) < 1e-9 * scale, "case {case}: blend a a {t}");
            }
        }
        for (t, end) in [(0.0, &a), (1.0, &b)] {
            let mixed = blend(&a, &b, t);
            assert_eq!(
                mixed.keys.iter().map(|k| k.frame).collect::<Vec<_>>(),
                end.keys.iter().map(|k| k.frame).collect::<Vec<_>>()
            );
            for (x, y) in posed(&mixed).iter().zip(&posed(end)) {
                assert!(max_gap(x, y) < 1e-9 * scale, "case {case}: blend a b {t}");
            }
        }
        // Halfway, frames 0, 6, 12 and 0, 5, 10 give 0, 6 (5.5 rounded), 11.
        let half = blend(&a, &b, 0.5);
        assert_eq!(half.keys.iter().map(|k| k.frame).collect::<Vec<_>>(), vec![0, 6, 11]);
    }
}

#[test]
fn turns_blend_the_shorter_way_round() {
    let rest = skeletons(&mut Rng(5), &[(2, None)]).0;
    let turned = |deg: f64| {
        let mut m = normalize(&[(0, Taper::Linear, &rest)], &rest);
        m.keys[0].pieces[0].bones[0].turn = deg;
        m
    };
    let mixed = blend(&turned(170.0), &turned(-170.0), 0.5);
    let turn = mixed.keys[0].pieces[0].bones[0].turn;
    assert!(
        (turn.abs() - 180.0).abs() < 1e-9,
        "170 and -170 meet at 180, not 0: {turn}"
    );
}

#[test]
fn blends_and_root_off_work_from_a_scene() {
    let mut rng = Rng(99);
    let (rest, a) = random_motion(&mut rng);
    let (_, b) = {
        let poses: Vec<Skeleton> = (0..3).map(|_| pose(&mut rng, &rest)).collect();
        let keyed: Vec<(u32, Taper, &Skeleton)> = poses
            .iter()
            .enumerate()
            .map(|(i, p)| (i as u32 * 8, Taper::Linear, p))
            .collect();
        ((), normalize(&keyed, &rest))
    };
    // Frames 0, 6, 12 and 0, 8, 16 a quarter of the way: 0, 6.5 → 7, 13. The blend is written before
    // the motions it mixes: order does not matter.
    let text = format!(
        "film \"t\" {{ size 320 x 240  frames 30 }}\n{}motion mixed blend a b 0.25\n{}{}control c from motion mixed on rest root off\n",
        skeleton_text("rest", &rest),
        a.to_text("a", "a test"),
        b.to_text("b", "a test")
    );
    let got = control_poses(&text);
    let want = apply(
        &blend(&a, &b, 0.25),
        &rest,
        Apply {
            root: false,
            ..Apply::default()
        },
    );
    assert_eq!(got.iter().map(|(f, _)| *f).collect::<Vec<_>>(), vec![0, 7, 13]);
    for ((_, pose), w) in got.iter().zip(&want) {
        assert!(max_gap(pose, w) < 1e-9 * size(&rest));
        for (p, r) in pose.pieces.iter().zip(&rest.pieces) {
            if r.attach.is_none() {
                assert!(
                    p.core[0].distance(r.core[0]) < 1e-9,
                    "a free root moved with `root off`"
                );
            }
        }
    }
}

// ------------------------------------------------------------------ in-betweening by joints

/// `a` wrapped to (−π, π].
fn wrapped(a: f64) -> f64 {
    let r = a.rem_euclid(std::f64::consts::TAU);
    if r > std::f64::consts::PI {
        r - std::f64::consts::TAU
    } else {
        r
    }
}

/// A law's weight, as the README's table gives it (the oracle's own, not the library's).
fn weight(law: &str, u: f64) -> f64 {
    match law {
        "linear" => u,
        "ease-in" => u * u,
        "ease-out" => 1.0 - (1.0 - u) * (1.0 - u),
        "ease-in-out" => 3.0 * u * u - 2.0 * u * u * u,
        _ => unreachable!("{law}"),
    }
}

/// A scene with the skeletons `rest` and, as control sequence `NAME WORD`, inline poses at `frames`
/// with their laws (`word`: `joints`, `positions` or nothing).
fn control_text(name: &str, word: &str, poses: &[(u32, &str, &Skeleton)]) -> String {
    let keys: Vec<String> = poses
        .iter()
        .map(|(f, law, p)| {
            let body = skeleton_text("x", p);
            let body = body.trim().trim_start_matches("skeleton x ");
            format!("  key {f} {body} {law}")
        })
        .collect();
    format!("control {name} {word} {{\n{}\n}}\n", keys.join("\n"))
}

fn sheet_of(text: &str) -> inbetween::model::Sheet {
    let checked = inbetween::check("test.dope", text);
    let errors = checked.sources.render(&checked.diagnostics, false);
    checked.sheet.unwrap_or_else(|| panic!("{errors}\n{text}"))
}

fn control<'s>(sheet: &'s inbetween::model::Sheet, name: &str) -> &'s inbetween::model::Control {
    sheet
        .controls
        .iter()
        .find(|c| c.name == name)
        .expect("the control sequence")
}

/// Each key's value unwrapped: every step from one key to the next less than half a turn.
fn unwrapped(raw: &[f64]) -> Vec<f64> {
    let mut out = vec![raw[0]];
    for r in &raw[1..] {
        let prev = *out.last().unwrap();
        out.push(prev + wrapped(r - prev));
    }
    out
}

/// Bone `k`'s length in piece `i`.
fn bone(s: &Skeleton, i: usize, k: usize) -> f64 {
    s.pieces[i].core[k].distance(s.pieces[i].core[k + 1])
}

/// A random skeleton, random poses of it at `frames` with the laws `law` picks, and a scene whose
/// control sequence `c` in-betweens them by joints.
fn random_joints(
    rng: &mut Rng,
    frames: &[u32],
    mut law: impl FnMut(&mut Rng) -> &'static str,
) -> (Skeleton, Vec<Skeleton>, Vec<&'static str>, inbetween::model::Sheet) {
    let shape = shape(rng);
    let (rest, _) = skeletons(rng, &shape);
    let poses: Vec<Skeleton> = frames.iter().map(|_| pose(rng, &rest)).collect();
    let laws: Vec<&'static str> = frames.iter().map(|_| law(rng)).collect();
    let keyed: Vec<(u32, &str, &Skeleton)> = (0..frames.len()).map(|j| (frames[j], laws[j], &poses[j])).collect();
    let text = format!(
        "film \"t\" {{ size 320 x 240  frames 30 }}\n{}",
        control_text("c", "joints", &keyed)
    );
    let sheet = sheet_of(&text);
    (rest, poses, laws, sheet)
}

/// Bone `k` of piece `i` of `got` is `length` long (to 1e-9 × `scale`) at the joint angle `turn` (to
/// 1e-9 rad, a whole number of turns aside).
fn assert_bone(got: &Skeleton, (i, k): (usize, usize), (length, turn): (f64, f64), scale: f64, what: &str) {
    let gap = (bone(got, i, k) - length).abs();
    assert!(gap <= 1e-9 * scale, "{what} piece {i} bone {k}: length off by {gap}");
    let gap = wrapped(joint(got, i, k) - turn).abs();
    assert!(gap <= 1e-9, "{what} piece {i} bone {k}: joint off by {gap} rad");
}

#[test]
fn by_joints_every_bone_keeps_its_rest_length_times_the_in_betweened_stretch_and_its_joint_angle() {
    let laws = ["linear", "ease-in", "ease-out", "ease-in-out"];
    let mut rng = Rng(26);
    for case in 0..40 {
        let frames = [2u32, 8, 13, 24];
        let (rest, poses, keyed, sheet) = random_joints(&mut rng, &frames, |r| laws[(r.next() * 4.0) as usize % 4]);
        let c = control(&sheet, "c");
        let scale = size(&rest);
        for f in frames[0]..=frames[3] {
            let got = c.pose_at(f64::from(f));
            let iv = frames.iter().rposition(|k| *k <= f).unwrap().min(2);
            let u = f64::from(f - frames[iv]) / f64::from(frames[iv + 1] - frames[iv]);
            let w = weight(keyed[iv], u);
            for (i, p) in rest.pieces.iter().enumerate() {
                for k in 0..p.core.len() - 1 {
                    // The rest length (the first pose's) times the stretch, in-betweened with the law.
                    let rest_length = bone(&poses[0], i, k);
                    let stretch = |j: usize| bone(&poses[j], i, k) / rest_length;
                    let want = rest_length * (stretch(iv) + (stretch(iv + 1) - stretch(iv)) * w);
                    let turns = unwrapped(&poses.iter().map(|p| joint(p, i, k)).collect::<Vec<_>>());
                    let turn = turns[iv] + (turns[iv + 1] - turns[iv]) * w;
                    assert_bone(&got, (i, k), (want, turn), scale, &format!("case {case} frame {f}"));
                }
            }
        }
    }
}

#[test]
fn by_joints_smooth_control_frames_follow_akima_curves_of_lengths_and_angles() {
    let mut rng = Rng(1970);
    for case in 0..20 {
        let frames = [0u32, 5, 12, 16, 27];
        let (rest, poses, _, sheet) = random_joints(&mut rng, &frames, |_| "smooth");
        let c = control(&sheet, "c");
        let x: Vec<f64> = frames.iter().map(|f| f64::from(*f)).collect();
        let scale = size(&rest);
        for (i, p) in rest.pieces.iter().enumerate() {
            for k in 0..p.core.len() - 1 {
                let lengths = Akima::new(&x, &poses.iter().map(|p| bone(p, i, k)).collect::<Vec<_>>());
                let turns = Akima::new(
                    &x,
                    &unwrapped(&poses.iter().map(|p| joint(p, i, k)).collect::<Vec<_>>()),
                );
                for f in 0..=27 {
                    let (got, x) = (c.pose_at(f64::from(f)), f64::from(f));
                    let want = (lengths.eval(x), turns.eval(x));
                    assert_bone(&got, (i, k), want, scale, &format!("case {case} frame {f}"));
                }
            }
        }
    }
}

#[test]
fn a_retargeted_motion_keeps_the_source_joint_angles_and_stretches_at_every_frame() {
    let mut rng = Rng(197_626);
    for case in 0..40 {
        let shape = shape(&mut rng);
        let (rest_a, rest_b) = skeletons(&mut rng, &shape);
        let frames = [0u32, 7, 12, 20];
        let laws = [Taper::EaseInOut, Taper::Smooth, Taper::Smooth, Taper::Linear];
        let words = ["ease-in-out", "smooth", "smooth", "linear"];
        let poses: Vec<Skeleton> = (0..frames.len()).map(|_| pose(&mut rng, &rest_a)).collect();
        let keyed: Vec<(u32, Taper, &Skeleton)> = (0..4).map(|j| (frames[j], laws[j], &poses[j])).collect();
        let motion = normalize(&keyed, &rest_a);
        let source: Vec<(u32, &str, &Skeleton)> = (0..4).map(|j| (frames[j], words[j], &poses[j])).collect();
        // The source by joints, and the motion on the other proportions (by joints, as `from motion`).
        let text = format!(
            "film \"t\" {{ size 320 x 240  frames 30 }}\n{}{}{}control c from motion m on rest_b\n",
            control_text("s", "joints", &source),
            skeleton_text("rest_b", &rest_b),
            motion.to_text("m", "a test")
        );
        let sheet = sheet_of(&text);
        let (s, c) = (control(&sheet, "s"), control(&sheet, "c"));
        let scale = size(&rest_b);
        for f in 0..=20 {
            let (src, dst) = (s.pose_at(f64::from(f)), c.pose_at(f64::from(f)));
            for (i, p) in rest_a.pieces.iter().enumerate() {
                for k in 0..p.core.len() - 1 {
                    let stretch = bone(&src, i, k) / bone(&rest_a, i, k);
                    let want = (bone(&rest_b, i, k) * stretch, joint(&src, i, k));
                    assert_bone(&dst, (i, k), want, scale, &format!("case {case} frame {f}"));
                }
            }
        }
    }
}

/// One bone of 100 px from (160, 120), turned `degrees` counter-clockwise on screen from pointing right.
fn one_bone(degrees: f64) -> Skeleton {
    let (sin, cos) = degrees.to_radians().sin_cos();
    // Counter-clockwise on screen is negative in the film's y-down coordinates.
    let u = DVec2::new(cos, -sin);
    let c = DVec2::new(160.0, 120.0);
    Skeleton {
        pieces: vec![Piece {
            core: vec![c, c + u * 100.0],
            plus: vec![c + u.perp() * 10.0, c + u * 100.0 + u.perp() * 10.0],
            minus: vec![c - u.perp() * 10.0, c + u * 100.0 - u.perp() * 10.0],
            attach: None,
        }],
    }
}

/// The bone's angle, counter-clockwise on screen from pointing right, in degrees.
fn screen_angle(s: &Skeleton) -> f64 {
    let d = s.pieces[0].core[1] - s.pieces[0].core[0];
    (-d.y).atan2(d.x).to_degrees()
}

#[test]
fn a_turn_of_179_degrees_goes_the_short_way_and_minus_181_the_other_and_a_full_turn_is_written_in_steps() {
    let poses = |turns: &[f64]| -> Vec<Skeleton> { turns.iter().map(|t| one_bone(*t)).collect() };
    let film = "film \"t\" { size 320 x 240  frames 40 }\n";
    for (turn, mid) in [(179.0, 89.5), (-181.0, 89.5), (-179.0, -89.5), (181.0, -89.5)] {
        let p = poses(&[0.0, turn]);
        let text = format!(
            "{film}{}",
            control_text("c", "joints", &[(0, "linear", &p[0]), (10, "linear", &p[1])])
        );
        let sheet = sheet_of(&text);
        let at = control(&sheet, "c").pose_at(5.0);
        assert!(
            (screen_angle(&at) - mid).abs() < 1e-9,
            "a turn of {turn}° is at {}° half-way, not {mid}°",
            screen_angle(&at)
        );
        assert!((bone(&at, 0, 0) - 100.0).abs() < 1e-9);
    }
    // A full turn counter-clockwise: control frames a third of a turn apart, the steps adding up.
    let p = poses(&[0.0, 120.0, 240.0, 360.0]);
    let keys: Vec<(u32, &str, &Skeleton)> = (0..4).map(|j| (j as u32 * 12, "linear", &p[j])).collect();
    let sheet = sheet_of(&format!("{film}{}", control_text("c", "joints", &keys)));
    let c = control(&sheet, "c");
    let mut total = 0.0;
    let mut last = screen_angle(&c.pose_at(0.0));
    for f in 1..=36 {
        let now = screen_angle(&c.pose_at(f64::from(f)));
        let step = wrapped((now - last).to_radians()).to_degrees();
        assert!((step - 10.0).abs() < 1e-9, "frame {f}: a step of {step}°");
        total += step;
        last = now;
    }
    assert!((total - 360.0).abs() < 1e-6, "the bone went {total}° round");
}

#[test]
fn positions_is_the_default_and_is_the_papers_node_by_node_in_between_bit_for_bit() {
    let mut rng = Rng(1976);
    for case in 0..20 {
        let shape = shape(&mut rng);
        let (rest, _) = skeletons(&mut rng, &shape);
        let (a, b) = (pose(&mut rng, &rest), pose(&mut rng, &rest));
        let keys = [(0, "ease-in", &a), (12, "linear", &b)];
        let text = format!(
            "film \"t\" {{ size 320 x 240  frames 30 }}\n{}{}",
            control_text("plain", "", &keys),
            control_text("written", "positions", &keys)
        );
        let sheet = sheet_of(&text);
        let (plain, written) = (control(&sheet, "plain"), control(&sheet, "written"));
        assert!(plain.joints.is_none() && written.joints.is_none());
        for f in 0..=12 {
            let w = weight("ease-in", f64::from(f) / 12.0);
            // Each coordinate `x·(1 − s) + y·s`, as the paper's in-between has always been computed.
            let paper: Vec<f64> = a
                .flatten()
                .iter()
                .zip(b.flatten())
                .map(|(x, y)| x * (1.0 - w) + y * w)
                .collect();
            let (p, q) = (
                plain.pose_at(f64::from(f)).flatten(),
                written.pose_at(f64::from(f)).flatten(),
            );
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&p), bits(&q), "case {case} frame {f}");
            assert_eq!(bits(&p), bits(&paper), "case {case} frame {f}");
        }
    }
}

#[test]
fn a_control_sequence_from_a_motion_in_betweens_by_joints_unless_positions_is_written() {
    let (rest, motion) = random_motion(&mut Rng(12));
    let text = format!(
        "film \"t\" {{ size 320 x 240  frames 30 }}\n{}{}control a from motion m on rest\ncontrol b joints from motion m on rest\ncontrol c positions from motion m on rest\n",
        skeleton_text("rest", &rest),
        motion.to_text("m", "a test")
    );
    let sheet = sheet_of(&text);
    assert!(
        control(&sheet, "a").joints.is_some(),
        "by joints unless asked otherwise"
    );
    assert_eq!(control(&sheet, "a").joints, control(&sheet, "b").joints);
    assert!(control(&sheet, "c").joints.is_none(), "`positions` asked for");
}
