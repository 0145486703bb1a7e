//! `inbetween verify`: deliberate changes fail with a diff image and reports, missing and stale goldens
//! fail, a size change fails clearly, `--update` blesses, and a 1-level difference passes by default.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SCENE: &str = r#"film "v" { size 64 x 48 frames 12 background #f0f0f0 verify 0 6 }
drawing a { stroke (4,4) (30,20) width 3 color #222  fill (40,30) (60,30) (60,44) color #c84 }
drawing b { stroke (10,30) (20,40) (60,10) width 2 color #222  fill (30,4) (50,4) (50,20) color #48c }
cel c { key 0 a ease-in-out  key 11 b }
"#;

struct Project {
    dir: tempfile::TempDir,
}

impl Project {
    fn new() -> Project {
        let p = Project {
            dir: tempfile::tempdir().unwrap(),
        };
        p.write_scene(SCENE);
        p
    }

    fn path(&self, rel: &str) -> PathBuf {
        self.dir.path().join(rel)
    }

    fn write_scene(&self, text: &str) {
        std::fs::write(self.path("shot.dope"), text).unwrap();
    }

    fn verify(&self, extra: &[&str]) -> Output {
        self.run(&[&["verify", "shot.dope", "--golden", "golden"], extra].concat())
    }

    /// `inbetween` with these arguments, in the project's folder.
    fn run(&self, args: &[&str]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_inbetween"))
            .current_dir(self.dir.path())
            .env_remove("INBETWEEN_BLESS")
            .args(args)
            .output()
            .unwrap()
    }

    fn bless(&self) {
        let o = self.verify(&["--update"]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    }
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn edit_golden(path: &Path, f: impl Fn(&mut image::RgbaImage)) {
    let mut img = image::open(path).unwrap().to_rgba8();
    f(&mut img);
    img.save(path).unwrap();
}

#[test]
fn update_writes_references_and_then_everything_passes() {
    let p = Project::new();
    let o = p.verify(&["--update"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        text(&o).contains("new      shot frame 0: wrote golden/shot/0000.png"),
        "{}",
        text(&o)
    );
    assert!(p.path("golden/shot/0006.png").exists());
    let o = p.verify(&[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("pass     shot frame 6"));
    assert!(text(&o).contains("verify: 2 passed, 0 failed"));
}

#[test]
fn a_changed_scene_fails_with_a_diff_image_and_reports() {
    let p = Project::new();
    p.bless();
    p.write_scene(&SCENE.replace("#c84", "#0c4"));
    let o = p.verify(&["--report", "out/report.html", "--junit", "out/junit.xml"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let out = text(&o);
    assert!(
        out.contains("FAIL     shot frame 0:") && out.contains("pixels differ"),
        "{out}"
    );
    assert!(out.contains("diff written to verify-diff/shot/0000.png"), "{out}");
    let diff = image::open(p.path("verify-diff/shot/0000.png")).unwrap();
    assert_eq!((diff.width(), diff.height()), (64 * 3, 48), "expected | diff | actual");
    let html = std::fs::read_to_string(p.path("out/report.html")).unwrap();
    assert!(
        html.contains("data:image/png;base64,") && html.contains("shot frame 0"),
        "self-contained report"
    );
    let junit = std::fs::read_to_string(p.path("out/junit.xml")).unwrap();
    assert!(
        junit.contains("<failure") && junit.contains("failures=\"2\""),
        "{junit}"
    );
    // Blessing the change makes it pass, and says what changed.
    let o = p.verify(&["--update"]);
    assert!(text(&o).contains("updated  shot frame 0:"), "{}", text(&o));
    assert_eq!(p.verify(&[]).status.code(), Some(0));
}

#[test]
fn a_one_level_difference_passes_at_the_default_tolerance() {
    let p = Project::new();
    p.bless();
    let golden = p.path("golden/shot/0006.png");
    edit_golden(&golden, |img| {
        for px in img.pixels_mut().step_by(3) {
            px.0[1] = px.0[1].saturating_add(1);
        }
    });
    assert_eq!(p.verify(&[]).status.code(), Some(0), "1 level passes");
    edit_golden(&golden, |img| img.get_pixel_mut(10, 10).0[0] ^= 0x40);
    let o = p.verify(&[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o).contains("1 pixel differs (largest channel difference 64"),
        "{}",
        text(&o)
    );
    assert_eq!(p.verify(&["--max-diff-pixels", "1"]).status.code(), Some(0));
    assert_eq!(
        p.verify(&["--max-diff-pixels", "0.1%"]).status.code(),
        Some(0),
        "1 of 3072 pixels"
    );
    assert_eq!(p.verify(&["--tolerance", "64"]).status.code(), Some(0));
    assert_eq!(
        p.verify(&["--ssim", "0.8"]).status.code(),
        Some(0),
        "perceptually close"
    );
    assert_eq!(p.verify(&["--ssim", "0.99"]).status.code(), Some(1));
}

#[test]
fn missing_and_stale_goldens_fail() {
    let p = Project::new();
    p.bless();
    std::fs::remove_file(p.path("golden/shot/0000.png")).unwrap();
    std::fs::copy(p.path("golden/shot/0006.png"), p.path("golden/shot/0009.png")).unwrap();
    let o = p.verify(&[]);
    assert_eq!(o.status.code(), Some(1));
    let out = text(&o);
    assert!(
        out.contains("FAIL     shot frame 0: no golden at golden/shot/0000.png"),
        "{out}"
    );
    assert!(
        out.contains("the golden golden/shot/0009.png is verified by no frame of the scene"),
        "{out}"
    );
    // With explicit frames the other goldens are not stale.
    assert_eq!(p.verify(&["--frames", "6"]).status.code(), Some(0));
    let o = p.verify(&["--update"]);
    assert!(text(&o).contains("removed"), "{}", text(&o));
    assert!(!p.path("golden/shot/0009.png").exists());
    assert_eq!(p.verify(&[]).status.code(), Some(0));
}

#[test]
fn a_size_change_fails_clearly() {
    let p = Project::new();
    p.bless();
    p.write_scene(&SCENE.replace("size 64 x 48", "size 80 x 48"));
    let o = p.verify(&[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o).contains("the frame is 80 x 48 but the golden golden/shot/0000.png is 64 x 48"),
        "{}",
        text(&o)
    );
}

#[test]
fn an_unreadable_golden_fails() {
    let p = Project::new();
    p.bless();
    std::fs::write(p.path("golden/shot/0000.png"), b"not a png").unwrap();
    let o = p.verify(&[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o).contains("cannot read the golden golden/shot/0000.png"),
        "{}",
        text(&o)
    );
}

#[test]
fn scene_and_usage_errors_exit_2() {
    let p = Project::new();
    p.write_scene(&SCENE.replace(" verify 0 6", ""));
    let o = p.verify(&[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("has no `verify` frames"), "{}", text(&o));
    assert_eq!(
        p.verify(&["--frames", "3"]).status.code(),
        Some(1),
        "explicit frames, missing goldens"
    );
    let o = p.verify(&["--frames", "30"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("frame 30 is past the film's last frame, 11"),
        "{}",
        text(&o)
    );
    p.write_scene("film \"x\" { size 0 x 4 }");
    assert_eq!(p.verify(&[]).status.code(), Some(2));
    assert_eq!(p.verify(&["--max-diff-pixels", "lots"]).status.code(), Some(2));
    assert_eq!(p.verify(&["--ssim", "2"]).status.code(), Some(2));
}

#[test]
fn the_bless_variable_updates_like_the_flag() {
    let p = Project::new();
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(p.dir.path())
        .env("INBETWEEN_BLESS", "1")
        .args(["verify", "shot.dope", "--golden", "golden"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(p.path("golden/shot/0000.png").exists());
}

#[test]
fn exr_goldens_are_compared_as_floats() {
    let p = Project::new();
    let o = p.verify(&["--update", "--exr"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(p.path("golden/shot/0000.exr").exists() && !p.path("golden/shot/0000.png").exists());
    let o = p.verify(&[]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "existing EXR goldens are used without --exr: {}",
        text(&o)
    );
    assert!(!text(&o).contains("verified by no frame"), "EXR goldens are not stale");
    p.write_scene(&SCENE.replace("#c84", "#0c4"));
    let o = p.verify(&[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).contains("(largest linear difference 0."), "{}", text(&o));
    assert!(p.path("verify-diff/shot/0000.png").exists());
    assert_eq!(
        p.verify(&["--epsilon", "1"]).status.code(),
        Some(0),
        "everything within epsilon 1"
    );
}

#[test]
fn two_scenes_of_one_name_are_an_error_naming_both() {
    let p = Project::new();
    std::fs::create_dir(p.path("other")).unwrap();
    std::fs::write(p.path("other/shot.dope"), SCENE).unwrap();
    let o = p.verify(&["other/shot.dope", "--update"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("`shot.dope` and `other/shot.dope` both verify against"),
        "{}",
        text(&o)
    );
    assert!(!p.path("golden/shot").exists(), "neither wrote the other's references");
}

#[test]
fn a_diff_image_goes_when_its_frame_passes_again() {
    let p = Project::new();
    p.bless();
    let golden = std::fs::read(p.path("golden/shot/0006.png")).unwrap();
    p.write_scene(&SCENE.replace("#f0f0f0", "#0f0f0f"));
    assert_eq!(p.verify(&[]).status.code(), Some(1));
    assert!(p.path("verify-diff/shot/0006.png").exists(), "the failure's diff image");
    p.write_scene(SCENE);
    assert_eq!(p.verify(&[]).status.code(), Some(0));
    assert!(
        !p.path("verify-diff/shot/0006.png").exists(),
        "gone once the frame passes"
    );
    assert_eq!(std::fs::read(p.path("golden/shot/0006.png")).unwrap(), golden);
}

#[test]
fn globs_name_the_scenes_as_for_check_and_fmt() {
    let p = Project::new();
    std::fs::write(p.path("take2.dope"), SCENE).unwrap();
    let o = p.run(&["verify", "*.dope", "--golden", "golden", "--update"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(p.path("golden/shot/0006.png").exists() && p.path("golden/take2/0006.png").exists());
    let o = p.run(&["verify", "*.dope", "--golden", "golden", "--junit", "junit.xml"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let junit = std::fs::read_to_string(p.path("junit.xml")).unwrap();
    assert!(junit.contains("tests=\"4\" failures=\"0\""), "{junit}");

    // A glob that matches nothing is said, and the other scenes are still verified and reported.
    std::fs::remove_file(p.path("junit.xml")).unwrap();
    let o = p.run(&[
        "verify",
        "none/*.dope",
        "*.dope",
        "--golden",
        "golden",
        "--junit",
        "junit.xml",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    insta::assert_snapshot!("glob_matching_nothing", String::from_utf8_lossy(&o.stderr));
    assert!(text(&o).contains("pass     take2 frame 6"), "{}", text(&o));
    let junit = std::fs::read_to_string(p.path("junit.xml")).unwrap();
    assert!(junit.contains("tests=\"4\" failures=\"0\""), "{junit}");
}

#[test]
fn quiet_prints_only_the_failures() {
    let p = Project::new();
    p.bless();
    let o = p.verify(&["-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(text(&o), "", "no result line and no summary, as the help says");
    p.write_scene(&SCENE.replace("#c84", "#0c4"));
    let o = p.verify(&["--quiet"]);
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(out.lines().count(), 2, "the two failing frames alone: {out}");
    assert!(out.lines().all(|l| l.starts_with("FAIL")), "{out}");
}

#[test]
fn a_closed_stdout_ends_the_lines_not_the_verification() {
    let p = Project::new();
    p.bless();
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(p.dir.path())
        .env_remove("INBETWEEN_BLESS")
        .args(["verify", "shot.dope", "--golden", "golden", "--junit", "junit.xml"])
        .stdout(writer)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "no panic: {}", text(&o));
    assert_eq!(text(&o), "");
    let junit = std::fs::read_to_string(p.path("junit.xml")).unwrap();
    assert!(junit.contains("tests=\"2\" failures=\"0\""), "{junit}");
}
