//! The paper's INBETWEEN and ANIMATE displays as files: onion sheets and a contact sheet against
//! goldens in `golden/sheets/`, animated previews decoded back, and watch mode re-rendering on a change.

use image::AnimationDecoder;
use inbetween::verify::{self, Tolerance};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn inbetween(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

fn scene(name: &str) -> String {
    root().join("scenes").join(name).display().to_string()
}

/// Compares a written sheet with `golden/sheets/NAME.png` (or blesses it with INBETWEEN_BLESS=1).
fn check_golden(written: &Path, name: &str) {
    let golden = root().join("golden/sheets").join(format!("{name}.png"));
    let actual = image::open(written).unwrap().to_rgba8();
    if std::env::var_os("INBETWEEN_BLESS").is_some_and(|v| v != "0") {
        std::fs::create_dir_all(golden.parent().unwrap()).unwrap();
        std::fs::copy(written, &golden).unwrap();
        return;
    }
    let expected = image::open(&golden)
        .unwrap_or_else(|e| panic!("missing golden {}: {e}", golden.display()))
        .to_rgba8();
    let verdict = verify::judge(&expected, &actual, &Tolerance::default());
    if !verdict.passed() {
        let diff = root().join("target/golden-diff/sheets").join(format!("{name}.png"));
        std::fs::create_dir_all(diff.parent().unwrap()).unwrap();
        verify::diff_image(&expected, &actual, 1).save(&diff).unwrap();
        panic!("{name}: {verdict:?}; see {}", diff.display());
    }
}

#[test]
fn onion_sheets_show_linear_and_smooth_motion() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["limb_linear", "limb_smooth"] {
        let out = format!("{name}.png");
        let o = inbetween(
            dir.path(),
            &[
                "onion",
                &scene(&format!("{name}.dope")),
                "--frames",
                "0..33",
                "--skeletons-only",
                "--trails",
                "-o",
                &out,
            ],
        );
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        check_golden(&dir.path().join(&out), &format!("onion_{name}"));
    }
    let a = image::open(dir.path().join("limb_linear.png")).unwrap().to_rgba8();
    let b = image::open(dir.path().join("limb_smooth.png")).unwrap().to_rgba8();
    assert_ne!(a, b, "linear and Akima motion differ on the onion sheet");
    // The drawings themselves, every other frame, shifted to untangle the motion.
    let o = inbetween(
        dir.path(),
        &[
            "onion",
            &scene("bouncing_ball.dope"),
            "--every",
            "2",
            "--offset",
            "3,0",
            "-o",
            "ball.png",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    check_golden(&dir.path().join("ball.png"), "onion_bouncing_ball");
}

#[test]
fn every_sheet_golden_is_used() {
    let used = [
        "onion_limb_linear.png",
        "onion_limb_smooth.png",
        "onion_bouncing_ball.png",
        "contact_bouncing_ball.png",
    ];
    for entry in std::fs::read_dir(root().join("golden/sheets")).expect("golden/sheets exists") {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(
            used.contains(&name.as_str()),
            "golden/sheets/{name} is checked by no test"
        );
    }
}

#[test]
fn a_contact_sheet_lays_out_numbered_thumbnails() {
    let dir = tempfile::tempdir().unwrap();
    let o = inbetween(
        dir.path(),
        &[
            "sheet",
            &scene("bouncing_ball.dope"),
            "--frames",
            "0..60",
            "--every",
            "4",
            "--columns",
            "5",
            "-o",
            "contact.png",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    check_golden(&dir.path().join("contact.png"), "contact_bouncing_ball");
}

#[test]
fn a_gif_preview_loops_at_the_frame_rate() {
    let dir = tempfile::tempdir().unwrap();
    let o = inbetween(
        dir.path(),
        &[
            "preview",
            &scene("bouncing_ball.dope"),
            "-q",
            "--scale",
            "0.5",
            "-o",
            "ball.gif",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let file = std::io::BufReader::new(std::fs::File::open(dir.path().join("ball.gif")).unwrap());
    let decoder = image::codecs::gif::GifDecoder::new(file).unwrap();
    let frames = decoder.into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 60, "every frame of the film");
    assert_eq!(frames[0].buffer().dimensions(), (160, 120), "--scale 0.5");
    let total: f64 = frames
        .iter()
        .map(|f| {
            let (n, d) = f.delay().numer_denom_ms();
            f64::from(n) / f64::from(d)
        })
        .sum();
    assert!(
        (total - 2500.0).abs() <= 10.0,
        "60 frames at 24 fps last 2.5 s, not {total} ms"
    );
}

#[test]
fn an_apng_preview_is_animated() {
    let dir = tempfile::tempdir().unwrap();
    let o = inbetween(
        dir.path(),
        &[
            "preview",
            &scene("two_cels.dope"),
            "-q",
            "--frames",
            "0..10",
            "-o",
            "cards.apng",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(dir.path().join("cards.apng")).unwrap(),
    ));
    let reader = decoder.read_info().unwrap();
    let control = reader.info().animation_control.expect("an animated PNG");
    assert_eq!((control.num_frames, control.num_plays), (10, 0));
}

#[test]
fn unavailable_preview_formats_say_why() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(dir.path())
        .env("INBETWEEN_FFMPEG", "/nonexistent/ffmpeg")
        .args(["preview", &scene("two_cels.dope"), "-o", "cards.mp4"])
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(0));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("ffmpeg"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "a failed preview leaves nothing behind: {left:?}");
    let o = inbetween(dir.path(), &["preview", &scene("two_cels.dope"), "-o", "cards.webp"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("webp"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn watch_renders_again_after_the_scene_changes() {
    let dir = tempfile::tempdir().unwrap();
    let text = r#"film "w" { size 32 x 24 frames 2 background #ffffff }
drawing d { fill (4,4) (28,4) (28,20) color #ff0000 }
cel c { key 0 d }
"#;
    let scene_path = dir.path().join("w.dope");
    std::fs::write(&scene_path, text).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(dir.path())
        .args(["watch", "w.dope", "-o", "out/f_#.png", "--exit-after", "3"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let frame = dir.path().join("out/f_0.png");
    let deadline = Instant::now() + Duration::from_secs(20);
    while !frame.exists() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    let first = std::fs::read(&frame).expect("the first render");
    // A broken edit is reported, not fatal; then a good one renders.
    std::fs::write(&scene_path, text.replace("#ff0000", "#12345")).unwrap();
    std::thread::sleep(Duration::from_millis(700));
    std::fs::write(&scene_path, text.replace("#ff0000", "#0000ff")).unwrap();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            child.kill().unwrap();
            panic!("watch did not re-render in time");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut log = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut log).unwrap();
    assert!(status.success(), "the third build, of the good edit, succeeds: {log}");
    assert!(log.contains("is not a colour"), "the broken edit's diagnostic: {log}");
    assert_ne!(std::fs::read(&frame).unwrap(), first, "the frame was rendered again");
}

#[test]
fn watch_stops_on_a_missing_scene_and_exits_with_the_last_builds_status() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(dir.path())
        .args(["watch", "missing.dope", "-o", "out/f_#.png", "--exit-after", "1"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "like every other command");
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read `missing.dope`"));
    std::fs::write(
        dir.path().join("bad.dope"),
        "film \"b\" { size 8 x 8 }\ncel c { key 0 nothing }\n",
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(dir.path())
        .args(["watch", "bad.dope", "-o", "out/f_#.png", "--exit-after", "1"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "a failed build is not a success");
}

/// The INBETWEEN display leaves the film's camera out unless asked: on camera_move.dope (a still
/// landscape under a moving camera) the sheet is byte-identical to that of the same scene with its
/// camera block removed; with `--camera` it differs. Both end with a summary line.
#[test]
fn onion_leaves_the_film_camera_out_unless_asked() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scene("camera_move.dope")).unwrap();
    let start = text.find("\ncamera {").expect("camera_move has a film camera");
    let end = start + text[start..].find("\n}").expect("the block ends") + 2;
    let still = dir.path().join("still.dope");
    std::fs::write(&still, format!("{}{}", &text[..start], &text[end..])).unwrap();
    let out = |name: &str| dir.path().join(name).display().to_string();
    let run = |scene: &str, name: &str, extra: &[&str]| {
        let mut args = vec!["onion", scene, "-o"];
        let path = out(name);
        args.push(&path);
        args.extend(extra);
        let o = inbetween(dir.path(), &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stderr).contains("wrote an onion sheet of"));
        std::fs::read(dir.path().join(name)).unwrap()
    };
    let scene_path = scene("camera_move.dope");
    let default = run(&scene_path, "default.png", &[]);
    let without = run(&still.display().to_string(), "without.png", &[]);
    let with_camera = run(&scene_path, "camera.png", &["--camera"]);
    assert!(default == without, "the default onion sheet ignores the film camera");
    assert!(default != with_camera, "--camera applies it");
}

/// With `--offset`, the canvas grows by the whole run of offsets, on the side they point to, so no
/// shifted frame falls off the sheet.
#[test]
fn onion_offset_grows_the_canvas() {
    let dir = tempfile::tempdir().unwrap();
    let size = |offset: &str| {
        let o = inbetween(
            dir.path(),
            &[
                "onion",
                &scene("bouncing_ball.dope"),
                "--frames",
                "0..11",
                "--offset",
                offset,
                "-o",
                "o.png",
            ],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        image::open(dir.path().join("o.png")).unwrap().to_rgba8().dimensions()
    };
    // 11 frames, 10 steps: 320 x 240 grows by 10 steps of the offset.
    assert_eq!(size("0,0"), (320, 240));
    assert_eq!(size("3,0"), (350, 240));
    assert_eq!(size("-2.5,4"), (345, 280));
}
