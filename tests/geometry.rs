//! Evaluated geometry: what the per-frame stages compute, as snapshots (numbers at 4 decimals) and as
//! properties of the key-frame system (exact keys, holds, plays, rotation on arcs, smooth runs).

use glam::DVec2;
use inbetween::frame::{self, Frame};
use inbetween::model::{Rgba, Sheet};
use std::fmt::Write;

/// A cel's drawing at a frame, on its skeleton if it has one (what `compose` does).
fn cel_at(cel: &inbetween::model::Cel, frame: f64) -> inbetween::model::Drawing {
    frame::cel_at(cel, frame, frame::skeleton_at(cel, frame).as_ref())
}

fn sheet(text: &str) -> Sheet {
    let checked = inbetween::check("test.dope", text);
    checked
        .sheet
        .unwrap_or_else(|| panic!("{}", checked.sources.render(&checked.diagnostics, false)))
}

fn rgba(c: Rgba) -> String {
    format!("rgba({:.4}, {:.4}, {:.4}, {:.4})", c.r, c.g, c.b, c.a)
}

fn points(p: &[DVec2]) -> String {
    p.iter()
        .map(|p| format!("({:.4}, {:.4})", p.x, p.y))
        .collect::<Vec<_>>()
        .join(" ")
}

/// A frame as text, numbers at 4 decimals.
fn describe(sheet: &Sheet, frame: &Frame) -> String {
    let mut out = String::new();
    let bg = frame.background.map_or("none".to_string(), rgba);
    writeln!(
        out,
        "frame {} ({} x {}, background {bg})",
        frame.number, frame.width, frame.height
    )
    .unwrap();
    for plane in &frame.planes {
        let cel = &sheet.cels[plane.cel];
        writeln!(out, "cel `{}` level {}", cel.name, cel.level).unwrap();
        for f in &plane.fills {
            writeln!(out, "  fill {} {}", rgba(f.color), points(&f.points)).unwrap();
        }
        for s in &plane.strokes {
            let kind = if s.closed { "closed" } else { "open" };
            writeln!(
                out,
                "  stroke {kind} width {:.4} {} {}",
                s.width,
                rgba(s.color),
                points(&s.points)
            )
            .unwrap();
        }
    }
    out
}

#[test]
fn example_scenes_evaluate_as_snapshotted() {
    insta::glob!("../scenes", "*.dope", |path| {
        if path.file_stem().is_some_and(|s| s == "reference") {
            return; // 1080p with hundreds of points: covered by its golden frames instead.
        }
        // Read as a file: a scene may include files and import SVG beside it.
        let checked = inbetween::check_file(&inbetween::FileLoader, path).unwrap();
        let s = checked
            .sheet
            .unwrap_or_else(|| panic!("{}", checked.sources.render(&checked.diagnostics, false)));
        let mut text = String::new();
        for &f in &s.film.verify {
            text.push_str(&describe(&s, &frame::frame(&s, f)));
        }
        insta::assert_snapshot!(text);
    });
}

const KEYS: &str = r#"film "k" { size 200 x 100 frames 60 }
drawing a { stroke (0,0) (10,0) width 2 color #000  fill (0,0) (4,0) (4,4) color #f00 }
drawing b { stroke (0,10) (5,15) (10,10) (20,10) width 4 color #00f  fill (10,10) (20,10) (20,20) (10,20) color #0f0 }
sequence cycle length 10 { key 0 a  key 5 b }
cel c {
  key 0 a ease-in
  key 10 b
  hold 5
  key 20 a steps(2)
  key 30 b
  play cycle at 40 times 2
}
"#;

#[test]
fn key_frames_are_exact_and_holds_hold() {
    let s = sheet(KEYS);
    let cel = &s.cels[0];
    let frames: Vec<u32> = cel.keys.iter().map(|k| k.frame).collect();
    // hold 5 adds a held copy at 15; play cycle twice at 40 adds 40, 45, 50, 55.
    assert_eq!(frames, [0, 10, 15, 20, 30, 40, 45, 50, 55]);
    for key in &cel.keys {
        assert_eq!(
            cel_at(cel, f64::from(key.frame)),
            *key.pose.drawing,
            "key at {}",
            key.frame
        );
    }
    let b = &*cel.keys[1].pose.drawing;
    for f in 10..=15 {
        assert_eq!(cel_at(cel, f64::from(f)), *b, "held at {f}");
    }
    // Before the first key and after the last, the end keys' images.
    assert_eq!(cel_at(cel, 59.0), *cel.keys[8].pose.drawing);
    // steps(2) from 20 to 30: a until 25, then halfway, then b at 30.
    assert_eq!(cel_at(cel, 24.0), *cel.keys[3].pose.drawing);
    let mid = cel_at(cel, 25.0);
    assert!((mid.strokes[0].width - 3.0).abs() < 1e-12, "halfway width at the step");
}

#[test]
fn ease_in_weights_the_interval() {
    let s = sheet(KEYS);
    let d = cel_at(&s.cels[0], 5.0);
    // u = 0.5, s = 0.25: width 2 → 4 gives 2.5.
    assert!((d.strokes[0].width - 2.5).abs() < 1e-12);
    assert_eq!(
        d.strokes[0].points.len(),
        4,
        "resampled to the union of both strokes' vertices"
    );
}

#[test]
fn rotation_moves_points_on_arcs() {
    let s = sheet(
        r#"film "r" { size 200 x 200 frames 11 }
        drawing arm { stroke (100,100) (150,100) }
        cel c { key 0 arm rotate 0 about (100,100)  key 10 arm rotate 90 }"#,
    );
    let cel = &s.cels[0];
    for f in 0..=10 {
        let tip = cel_at(cel, f64::from(f)).strokes[0].points[1];
        assert!(
            (tip.distance(DVec2::new(100.0, 100.0)) - 50.0).abs() < 1e-9,
            "frame {f}: on the arc"
        );
    }
    let end = cel_at(cel, 10.0).strokes[0].points[1];
    assert!(
        (end - DVec2::new(100.0, 50.0)).length() < 1e-9,
        "90° counter-clockwise on screen points up"
    );
    let half = cel_at(cel, 5.0).strokes[0].points[1];
    let expected = DVec2::new(
        100.0 + 50.0 * 45f64.to_radians().cos(),
        100.0 - 50.0 * 45f64.to_radians().sin(),
    );
    assert!((half - expected).length() < 1e-9);
}

#[test]
fn smooth_keys_move_points_on_akima_curves() {
    let src = |law: &str| {
        format!(
            r#"film "s" {{ size 200 x 200 frames 31 }}
            drawing p0 {{ stroke (0,0) (1,0) }}
            drawing p1 {{ stroke (50,80) (51,80) }}
            drawing p2 {{ stroke (100,0) (101,0) }}
            drawing p3 {{ stroke (150,60) (151,60) }}
            cel c {{ key 0 p0 {law}  key 10 p1 {law}  key 20 p2 {law}  key 30 p3 }}"#
        )
    };
    let smooth = sheet(&src("smooth"));
    let linear = sheet(&src("linear"));
    let at = |s: &Sheet, f: f64| cel_at(&s.cels[0], f).strokes[0].points[0];
    for (f, x, y) in [
        (0.0, 0.0, 0.0),
        (10.0, 50.0, 80.0),
        (20.0, 100.0, 0.0),
        (30.0, 150.0, 60.0),
    ] {
        assert!(
            (at(&smooth, f) - DVec2::new(x, y)).length() < 1e-9,
            "smooth passes through the key at {f}"
        );
    }
    // Linear has a kink at frame 10; the smooth path's rate is continuous there.
    let rate = |s: &Sheet, f: f64, h: f64| (at(s, f + h) - at(s, f)) / h;
    let (before, after) = (rate(&smooth, 10.0, -1e-4), rate(&smooth, 10.0, 1e-4));
    assert!((before - after).length() < 1e-2, "smooth: {before} vs {after}");
    let (before, after) = (rate(&linear, 10.0, -1e-4), rate(&linear, 10.0, 1e-4));
    assert!((before - after).length() > 1.0, "linear kinks: {before} vs {after}");
    assert!(
        (at(&smooth, 5.0) - at(&linear, 5.0)).length() > 1.0,
        "the curves differ between keys"
    );
}

#[test]
fn the_camera_transforms_the_composite() {
    let s = sheet(
        r#"film "c" { size 200 x 100 frames 11 }
        drawing d { stroke (100,50) (150,50) width 2 }
        cel c { key 0 d }
        camera { key 0  key 10 pan 10 tilt 5 zoom 2 rotate 90 }"#,
    );
    let f = frame::frame(&s, 10);
    let p = &f.planes[0].strokes[0];
    // The centre stays (then pans); (150,50) is 50 right of it, zoomed to 100, turned to point up.
    assert!((p.points[0] - DVec2::new(110.0, 55.0)).length() < 1e-9);
    assert!((p.points[1] - DVec2::new(110.0, -45.0)).length() < 1e-9);
    assert!((p.width - 4.0).abs() < 1e-9, "widths scale with the zoom");
}

#[test]
fn geometry_outside_the_frame_is_dropped() {
    let s = sheet(
        r#"film "o" { size 100 x 100 }
        drawing d { stroke (10,10) (20,20) width 2  stroke (500,500) (600,600) width 2  fill (-50,-50) (-40,-50) (-40,-40) }
        cel c { key 0 d }"#,
    );
    let f = frame::frame(&s, 0);
    assert_eq!(f.planes[0].strokes.len(), 1);
    assert!(f.planes[0].fills.is_empty());
}
