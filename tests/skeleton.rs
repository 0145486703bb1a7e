//! Skeleton control end to end: small scenes checked with `inbetween::check`, evaluated with
//! `frame::skeleton_at` / `frame::cel_at` and `frame::frame`, against properties the paper's
//! rubber-sheet coordinates must have (identity, translation, rigid rotation, points outside the
//! skeleton, holds driven through a motion, linear against smooth control, reuse of one control
//! sequence; by `joints`, a turning pose turns the bound points rigidly at every frame, on a control
//! sequence and on a cel's reference skeletons), and every frame of the `scenes/limb_*.dope` films
//! composed without garbage.
//!
//! The drawings are generated with points at most 5 px apart: shorter than the ⅛ of the shortest bone
//! (50 px) that binding splits segments to, so binding adds no point and a bound cel's points can be
//! compared one for one with the same cel unbound.

use glam::DVec2;
use inbetween::frame;
use inbetween::geom::rubber::RubberSheet;
use inbetween::model::{Cel, Drawing, Sheet};
use inbetween::model::{Rel, Skeleton};
use std::sync::Arc;

// ------------------------------------------------------------------ scene building

/// A skeleton piece as written: core, plus, minus.
type Nodes = [Vec<DVec2>; 3];

/// The reference skeleton of every test: straight, 3 bones of 50 px, 25 px each side.
fn rest() -> Nodes {
    let xs = [40.0, 90.0, 140.0, 190.0];
    [100.0, 75.0, 125.0].map(|y| xs.iter().map(|&x| DVec2::new(x, y)).collect())
}

fn map_nodes(n: &Nodes, f: impl Fn(DVec2) -> DVec2) -> Nodes {
    n.clone().map(|v| v.into_iter().map(&f).collect())
}

fn rotate_about(p: DVec2, centre: DVec2, degrees: f64) -> DVec2 {
    let (s, c) = degrees.to_radians().sin_cos();
    let d = p - centre;
    centre + DVec2::new(c * d.x - s * d.y, s * d.x + c * d.y)
}

fn pts(points: &[DVec2]) -> String {
    points
        .iter()
        .map(|p| format!("({:.10},{:.10})", p.x, p.y))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `core … plus … minus …`, the body of a skeleton or of a pose written in place.
fn piece(n: &Nodes) -> String {
    format!("core {} plus {} minus {}", pts(&n[0]), pts(&n[1]), pts(&n[2]))
}

/// Points from `a` towards `b` every `step` px or less, `a` included, `b` excluded.
fn edge(a: DVec2, b: DVec2, step: f64) -> Vec<DVec2> {
    let n = (a.distance(b) / step).ceil().max(1.0) as usize;
    (0..n).map(|k| a.lerp(b, k as f64 / n as f64)).collect()
}

fn polyline(corners: &[DVec2], closed: bool) -> Vec<DVec2> {
    let mut out = Vec::new();
    for w in corners.windows(2) {
        out.extend(edge(w[0], w[1], 5.0));
    }
    if closed {
        out.extend(edge(corners[corners.len() - 1], corners[0], 5.0));
    } else {
        out.push(corners[corners.len() - 1]);
    }
    out
}

fn v(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

/// A limb drawn over `rest()`: an outline and a fill (a tube with a wider hand), a wavy inner line and
/// three stripes, all inside the skeleton; with `outside`, also a stroke above the skeleton and a fill
/// left of it (outside every quad), and a stroke that leaves the skeleton on the right.
/// `wave` changes the inner line (for a second key drawing of the same structure).
fn limb(name: &str, wave: f64, outside: bool) -> String {
    let outline = polyline(
        &[
            v(45.0, 90.0),
            v(150.0, 92.0),
            v(160.0, 85.0),
            v(183.0, 88.0),
            v(186.0, 100.0),
            v(183.0, 112.0),
            v(160.0, 115.0),
            v(150.0, 108.0),
            v(45.0, 110.0),
        ],
        true,
    );
    let inner: Vec<DVec2> = (0..=26)
        .map(|k| {
            let x = 50.0 + 5.0 * f64::from(k);
            v(x, 100.0 + wave * (x / 10.0).sin())
        })
        .collect();
    let stripe = |x: f64| polyline(&[v(x, 92.0), v(x + 2.0, 108.0)], false);
    let mut body = format!(
        "drawing {name} {{\n  fill {} color #3f7cac\n  stroke closed {} width 2\n  stroke {} width 1.5\n",
        pts(&outline),
        pts(&outline),
        pts(&inner)
    );
    for x in [70.0, 115.0, 140.0] {
        body += &format!("  stroke {} width 1\n", pts(&stripe(x)));
    }
    if outside {
        body += &format!(
            "  stroke {} width 2 color #a00\n",
            pts(&polyline(&[v(40.0, 40.0), v(190.0, 40.0)], false))
        );
        body += &format!(
            "  fill {} color #0a0\n",
            pts(&polyline(
                &[v(5.0, 90.0), v(30.0, 90.0), v(30.0, 110.0), v(5.0, 110.0)],
                true
            ))
        );
        // Starts inside the last bone's quad, ends outside it.
        body += &format!(
            "  stroke {} width 1\n",
            pts(&polyline(&[v(170.0, 80.0), v(210.0, 60.0)], false))
        );
    }
    body + "}\n"
}

/// A film of 41 frames with `rest` defined, then `items`.
fn scene(items: &str) -> String {
    format!(
        "film \"t\" {{ size 320 x 240  frames 41 }}\nskeleton rest {{ {} }}\n{items}",
        piece(&rest())
    )
}

fn sheet(text: &str) -> Sheet {
    let checked = inbetween::check("test.dope", text);
    let errors = checked.sources.render(&checked.diagnostics, false);
    checked.sheet.unwrap_or_else(|| panic!("{errors}\n{text}"))
}

/// A cel's drawing at a frame on its frame's skeleton (what `compose` does).
fn cel_at(cel: &Cel, frame: f64) -> Drawing {
    frame::cel_at(cel, frame, frame::skeleton_at(cel, frame).as_ref())
}

/// Every point of a drawing: strokes, then fills (the order of relative coordinates).
fn points(d: &Drawing) -> Vec<DVec2> {
    d.strokes
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .chain(d.fills.iter().flat_map(|f| f.points.iter().copied()))
        .collect()
}

fn max_distance(a: &[DVec2], b: &[DVec2]) -> f64 {
    assert_eq!(a.len(), b.len(), "the same number of points");
    a.iter().zip(b).map(|(p, q)| p.distance(*q)).fold(0.0, f64::max)
}

fn skeleton_distance(a: &Skeleton, b: &Skeleton) -> f64 {
    assert_eq!(a.shape(), b.shape());
    let (a, b) = (a.flatten(), b.flatten());
    a.chunks(2)
        .zip(b.chunks(2))
        .map(|(p, q)| v(p[0], p[1]).distance(v(q[0], q[1])))
        .fold(0.0, f64::max)
}

fn nodes_skeleton(n: &Nodes) -> Skeleton {
    Skeleton {
        pieces: vec![inbetween::model::Piece {
            core: n[0].clone(),
            plus: n[1].clone(),
            minus: n[2].clone(),
            attach: None,
        }],
    }
}

/// A pose written in place.
fn inline(n: &Nodes) -> String {
    format!("{{ {} }}", piece(n))
}

// ------------------------------------------------------------------ (a) identity

#[test]
fn a_control_sequence_of_reference_poses_leaves_every_point_in_place() {
    let drawings = limb("a", 4.0, true) + &limb("b", -7.0, true);
    let timeline = "key 0 a ease-in-out  key 12 b  hold 6  key 30 a steps(3)  key 40 b";
    let r = inline(&rest());
    let plain = sheet(&scene(&format!("{drawings}cel c {{ {timeline} }}")));
    let bound = sheet(&scene(&format!(
        "{drawings}control still {{ key 0 rest smooth  key 10 {r} smooth  key 20 rest ease-in  key 33 {r} }}
         cel c skeleton rest control still {{ {timeline} }}"
    )));
    let (plain, bound) = (&plain.cels[0], &bound.cels[0]);
    assert!(bound.rigged && !plain.rigged);
    for k in &bound.keys {
        let b = k.bound.as_ref().expect("every key of a bound cel is converted");
        assert_eq!(b.rel.len(), points(&k.pose.drawing).len());
        assert!(b.rel.iter().any(|r| matches!(r, Rel::Inside { .. })));
        assert!(b.rel.contains(&Rel::Outside));
    }
    for f in 0..=40 {
        let f = f64::from(f);
        let (p, b) = (cel_at(plain, f), cel_at(bound, f));
        let d = max_distance(&points(&p), &points(&b));
        assert!(d < 1e-9, "frame {f}: moved by {d}");
        // Widths and colours are untouched by skeleton control.
        for (sp, sb) in p.strokes.iter().zip(&b.strokes) {
            assert_eq!((sp.width, sp.color, sp.closed), (sb.width, sb.color, sb.closed));
        }
    }
}

// ------------------------------------------------------------------ (b) translation

/// The film translated as a whole (drawings, reference skeleton and every pose) is the same film,
/// translated; and poses that are the reference translated move the bound points by that translation.
#[test]
fn translating_the_reference_and_every_pose_changes_nothing() {
    let d = v(37.0, -12.5);
    let bent = map_nodes(&rest(), |p| {
        let q = rotate_about(p, v(40.0, 100.0), -20.0 * (p.x - 40.0) / 150.0);
        q + v(0.0, (p.x - 40.0) * 0.2)
    });
    let src = |shift: DVec2| {
        let t = |n: &Nodes| map_nodes(n, |p| p + shift);
        let shifted_limb = |name: &str, wave: f64| {
            let plain = limb(name, wave, true);
            // Shift every point of the generated drawing.
            let mut out = String::new();
            let mut rest_of = plain.as_str();
            while let Some(open) = rest_of.find('(') {
                out += &rest_of[..open];
                let close = rest_of[open..].find(')').expect("a point") + open;
                let (x, y) = rest_of[open + 1..close].split_once(',').expect("x,y");
                let p = v(x.parse().unwrap(), y.parse().unwrap()) + shift;
                out += &format!("({:.10},{:.10})", p.x, p.y);
                rest_of = &rest_of[close + 1..];
            }
            out + rest_of
        };
        format!(
            "film \"t\" {{ size 320 x 240  frames 41 }}
             skeleton rest {{ {} }}
             {}{}
             control m {{ key 0 rest  key 10 {} ease-out  key 25 {} smooth  key 32 rest smooth  key 40 {} }}
             cel c skeleton rest control m {{ key 0 a  key 20 b ease-in  key 35 a }}",
            piece(&t(&rest())),
            shifted_limb("a", 3.0),
            shifted_limb("b", -5.0),
            inline(&t(&bent)),
            inline(&t(&map_nodes(&bent, |p| rotate_about(p, v(40.0, 100.0), 15.0)))),
            inline(&t(&map_nodes(&rest(), |p| p + v(5.0, 9.0)))),
        )
    };
    let (here, there) = (sheet(&src(DVec2::ZERO)), sheet(&src(d)));
    for f in 0..=40 {
        let f = f64::from(f);
        let a: Vec<DVec2> = points(&cel_at(&here.cels[0], f)).iter().map(|p| *p + d).collect();
        let b = points(&cel_at(&there.cels[0], f));
        let e = max_distance(&a, &b);
        assert!(e < 1e-6, "frame {f}: off by {e}");
    }

    // Poses = the reference translated by t(frame): every inside point moves by exactly t(frame).
    let moves = [v(0.0, 0.0), v(30.0, -10.0), v(-15.0, 40.0)];
    let text = scene(&format!(
        "{}control slide {{ key 0 {}  key 10 {} smooth  key 20 {} }}
         cel c skeleton rest control slide {{ key 0 a }}",
        limb("a", 4.0, false),
        inline(&map_nodes(&rest(), |p| p + moves[0])),
        inline(&map_nodes(&rest(), |p| p + moves[1])),
        inline(&map_nodes(&rest(), |p| p + moves[2])),
    ));
    let s = sheet(&text);
    let cel = &s.cels[0];
    let drawn = points(&cel.keys[0].pose.drawing);
    for (f, t) in [(0.0, moves[0]), (10.0, moves[1]), (20.0, moves[2]), (40.0, moves[2])] {
        let shown = points(&cel_at(cel, f));
        let expected: Vec<DVec2> = drawn.iter().map(|p| *p + t).collect();
        let e = max_distance(&shown, &expected);
        assert!(e < 1e-6, "frame {f}: off by {e}");
    }
}

// ------------------------------------------------------------------ (c) rigid rotation

#[test]
fn a_rigidly_rotated_pose_rotates_the_bound_points_rigidly() {
    let centre = v(40.0, 100.0);
    let angles = [0.0, 35.0, -80.0, 160.0];
    let turned = |deg: f64| map_nodes(&rest(), |p| rotate_about(p, centre, deg));
    let s = sheet(&scene(&format!(
        "{}control turn {{ key 0 {}  key 10 {}  key 20 {} smooth  key 30 {} }}
         cel c skeleton rest control turn {{ key 0 a }}",
        limb("a", 5.0, false),
        inline(&turned(angles[0])),
        inline(&turned(angles[1])),
        inline(&turned(angles[2])),
        inline(&turned(angles[3])),
    )));
    let cel = &s.cels[0];
    let rel = &cel.keys[0].bound.as_ref().unwrap().rel;
    assert!(
        rel.iter().all(|r| matches!(r, Rel::Inside { .. })),
        "the limb lies inside the skeleton"
    );
    let drawn = points(&cel.keys[0].pose.drawing);
    for (f, deg) in [
        (0.0, angles[0]),
        (10.0, angles[1]),
        (20.0, angles[2]),
        (30.0, angles[3]),
    ] {
        let shown = points(&cel_at(cel, f));
        let expected: Vec<DVec2> = drawn.iter().map(|p| rotate_about(*p, centre, deg)).collect();
        let e = max_distance(&shown, &expected);
        assert!(e < 1e-6, "frame {f} ({deg}°): off by {e}");
        // Distances between points are preserved (sampled pairs, near and far).
        for i in (0..drawn.len()).step_by(7) {
            for j in (i + 1..drawn.len()).step_by(11) {
                let (a, b) = (drawn[i].distance(drawn[j]), shown[i].distance(shown[j]));
                assert!((a - b).abs() < 1e-6, "frame {f}: |p{i} p{j}| {a} became {b}");
            }
        }
    }
}

/// `ease-in-out`'s weight, the test's own: `3u² − 2u³`.
fn ease_in_out(u: f64) -> f64 {
    3.0 * u * u - 2.0 * u * u * u
}

#[test]
fn by_joints_a_turning_pose_turns_the_bound_points_rigidly_between_control_frames_too() {
    let centre = v(40.0, 100.0);
    let turned = |deg: f64| map_nodes(&rest(), |p| rotate_about(p, centre, deg));
    let text = |word: &str| {
        scene(&format!(
            "{}control turn {word} {{ key 0 rest ease-in-out  key 12 {} }}
             cel c skeleton rest control turn {{ key 0 a }}",
            limb("a", 5.0, false),
            inline(&turned(150.0)),
        ))
    };
    let (joints, positions) = (sheet(&text("joints")), sheet(&text("positions")));
    let drawn = points(&joints.cels[0].keys[0].pose.drawing);
    let mut shrunk: f64 = 0.0;
    for f in 0..=12 {
        // The oracle: the drawing turned about the shoulder by the law's share of 150°.
        let deg = 150.0 * ease_in_out(f64::from(f) / 12.0);
        let expected: Vec<DVec2> = drawn.iter().map(|p| rotate_about(*p, centre, deg)).collect();
        let e = max_distance(&points(&cel_at(&joints.cels[0], f64::from(f))), &expected);
        assert!(e < 1e-6, "frame {f} ({deg}°): off by {e}");
        let sk = frame::skeleton_at(&joints.cels[0], f64::from(f)).unwrap();
        let e = skeleton_distance(&sk, &nodes_skeleton(&turned(deg)));
        assert!(e < 1e-9, "frame {f}: the skeleton is off by {e}");
        shrunk = shrunk.max(max_distance(
            &points(&cel_at(&positions.cels[0], f64::from(f))),
            &expected,
        ));
    }
    assert!(
        shrunk > 20.0,
        "by positions the limb cuts the corner (off by {shrunk} px at most)"
    );
}

#[test]
fn by_joints_a_cel_on_its_keys_reference_skeletons_turns_them() {
    let turned = |deg: f64| map_nodes(&rest(), |p| rotate_about(p, v(40.0, 100.0), deg));
    let text = |word: &str| {
        scene(&format!(
            "{}skeleton up {{ {} }}
             cel c skeleton rest {word} {{ key 0 a ease-in-out  key 12 a skeleton up }}",
            limb("a", 5.0, false),
            piece(&turned(-120.0)),
        ))
    };
    let (joints, positions) = (sheet(&text("joints")), sheet(&text("")));
    assert!(joints.cels[0].joints.is_some() && positions.cels[0].joints.is_none());
    for f in 0..=12 {
        let deg = -120.0 * ease_in_out(f64::from(f) / 12.0);
        let sk = frame::skeleton_at(&joints.cels[0], f64::from(f)).unwrap();
        let e = skeleton_distance(&sk, &nodes_skeleton(&turned(deg)));
        assert!(e < 1e-9, "frame {f}: the skeleton is off by {e}");
        let w = ease_in_out(f64::from(f) / 12.0);
        let paper = nodes_skeleton(&rest()).lerp(&nodes_skeleton(&turned(-120.0)), w);
        let by_positions = frame::skeleton_at(&positions.cels[0], f64::from(f)).unwrap();
        // (The scene's text holds the nodes to 10 decimals.)
        let e = skeleton_distance(&by_positions, &paper);
        assert!(
            e < 1e-8,
            "frame {f}: without `joints` the paper's in-between, off by {e}"
        );
    }
}

// ------------------------------------------------------------------ (d) outside points

#[test]
fn points_outside_the_skeleton_never_move() {
    let wild = |k: f64| {
        map_nodes(&rest(), |p| {
            let q = rotate_about(p, v(40.0, 100.0), k * (p.x - 40.0) / 3.0);
            q + v(0.0, k * 10.0 * ((p.y - 100.0) / 25.0))
        })
    };
    let s = sheet(&scene(&format!(
        "{}{}control m {{ key 0 rest smooth  key 8 {} smooth  key 16 {} smooth  key 27 {} ease-in-out  key 40 {} }}
         cel c skeleton rest control m {{ key 0 a  key 10 b  hold 10  key 30 a ease-out  key 40 b }}",
        limb("a", 4.0, true),
        limb("b", -6.0, true),
        inline(&wild(0.5)),
        inline(&wild(-0.4)),
        inline(&wild(0.9)),
        inline(&wild(-0.2)),
    )));
    let cel = &s.cels[0];
    // The stroke above the skeleton (index 5) and the fill left of it (index 1) are identical in both
    // key drawings and wholly outside: they are where they were drawn at every frame, exactly.
    let drawn = &*cel.keys[0].pose.drawing;
    let rel = &cel.keys[0].bound.as_ref().unwrap().rel;
    let stroke_points: usize = drawn.strokes.iter().map(|s| s.points.len()).sum();
    let offset5: usize = drawn.strokes[..5].iter().map(|s| s.points.len()).sum();
    for k in 0..drawn.strokes[5].points.len() {
        assert_eq!(rel[offset5 + k], Rel::Outside);
    }
    let offset_fill1 = stroke_points + drawn.fills[0].points.len();
    for k in 0..drawn.fills[1].points.len() {
        assert_eq!(rel[offset_fill1 + k], Rel::Outside);
    }
    let mut moved_inside = false;
    for f in 0..=40 {
        let shown = cel_at(cel, f64::from(f));
        assert_eq!(shown.strokes[5].points, drawn.strokes[5].points, "frame {f}");
        assert_eq!(shown.fills[1].points, drawn.fills[1].points, "frame {f}");
        moved_inside |= shown.strokes[0].points != drawn.strokes[0].points;
        // The stroke leaving the skeleton: its outside end stays, its inside start follows the limb.
        let leaving = &shown.strokes[6].points;
        assert_eq!(leaving.last(), drawn.strokes[6].points.last(), "frame {f}");
    }
    assert!(moved_inside, "the inside of the limb does move");
    // Single key, every frame: whatever is outside stays, point for point.
    let single = sheet(&scene(&format!(
        "{}control m {{ key 0 rest smooth  key 10 {} smooth  key 20 {} smooth  key 40 {} }}
         cel c skeleton rest control m {{ key 0 a }}",
        limb("a", 4.0, true),
        inline(&wild(0.5)),
        inline(&wild(-0.7)),
        inline(&wild(0.3)),
    )));
    let cel = &single.cels[0];
    let key = &cel.keys[0];
    let drawn = points(&key.pose.drawing);
    let rel = &key.bound.as_ref().unwrap().rel;
    for f in 0..=40 {
        let shown = points(&cel_at(cel, f64::from(f)));
        for (k, r) in rel.iter().enumerate() {
            if *r == Rel::Outside {
                assert_eq!(shown[k], drawn[k], "frame {f}, point {k}");
            }
        }
    }
}

// ------------------------------------------------------------------ (e) holds

#[test]
fn a_held_key_is_driven_through_the_motion() {
    let up = map_nodes(&rest(), |p| {
        rotate_about(p, v(40.0, 100.0), 50.0 * (p.x - 40.0) / 150.0)
    });
    let down = map_nodes(&rest(), |p| {
        rotate_about(p, v(40.0, 100.0), -40.0 * (p.x - 40.0) / 150.0)
    });
    let drawings = limb("a", 4.0, false) + &limb("b", -6.0, false);
    let timeline = "key 0 a  key 5 b  hold 30";
    let driven = sheet(&scene(&format!(
        "{drawings}control m {{ key 0 rest smooth  key 15 {} smooth  key 25 {} smooth  key 35 rest }}
         cel c skeleton rest control m {{ {timeline} }}",
        inline(&up),
        inline(&down)
    )));
    let still = sheet(&scene(&format!("{drawings}cel c {{ {timeline} }}")));
    let (driven, still) = (&driven.cels[0], &still.cels[0]);
    let held = &*driven.keys[1].pose.drawing;
    let control = driven.control.as_ref().expect("driven by `m`");
    let mut previous: Option<Vec<DVec2>> = None;
    let mut changes = 0;
    for f in 5..=35 {
        let f = f64::from(f);
        // Without control, the hold holds.
        assert_eq!(cel_at(still, f), cel_at(still, 5.0), "frame {f}: the plain hold holds");
        // With control: the held image mapped through the frame's pose.
        let shown = points(&cel_at(driven, f));
        let pose = control.pose_at(f);
        let rel = &driven.keys[1].bound.as_ref().unwrap().rel;
        let expected: Vec<DVec2> = points(held)
            .iter()
            .zip(rel.iter())
            .map(|(p, r)| match *r {
                Rel::Inside { piece, l, w } => pose.to_display(piece, l, w),
                Rel::Outside => *p,
            })
            .collect();
        assert!(max_distance(&shown, &expected) < 1e-9, "frame {f}");
        if previous.as_ref().is_some_and(|p| max_distance(p, &shown) > 0.5) {
            changes += 1;
        }
        previous = Some(shown);
    }
    assert!(
        changes >= 25,
        "the held image moves on nearly every frame ({changes} of 30)"
    );
    assert!(max_distance(&points(&cel_at(driven, 15.0)), &points(&cel_at(driven, 25.0))) > 20.0);
}

// ------------------------------------------------------------------ (f) linear against smooth

#[test]
fn smooth_control_is_continuous_in_rate_where_linear_kinks() {
    let bend = |deg: f64, lift: f64| {
        map_nodes(&rest(), |p| {
            rotate_about(p, v(40.0, 100.0), deg * (p.x - 40.0) / 150.0) + v(0.0, lift)
        })
    };
    let poses = [rest(), bend(40.0, -10.0), bend(-30.0, 15.0), bend(60.0, 0.0)];
    let frames = [0.0, 10.0, 22.0, 36.0];
    let src = |law: &str| {
        scene(&format!(
            "{}control m {{ key 0 {} {law}  key 10 {} {law}  key 22 {} {law}  key 36 {} }}
             cel c skeleton rest control m {{ key 0 a }}",
            limb("a", 4.0, false),
            inline(&poses[0]),
            inline(&poses[1]),
            inline(&poses[2]),
            inline(&poses[3]),
        ))
    };
    let (linear, smooth) = (sheet(&src("linear")), sheet(&src("smooth")));
    let (linear, smooth) = (&linear.cels[0], &smooth.cels[0]);
    let sk = |cel: &Cel, f: f64| frame::skeleton_at(cel, f).expect("a bound cel has a skeleton");
    for (pose, &f) in poses.iter().zip(&frames) {
        let pose = nodes_skeleton(pose);
        assert!(
            skeleton_distance(&sk(linear, f), &pose) < 1e-9,
            "linear at control frame {f}"
        );
        assert!(
            skeleton_distance(&sk(smooth, f), &pose) < 1e-9,
            "smooth at control frame {f}"
        );
        // So the drawings are equal there too.
        let e = max_distance(&points(&cel_at(linear, f)), &points(&cel_at(smooth, f)));
        assert!(e < 1e-9, "the same drawing at control frame {f}");
    }
    for f in [5.0, 13.0, 19.0, 29.0] {
        let e = skeleton_distance(&sk(linear, f), &sk(smooth, f));
        assert!(e > 1.0, "linear and smooth differ between control frames ({f}: {e})");
        let e = max_distance(&points(&cel_at(linear, f)), &points(&cel_at(smooth, f)));
        assert!(e > 1.0, "and so do the drawings ({f}: {e})");
    }
    // Rate of every node coordinate just before and just after the interior control frames.
    let rate = |cel: &Cel, f: f64, h: f64| -> Vec<f64> {
        let (a, b) = (sk(cel, f).flatten(), sk(cel, f + h).flatten());
        a.iter().zip(&b).map(|(a, b)| (b - a) / h).collect()
    };
    let jump = |cel: &Cel, f: f64| {
        let (before, after) = (rate(cel, f, -1e-4), rate(cel, f, 1e-4));
        before
            .iter()
            .zip(&after)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    for f in [10.0, 22.0] {
        let (l, s) = (jump(linear, f), jump(smooth, f));
        assert!(l > 1.0, "linear kinks at control frame {f}: rate jumps by {l} px/frame");
        assert!(
            s < 1e-2,
            "smooth is continuous in rate at control frame {f}: jumps by {s}"
        );
    }
    // The bound points follow: the hand tip's rate is continuous with smooth, kinks with linear.
    let tip = |cel: &Cel, f: f64| {
        let d = cel_at(cel, f);
        d.strokes[0]
            .points
            .iter()
            .copied()
            .max_by(|a, b| a.x.total_cmp(&b.x))
            .unwrap()
    };
    let tip_at_rest = tip(linear, 0.0);
    let index = cel_at(linear, 0.0).strokes[0]
        .points
        .iter()
        .position(|p| *p == tip_at_rest)
        .unwrap();
    let point = |cel: &Cel, f: f64| cel_at(cel, f).strokes[0].points[index];
    let kink = |cel: &Cel, f: f64| {
        let h = 1e-4;
        ((point(cel, f + h) - point(cel, f)) / h - (point(cel, f) - point(cel, f - h)) / h).length()
    };
    assert!(kink(linear, 10.0) > 1.0 && kink(smooth, 10.0) < 1e-2);
}

// ------------------------------------------------------------------ (g) reuse

#[test]
fn one_control_sequence_drives_two_cels() {
    let up = map_nodes(&rest(), |p| {
        rotate_about(p, v(40.0, 100.0), 45.0 * (p.x - 40.0) / 150.0)
    });
    let s = sheet(&scene(&format!(
        "{}{}control m {{ key 0 rest smooth  key 12 {} smooth  key 24 rest smooth  key 36 {} }}
         cel arm skeleton rest control m {{ key 0 a  key 20 b }}
         cel ghost control m {{ key 0 b  hold 40 }}",
        limb("a", 4.0, false),
        limb("b", -6.0, false),
        inline(&up),
        inline(&map_nodes(&up, |p| p + v(10.0, 5.0))),
    )));
    let (arm, ghost) = (&s.cels[0], &s.cels[1]);
    let (ca, cg) = (arm.control.as_ref().unwrap(), ghost.control.as_ref().unwrap());
    assert!(Arc::ptr_eq(ca, cg), "one control sequence, shared");
    // The ghost names no skeleton: its reference is the control sequence's first pose.
    assert_eq!(*ghost.keys[0].bound.as_ref().unwrap().reference, *ca.keys[0].pose);
    for f in 0..=40 {
        let f = f64::from(f);
        let (a, g) = (
            frame::skeleton_at(arm, f).unwrap(),
            frame::skeleton_at(ghost, f).unwrap(),
        );
        assert_eq!(a, g, "frame {f}: one skeleton for both cels");
        assert_eq!(a, ca.pose_at(f));
    }
    for cel in [arm, ghost] {
        let last = &cel.keys[cel.keys.len() - 1];
        let moved = max_distance(&points(&cel_at(cel, 36.0)), &points(&last.pose.drawing));
        assert!(moved > 20.0, "`{}` is driven ({moved})", cel.name);
    }
    // At frame 30 both cels show `b` (the arm after its last key, the ghost held): on one skeleton, the
    // same drawing gives the same image.
    let e = max_distance(&points(&cel_at(arm, 30.0)), &points(&cel_at(ghost, 30.0)));
    assert!(e < 1e-9, "the same drawing on the same skeleton ({e})");
}

// ------------------------------------------------------------------ key skeletons, no control

/// A key drawn over its own reference skeleton is carried by its relative coordinates: the same limb
/// drawn 30 px lower over a skeleton 30 px lower shows exactly where the first key's limb does.
#[test]
fn a_key_drawn_over_its_own_skeleton_is_carried_by_relative_coordinates() {
    let low = map_nodes(&rest(), |p| p + v(0.0, 30.0));
    let lowered = limb("a", 4.0, false)
        .replace("drawing a", "drawing a_low")
        .split('(')
        .enumerate()
        .map(|(i, part)| {
            if i == 0 {
                return part.to_string();
            }
            let (x, tail) = part.split_once(',').unwrap();
            let (y, tail) = tail.split_once(')').unwrap();
            format!("({x},{:.10}){tail}", y.parse::<f64>().unwrap() + 30.0)
        })
        .collect::<Vec<_>>()
        .join("");
    let s = sheet(&scene(&format!(
        "{}{lowered}skeleton low {{ {} }}
         control m {{ key 0 rest  key 40 rest }}
         cel c skeleton rest control m {{ key 0 a  key 20 a_low skeleton low  key 40 a }}
         cel plain {{ key 0 a  key 20 a_low  key 40 a }}",
        limb("a", 4.0, false),
        piece(&low),
    )));
    let (bound, plain) = (&s.cels[0], &s.cels[1]);
    let first = points(&cel_at(bound, 0.0));
    for f in 0..=40 {
        let e = max_distance(&first, &points(&cel_at(bound, f64::from(f))));
        assert!(e < 1e-9, "frame {f}: the bound limb stays put ({e})");
    }
    let e = max_distance(&first, &points(&cel_at(plain, 20.0)));
    assert!(
        (e - 30.0).abs() < 1e-9,
        "unbound, the lowered drawing is 30 px lower ({e})"
    );

    // Without a control sequence, the frame's skeleton is the in-between of the keys' skeletons.
    let s = sheet(&scene(&format!(
        "{}{lowered}skeleton low {{ {} }}
         cel c {{ key 0 a skeleton rest ease-in  key 20 a_low skeleton low }}",
        limb("a", 4.0, false),
        piece(&low),
    )));
    let cel = &s.cels[0];
    assert!(cel.control.is_none() && cel.rigged);
    let expected = nodes_skeleton(&rest()).lerp(&nodes_skeleton(&low), 0.25);
    assert!(skeleton_distance(&frame::skeleton_at(cel, 10.0).unwrap(), &expected) < 1e-9);
    // Both keys have the same relative coordinates: the in-between is the limb on that skeleton,
    // 30·0.25 px lower.
    let e = max_distance(
        &points(&cel_at(cel, 10.0)),
        &points(&cel_at(cel, 0.0))
            .iter()
            .map(|p| *p + v(0.0, 7.5))
            .collect::<Vec<_>>(),
    );
    assert!(e < 1e-9, "{e}");
}

/// `smooth` keys on a bound cel in-between linearly (with a warning): the same film as linear keys.
#[test]
fn smooth_keys_on_a_bound_cel_are_linear() {
    let up = map_nodes(&rest(), |p| {
        rotate_about(p, v(40.0, 100.0), 30.0 * (p.x - 40.0) / 150.0)
    });
    let src = |law: &str| {
        scene(&format!(
            "{}{}control m {{ key 0 rest smooth  key 15 {} smooth  key 30 rest }}
             cel c skeleton rest control m {{ key 0 a {law}  key 10 b {law}  key 20 a {law}  key 30 b }}",
            limb("a", 4.0, false),
            limb("b", -8.0, false),
            inline(&up)
        ))
    };
    let checked = inbetween::check("smooth.dope", &src("smooth"));
    assert!(
        checked
            .diagnostics
            .iter()
            .any(|d| !d.is_error() && d.message.contains("in-between linearly"))
    );
    let (smooth, linear) = (sheet(&src("smooth")), sheet(&src("linear")));
    for f in 0..=40 {
        let f = f64::from(f);
        assert_eq!(cel_at(&smooth.cels[0], f), cel_at(&linear.cels[0], f), "frame {f}");
    }
}

// ------------------------------------------------------------------ index pairing

/// Key drawings with equal point counts are paired point by point (the drawer's own correspondence),
/// bound or not: the issue's keys (0,0) (10,0) (20,0) and (0,10) (2,10) (20,10), moved onto the
/// skeleton, meet halfway at (0,5) (6,5) (20,5). Binding splits the pair's segments alike, so the bound
/// cel keeps the pairing: its in-between holds the same three points, with the added ones on its edges.
#[test]
fn equal_point_counts_pair_by_index_bound_or_not() {
    let s = sheet(&scene(
        "drawing a { stroke (60,90) (70,90) (80,90) }
         drawing b { stroke (60,100) (62,100) (80,100) }
         control m { key 0 rest  key 40 rest }
         cel plain { key 0 a  key 20 b }
         cel c skeleton rest control m { key 0 a  key 20 b }",
    ));
    let halfway = [v(60.0, 95.0), v(66.0, 95.0), v(80.0, 95.0)];
    let plain = points(&cel_at(&s.cels[0], 10.0));
    assert!(max_distance(&plain, &halfway) < 1e-12, "{plain:?}");
    let bound = points(&cel_at(&s.cels[1], 10.0));
    assert!(bound.len() > 3, "binding split the segments: {bound:?}");
    for want in halfway {
        assert!(
            bound.iter().any(|p| p.distance(want) < 1e-9),
            "{want} is in the bound in-between {bound:?}"
        );
    }
    assert!(
        bound
            .iter()
            .all(|p| (p.y - 95.0).abs() < 1e-9 && (60.0..=80.0).contains(&p.x))
    );
    assert!(
        bound.windows(2).all(|w| w[0].x < w[1].x),
        "in order along the stroke: {bound:?}"
    );
}

// ------------------------------------------------------------------ (h) no garbage

#[test]
fn every_frame_of_the_limb_films_is_finite_and_on_the_page() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut films = Vec::new();
    for name in ["limb_linear", "limb_smooth", "limb_hold"] {
        films.push(format!("scenes/{name}.dope"));
    }
    for dir in ["tests/warn"] {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            let p = e.unwrap().path();
            let file = p.file_name().unwrap().to_string_lossy().to_string();
            if file.starts_with("skeleton_") && file.ends_with(".dope") {
                films.push(format!("{dir}/{file}"));
            }
        }
    }
    films.sort();
    assert!(films.len() >= 7);
    for name in &films {
        let checked = inbetween::check_file(&inbetween::FileLoader, &root.join(name)).unwrap();
        let sheet = checked.sheet.unwrap_or_else(|| panic!("{name} checks"));
        let (w, h) = (f64::from(sheet.film.width), f64::from(sheet.film.height));
        for f in 0..sheet.film.frames {
            let frame = frame::frame(&sheet, f);
            for plane in &frame.planes {
                let all = plane
                    .strokes
                    .iter()
                    .flat_map(|s| &s.points)
                    .chain(plane.fills.iter().flat_map(|f| &f.points));
                for p in all {
                    assert!(p.is_finite(), "{name} frame {f}: {p}");
                    assert!(
                        (-w..=2.0 * w).contains(&p.x) && (-h..=2.0 * h).contains(&p.y),
                        "{name} frame {f}: {p} is far off the page"
                    );
                }
                for s in &plane.strokes {
                    assert!(s.width.is_finite() && s.width > 0.0, "{name} frame {f}");
                }
            }
        }
    }
    // The limb films' bound cels move, and what is drawn outside their skeletons does not.
    for name in ["limb_linear", "limb_smooth", "limb_hold"] {
        let text = std::fs::read_to_string(root.join(format!("scenes/{name}.dope"))).unwrap();
        let sheet = inbetween::check(name, &text).sheet.unwrap();
        let arm = sheet.cels.iter().find(|c| c.name == "arm").unwrap();
        let key = &arm.keys[arm.keys.len() - 1];
        let rel = &key.bound.as_ref().unwrap().rel;
        let drawn = points(&key.pose.drawing);
        for f in [20.0, 32.0] {
            let shown = points(&cel_at(arm, f));
            let mut inside_moved = 0.0f64;
            for (k, r) in rel.iter().enumerate() {
                match r {
                    Rel::Outside => assert_eq!(shown[k], drawn[k], "{name} frame {f}: outside point {k}"),
                    Rel::Inside { .. } => inside_moved = inside_moved.max(shown[k].distance(drawn[k])),
                }
            }
            assert!(inside_moved > 30.0, "{name} frame {f}: the arm moves");
        }
    }
}

// ------------------------------------------------------------------ known problems

/// Keys naming their own skeletons of different shapes, on a cel with neither `skeleton` nor
/// `control`, are not compared with each other: the scene checks, and the in-between collapses points
/// towards (0, 0) (a relative coordinate in a piece the interpolated skeleton lacks).
#[test]
fn key_skeletons_of_different_shapes_without_a_cel_reference_are_an_error() {
    let two = "skeleton two { core (150,180) (190,180) plus (150,170) (190,170) minus (150,190) (190,190)
                              core (40,100) (190,100) plus (40,75) (190,75) minus (40,125) (190,125) }";
    let text = scene(&format!(
        "{}{two}
         cel c {{ key 0 a skeleton rest  key 10 a skeleton two }}",
        limb("a", 4.0, false)
    ));
    let checked = inbetween::check("t.dope", &text);
    assert!(
        checked.sheet.is_none(),
        "the skeletons `rest` and `two` differ in shape"
    );
}

/// A skeleton named only by a key inside a `sequence` (played by a cel) is reported as never used.
#[test]
fn a_skeleton_named_by_a_sequence_key_is_used() {
    let text = scene(&format!(
        "{}sequence q {{ key 0 a skeleton rest  key 10 a skeleton rest }}
         cel c {{ play q }}",
        limb("a", 4.0, false)
    ));
    let checked = inbetween::check("t.dope", &text);
    assert!(checked.sheet.is_some());
    let messages: Vec<&str> = checked.diagnostics.iter().map(|d| d.message.as_str()).collect();
    assert!(messages.is_empty(), "{messages:?}");
}

/// A key skeleton error inside a sequence played 3 times is reported 3 times (the drawing mismatch of a
/// sequence played many times is reported once).
#[test]
fn key_skeleton_errors_in_a_sequence_played_many_times_are_reported_once() {
    let short = "skeleton short { core (40,100) (190,100) plus (40,75) (190,75) minus (40,125) (190,125) }";
    let text = scene(&format!(
        "{}{short}
         sequence q length 10 {{ key 0 a skeleton nope  key 5 a skeleton short }}
         cel c skeleton rest {{ play q times 3 }}",
        limb("a", 4.0, false)
    ));
    let checked = inbetween::check("t.dope", &text);
    let rendered = checked.sources.render(&checked.diagnostics, false);
    assert_eq!(
        inbetween::diag::error_count(&checked.diagnostics),
        2,
        "one unknown skeleton, one shape mismatch:\n{rendered}"
    );
}

/// The paper's proposed extension: a camera on the control sequence turns only the skeleton, and the
/// bound image follows exactly, rotated about the pivot.
#[test]
fn a_camera_on_a_control_sequence_turns_the_bound_image() {
    let scene = |camera: &str| {
        format!(
            r#"film "cc" {{ size 300 x 300 frames 11 }}
            skeleton rest {{ core (150,250) (150,150) (150,50)  plus (130,250) (130,150) (130,50)  minus (170,250) (170,150) (170,50) }}
            control c {{ key 0 rest  key 10 rest {camera} }}
            drawing d {{ stroke (150,240) (145,200) (155,160) (150,120) (148,80) width 2  stroke (10,10) (20,20) }}
            cel x control c {{ key 0 d }}"#
        )
    };
    let turned = inbetween::check(
        "t.dope",
        &scene("camera about (150,250) { key 0 rotate 0  key 10 rotate 90 }"),
    );
    let plain = inbetween::check("p.dope", &scene(""));
    let (turned, plain) = (turned.sheet.expect("valid"), plain.sheet.expect("valid"));
    let at = |s: &inbetween::model::Sheet, f: f64| {
        let cel = &s.cels[0];
        inbetween::frame::cel_at(cel, f, inbetween::frame::skeleton_at(cel, f).as_ref())
    };
    let (a, b) = (at(&plain, 10.0), at(&turned, 10.0));
    let pivot = glam::DVec2::new(150.0, 250.0);
    for (p, q) in a.strokes[0].points.iter().zip(&b.strokes[0].points) {
        let d = *p - pivot;
        // 90° counter-clockwise on screen (y down): (dx, dy) → (dy, −dx).
        let expected = pivot + glam::DVec2::new(d.y, -d.x);
        assert!((*q - expected).length() < 1e-9, "{q} vs {expected}");
    }
    assert_eq!(
        a.strokes[1].points, b.strokes[1].points,
        "points outside the skeleton stay put"
    );
    // The geometry, not where each scene's text writes it (the camera shifts the statements).
    let (a, b) = (at(&plain, 0.0), at(&turned, 0.0));
    let geometry = |d: &inbetween::model::Drawing| {
        let strokes: Vec<_> = d.strokes.iter().map(|s| (s.points.clone(), s.width, s.color)).collect();
        let fills: Vec<_> = d.fills.iter().map(|f| (f.points.clone(), f.color)).collect();
        format!("{strokes:?} {fills:?}")
    };
    assert_eq!(geometry(&a), geometry(&b), "no turn at frame 0");
}
