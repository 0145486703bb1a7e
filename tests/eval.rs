//! `inbetween eval`: a frame's evaluated geometry as JSON (snapshotted) and as SVG, and
//! `render --show-skeletons`.

use std::process::{Command, Output};

const LIMB: &str = r#"film "limb" { size 200 x 160 frames 13 background #fff }
skeleton rest {
  core  (100,150) (100,90) (100,30)
  plus  (80,150) (80,90) (80,30)
  minus (120,150) (120,90) (120,30)
}
control bend {
  key 0 rest
  key 12 { core (100,150) (110,90) (160,50)  plus (80,148) (90,85) (150,32)  minus (120,152) (130,95) (170,68) }
}
drawing arm {
  stroke (100,145) (100,35) width 3 color #224
  fill (90,140) (110,140) (100,120) color #c84
  stroke (150,20) (190,20) width 2 color #888
}
cel arm skeleton rest control bend { key 0 arm }
"#;

fn run(dir: &std::path::Path, args: &[&str]) -> Output {
    std::fs::write(dir.join("limb.dope"), LIMB).unwrap();
    Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn json_lists_every_cel_stroke_and_skeleton_node() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(dir.path(), &["eval", "limb.dope", "--frame", "6", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let json = String::from_utf8(o.stdout).unwrap();
    assert!(
        json.contains("\"skeleton\": {\"pieces\": [{\"core\": [[100, 150], "),
        "{json}"
    );
    // The grey stroke lies outside the skeleton: it never moves (its long segment split, still on y = 20).
    assert!(
        json.contains("\"points\": [[150, 20], ") && json.contains("[190, 20]]"),
        "{json}"
    );
    insta::assert_snapshot!(json);
}

#[test]
fn json_is_the_default_and_frames_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let a = run(dir.path(), &["eval", "limb.dope", "--frame", "3"]);
    let b = run(dir.path(), &["eval", "limb.dope", "--frame", "3", "--json"]);
    assert_eq!(a.stdout, b.stdout);
    let o = run(dir.path(), &["eval", "limb.dope", "--frame", "13"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("past the film"));
}

#[test]
fn svg_writes_cels_in_plane_order_with_optional_skeletons() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(
        dir.path(),
        &["eval", "limb.dope", "--frame", "12", "--svg", "out/f12.svg"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stdout.is_empty(), "--svg alone prints nothing");
    let svg = std::fs::read_to_string(dir.path().join("out/f12.svg")).unwrap();
    assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"200\" height=\"160\""));
    assert!(
        svg.contains("<g id=\"cel-arm\">") && !svg.contains("skeleton-arm"),
        "{svg}"
    );
    assert!(
        svg.find("fill=\"#cc8844\"").unwrap() < svg.find("stroke=\"#222244\"").unwrap(),
        "paint under ink"
    );
    let o = run(
        dir.path(),
        &[
            "eval",
            "limb.dope",
            "--frame",
            "12",
            "--svg",
            "s.svg",
            "--show-skeletons",
        ],
    );
    assert_eq!(o.status.code(), Some(0));
    assert!(
        std::fs::read_to_string(dir.path().join("s.svg"))
            .unwrap()
            .contains("<g id=\"skeleton-arm\"")
    );
}

#[test]
fn show_skeletons_draws_over_the_frames() {
    let dir = tempfile::tempdir().unwrap();
    let plain = run(
        dir.path(),
        &["render", "limb.dope", "-q", "--frames", "6", "-o", "plain.png"],
    );
    let shown = run(
        dir.path(),
        &[
            "render",
            "limb.dope",
            "-q",
            "--frames",
            "6",
            "-o",
            "shown.png",
            "--show-skeletons",
        ],
    );
    assert_eq!((plain.status.code(), shown.status.code()), (Some(0), Some(0)));
    let a = image::open(dir.path().join("plain.png")).unwrap().to_rgba8();
    let b = image::open(dir.path().join("shown.png")).unwrap().to_rgba8();
    let changed = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(changed > 100, "the overlay changed {changed} pixels");
    // The overlay's red is on the core, at the control pose's node (110, 90) halfway.
    let reddish = b
        .pixels()
        .filter(|p| p.0[0] > 200 && p.0[1] < 120 && p.0[2] < 100)
        .count();
    assert!(reddish > 20, "{reddish} red pixels");
}
