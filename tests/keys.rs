//! Frame keys end to end: a golden's key holds its pixels (else `OUTPUT_VERSION` must change), `eval
//! --key` is the key a render records, an incremental render draws exactly the frames whose evaluated
//! geometry changed (counted here from the eval JSON of every frame, not from keys), files changed by
//! someone else, manifests of another version, shards sharing a folder, SIGKILL mid-render, held frames
//! drawn once, `--force`, `watch`, and `verify` telling a scene change from a renderer change.

use inbetween::export::manifest::GoldenKeys;
use inbetween::export::{self, FrameKey, OUTPUT_VERSION, Output};
use inbetween::paint::{Pass, Raster};
use inbetween::{batch, frame};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::{Command, Output as Process, Stdio};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_inbetween"))
}

fn run(args: &[&str]) -> Process {
    bin().args(args).output().expect("run inbetween")
}

fn stderr(o: &Process) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn sheet_of(path: &Path) -> inbetween::model::Sheet {
    let checked = inbetween::check_file(&inbetween::FileLoader, path).expect("readable");
    checked
        .sheet
        .unwrap_or_else(|| panic!("{}: {:?}", path.display(), checked.diagnostics))
}

/// The frame files of a folder and their bytes (manifests and temporaries, hidden, apart).
fn frames(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if !name.starts_with('.') {
            out.insert(name, std::fs::read(e.path()).unwrap());
        }
    }
    out
}

/// Renders with the JSON log: the frames written (each file), and the summary line.
fn render_json(scene: &Path, pattern: &str, extra: &[&str]) -> (BTreeSet<u32>, serde_json::Value) {
    let o = bin()
        .args([
            "render",
            &scene.display().to_string(),
            "-o",
            pattern,
            "--log-format",
            "json",
        ])
        .args(extra)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let mut written = BTreeSet::new();
    let mut summary = serde_json::Value::Null;
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        match v["event"].as_str() {
            Some("frame") => {
                written.insert(v["frame"].as_u64().unwrap() as u32);
            }
            Some("done") => summary = v,
            _ => {}
        }
    }
    (written, summary)
}

/// The manifest of an unsharded render of `pattern` in `dir`.
fn manifest(dir: &Path) -> serde_json::Value {
    let name = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .find(|n| n.contains(".manifest.") && !n.contains("shard"))
        .expect("a manifest");
    serde_json::from_str(&std::fs::read_to_string(dir.join(name)).unwrap()).unwrap()
}

/// A golden blessed with a key shows exactly the pixels a frame of that key renders now: a change to
/// the renderer's bytes must come with a new `OUTPUT_VERSION`, which changes every key. Every scene's
/// goldens carry keys for every frame they verify, and (the scenes unchanged since) every key is the
/// frame's key now, so this compares every golden.
#[test]
fn a_golden_blessed_with_a_key_holds_the_pixels_that_key_renders_now() {
    let mut compared = 0;
    for entry in std::fs::read_dir(root().join("scenes")).unwrap().flatten() {
        let path = entry.path();
        if path.extension().is_none_or(|e| e != "dope") {
            continue;
        }
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let folder = root().join("golden").join(&name);
        let sheet = sheet_of(&path);
        let keys = GoldenKeys::read(&folder).unwrap_or_else(|| panic!("golden/{name}/keys.json: bless with --update"));
        assert_eq!(
            keys.output, OUTPUT_VERSION,
            "golden/{name}: blessed by another output version"
        );
        for &n in &sheet.film.verify {
            let recorded = keys
                .frames
                .get(&n)
                .unwrap_or_else(|| panic!("golden/{name}: no key for frame {n}"));
            let f = frame::frame(&sheet, n);
            let output = Output::Pixels {
                pass: Pass::Composite,
                raster: Raster::Vello,
            };
            let key = export::frame_key(&sheet, &f, output);
            assert_eq!(
                &key, recorded,
                "{name} frame {n}: the scene changed since its goldens were blessed (verify --update)"
            );
            let now = inbetween::verify::straight(&batch::frame_pixmap(&sheet, n, Raster::Vello));
            let golden = image::open(folder.join(format!("{n:04}.png"))).unwrap().to_rgba8();
            assert!(
                now == golden,
                "{name} frame {n}: the same key as its golden, other pixels: the renderer's bytes changed; \
                 raise export::OUTPUT_VERSION and re-bless"
            );
            compared += 1;
        }
    }
    assert!(compared >= 40, "every golden compared ({compared})");
}

#[test]
fn eval_key_is_the_key_a_render_records_and_the_json_carries() {
    let dir = tempfile::tempdir().unwrap();
    let scene = root().join("scenes/bouncing_ball.dope");
    let pattern = format!("{}/b_####.png", dir.path().display());
    let o = run(&[
        "render",
        &scene.display().to_string(),
        "-q",
        "-o",
        &pattern,
        "--frames",
        "8..12",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let recorded = manifest(dir.path());
    for n in 8..12u32 {
        let o = run(&["eval", &scene.display().to_string(), "--frame", &n.to_string(), "--key"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let key = String::from_utf8(o.stdout).unwrap().trim().to_string();
        assert_eq!(key.parse::<FrameKey>().map(|k| k.to_string()), Ok(key.clone()));
        assert_eq!(recorded["frames"][n.to_string()]["key"], key.as_str(), "frame {n}");
        let o = run(&["eval", &scene.display().to_string(), "--frame", &n.to_string()]);
        let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(json["key"], key.as_str());
    }
}

/// A 1,000-frame film: a dot moved by a key every 50 frames over a static ground. `shift` moves the
/// dot's drawing `m10` (keyed at frame 500); `noise` adds what must change nothing.
fn long_film(shift: f64, noise: bool) -> String {
    let mut text = String::from("film \"long\" {\n  size 48 x 32\n  rate 24\n  frames 1000\n  background #ffffff\n}\n");
    if noise {
        text.push_str("# a comment, and every name changed: what moved decides, not what was typed\n\n");
    }
    let name = |i: usize| if noise { format!("spot_{i}") } else { format!("m{i}") };
    for i in 0..20 {
        let x = 4.0 + (i % 10) as f64 * 4.0 + if i == 10 { shift } else { 0.0 };
        text.push_str(&format!(
            "drawing {} {{\n  stroke ({x}, 10) ({}, 20) width 2 color #203040\n}}\n",
            name(i),
            x + 2.0
        ));
    }
    text.push_str("drawing ground {\n  fill (0, 24) (48, 24) (48, 32) (0, 32) color #88aa66\n}\n");
    text.push_str("cel floor {\n  key 0 ground\n}\ncel dot level 1 {\n");
    for i in 0..20 {
        text.push_str(&format!("  key {} {}\n", i * 50, name(i)));
    }
    text.push_str("}\n");
    text
}

/// The frames whose `eval --json` (the evaluated geometry, uncut) differs between two scenes.
fn frames_whose_geometry_differs(a: &Path, b: &Path) -> BTreeSet<u32> {
    let (a, b) = (sheet_of(a), sheet_of(b));
    let options = frame::Options {
        cull: false,
        skeletons: true,
        only: None,
        occlusion: true,
    };
    (0..a.film.frames)
        .filter(|&n| {
            export::frame_json(&a, &frame::frame_with(&a, n, options))
                != export::frame_json(&b, &frame::frame_with(&b, n, options))
        })
        .collect()
}

#[test]
fn one_key_edited_in_a_long_film_redraws_exactly_the_frames_that_moved() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("long.dope");
    let edited = dir.path().join("edited.dope");
    std::fs::write(&scene, long_film(0.0, false)).unwrap();
    std::fs::write(&edited, long_film(3.0, false)).unwrap();
    let out = dir.path().join("out");
    let pattern = format!("{}/f_####.png", out.display());
    let (cold, summary) = render_json(&scene, &pattern, &[]);
    assert_eq!(cold.len(), 1000);
    assert_eq!(summary["skipped"], 0);
    // Nothing changed: nothing drawn.
    let (again, summary) = render_json(&scene, &pattern, &[]);
    assert!(again.is_empty(), "{again:?}");
    assert_eq!(
        (summary["skipped"].as_u64(), summary["drawn"].as_u64()),
        (Some(1000), Some(0))
    );
    // Comments, names: nothing drawn either.
    std::fs::write(&scene, long_film(0.0, true)).unwrap();
    let (renamed, _) = render_json(&scene, &pattern, &[]);
    assert!(renamed.is_empty(), "{renamed:?}");
    // One key moved: the frames whose geometry changed, counted from the eval JSON of every frame.
    let moved = frames_whose_geometry_differs(&scene, &edited);
    assert_eq!(moved, (451..550).collect(), "frames 451..549 in-between the moved key");
    let (redrawn, summary) = render_json(&edited, &pattern, &[]);
    assert_eq!(redrawn, moved);
    assert_eq!(summary["skipped"], 1000 - moved.len());
    // The folder is what a cold render of the edited scene makes, manifest and all.
    let cold_out = dir.path().join("cold");
    render_json(&edited, &format!("{}/f_####.png", cold_out.display()), &[]);
    assert!(
        frames(&out) == frames(&cold_out),
        "the incremental folder is the cold one"
    );
    assert_eq!(manifest(&out), manifest(&cold_out));
}

#[test]
fn a_frame_file_changed_by_someone_else_is_rendered_again_and_force_renders_all() {
    let dir = tempfile::tempdir().unwrap();
    let scene = root().join("scenes/bouncing_ball.dope");
    let pattern = format!("{}/b_####.png", dir.path().display());
    render_json(&scene, &pattern, &[]);
    let whole = frames(dir.path());
    let file = |n: u32| dir.path().join(format!("b_{n:04}.png"));
    let bytes = std::fs::read(file(3)).unwrap();
    std::fs::write(file(3), &bytes[..bytes.len() / 2]).unwrap(); // truncated
    let mut edited = bytes.clone();
    let last = edited.len() - 20;
    edited[last] ^= 0xff; // the same length, other bytes
    std::fs::write(file(7), edited).unwrap();
    std::fs::remove_file(file(40)).unwrap(); // gone
    let (written, _) = render_json(&scene, &pattern, &[]);
    assert_eq!(written, BTreeSet::from([3, 7, 40]));
    assert!(frames(dir.path()) == whole);
    let (written, summary) = render_json(&scene, &pattern, &["--force"]);
    assert_eq!(written.len(), 60);
    assert_eq!(summary["skipped"], 0);
}

#[test]
fn a_render_of_part_of_the_film_keeps_the_records_of_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let scene = root().join("scenes/bouncing_ball.dope");
    let pattern = format!("{}/b_####.png", dir.path().display());
    render_json(&scene, &pattern, &[]);
    let (written, _) = render_json(&scene, &pattern, &["--frames", "30,5", "--force"]);
    assert_eq!(written, BTreeSet::from([5, 30]));
    let (written, summary) = render_json(&scene, &pattern, &[]);
    assert!(written.is_empty(), "{written:?}");
    assert_eq!(summary["skipped"], 60);
}

#[test]
fn a_manifest_of_another_version_is_passed_over() {
    let dir = tempfile::tempdir().unwrap();
    let scene = root().join("scenes/two_cels.dope");
    let pattern = format!("{}/t_####.png", dir.path().display());
    let (cold, _) = render_json(&scene, &pattern, &[]);
    let name = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.to_string_lossy().contains(".manifest."))
        .unwrap();
    let text = std::fs::read_to_string(&name).unwrap();
    for (from, to) in [
        (
            format!("\"output\": {OUTPUT_VERSION}"),
            format!("\"output\": {}", OUTPUT_VERSION + 1),
        ),
        ("\"version\": 2".to_string(), "\"version\": 1".to_string()),
    ] {
        assert!(text.contains(&from), "{text}");
        std::fs::write(&name, text.replace(&from, &to)).unwrap();
        let (written, _) = render_json(&scene, &pattern, &[]);
        assert_eq!(written, cold, "every frame drawn again after {to}");
        std::fs::write(&name, &text).unwrap();
    }
}

#[test]
fn two_shards_share_a_folder_and_a_whole_render_after_them_draws_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = root().join("scenes/bouncing_ball.dope").display().to_string();
    let pattern = format!("{}/b_####.png", dir.path().display());
    let shards: Vec<_> = ["0/2", "1/2"]
        .iter()
        .map(|s| {
            bin()
                .args(["render", &scene, "-q", "-o", &pattern, "--shard", s])
                .spawn()
                .unwrap()
        })
        .collect();
    for mut s in shards {
        assert!(s.wait().unwrap().success());
    }
    let o = run(&["render", &scene, "-o", &pattern]);
    assert!(
        stderr(&o).contains("rendered 0 frames, unchanged 60,"),
        "{}",
        stderr(&o)
    );
    let cold = tempfile::tempdir().unwrap();
    run(&[
        "render",
        &scene,
        "-q",
        "-o",
        &format!("{}/b_####.png", cold.path().display()),
    ]);
    assert!(frames(dir.path()) == frames(cold.path()));
}

#[test]
fn sigkill_during_an_incremental_render_then_another_render_finishes_the_edited_film() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("scenes/reference.dope")).unwrap();
    let scene = dir.path().join("reference.dope");
    std::fs::write(&scene, &text).unwrap();
    let out = dir.path().join("out");
    let pattern = format!("{}/f_####.png", out.display());
    render_json(&scene, &pattern, &[]);
    // Every frame changes: the background.
    let edited = text.replacen("background ", "background #102030 # was: ", 1);
    assert_ne!(edited, text);
    std::fs::write(&scene, &edited).unwrap();
    let scene_arg = scene.display().to_string();
    // One thread: the film takes most of a second, so both kills land mid-render on any machine.
    for wait in [150, 200] {
        let mut child = bin()
            .args(["render", &scene_arg, "-q", "-o", &pattern, "-j", "1"])
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(wait));
        child.kill().unwrap();
        child.wait().unwrap();
    }
    let (_, summary) = render_json(&scene, &pattern, &[]);
    assert!(
        summary["frames"].as_u64().unwrap() > 0,
        "the kills left frames to draw: {summary}"
    );
    let cold = dir.path().join("cold");
    render_json(&scene, &format!("{}/f_####.png", cold.display()), &[]);
    assert!(
        frames(&out) == frames(&cold),
        "the film is the edited scene's, every frame whole"
    );
}

#[test]
fn a_film_on_twos_draws_each_drawing_once_and_writes_it_to_both_frames() {
    let dir = tempfile::tempdir().unwrap();
    let scene = root().join("scenes/on_twos.dope");
    let pattern = format!("{}/t_####.png", dir.path().display());
    let (written, summary) = render_json(&scene, &pattern, &[]);
    assert_eq!(written.len(), 83);
    assert_eq!(summary["drawn"], 42, "{summary}");
    let files = frames(dir.path());
    let file = |n: u32| &files[&format!("t_{n:04}.png")];
    for pair in [(0, 1), (2, 3), (12, 13), (14, 15), (42, 43)] {
        assert!(file(pair.0) == file(pair.1), "frames {pair:?} hold one drawing");
    }
    assert!(file(1) != file(2));
    // The same film on ones draws every frame.
    let ones = dir.path().join("on_ones.dope");
    let text = std::fs::read_to_string(&scene).unwrap();
    let on_ones: String = text
        .lines()
        .map(|l| match l.find("steps(") {
            Some(at) => format!("{}linear{}", &l[..at], &l[at + 8..]),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&ones, on_ones).unwrap();
    let (_, summary) = render_json(&ones, &format!("{}/o_####.png", dir.path().display()), &[]);
    assert_eq!(summary["drawn"], 83, "{summary}");
}

#[test]
fn watch_draws_again_only_the_frames_whose_key_changed() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("long.dope");
    std::fs::write(&scene, long_film(0.0, false)).unwrap();
    let mut child = bin()
        .current_dir(dir.path())
        .args(["watch", "long.dope", "-o", "out/f_####.png", "--exit-after", "2"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    let last = dir.path().join("out/f_0999.png");
    while !last.exists() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(300));
    std::fs::write(&scene, long_film(3.0, false)).unwrap();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(Instant::now() < deadline, "watch did not build again in time");
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut log = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut log).unwrap();
    assert!(status.success(), "{log}");
    assert!(log.contains("rendered 1000 frames in"), "{log}");
    assert!(log.contains("rendered 99 frames, unchanged 901, in"), "{log}");
}

/// A project with goldens blessed (keys and all) for `verify`.
fn blessed_project() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let text = "film \"shot\" {\n  size 64 x 48\n  frames 8\n  background #ffffff\n  verify 0 4\n}\n\
        drawing a {\n  stroke (8, 8) (40, 30) width 3 color #102030\n}\n\
        drawing b {\n  stroke (20, 8) (56, 40) width 3 color #102030\n}\n\
        cel c {\n  key 0 a\n  key 7 b\n}\n";
    std::fs::write(dir.path().join("shot.dope"), text).unwrap();
    let o = bin()
        .current_dir(dir.path())
        .args(["verify", "shot.dope", "--golden", "golden", "--update"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("golden/shot/keys.json").is_file());
    dir
}

fn verify_in(dir: &Path, extra: &[&str]) -> (Option<i32>, String) {
    let o = bin()
        .current_dir(dir)
        .args(["verify", "shot.dope", "--golden", "golden"])
        .args(extra)
        .output()
        .unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stdout).into_owned())
}

#[test]
fn verify_tells_a_scene_change_from_a_renderer_change() {
    let dir = blessed_project();
    let (code, out) = verify_in(dir.path(), &["--list-changed"]);
    assert_eq!((code, out.as_str()), (Some(0), ""), "nothing changed since the goldens");
    // A renderer change: frame 4's golden holds other pixels, its key is the same.
    let golden = dir.path().join("golden/shot");
    let frame_4 = std::fs::read(golden.join("0004.png")).unwrap();
    std::fs::copy(golden.join("0000.png"), golden.join("0004.png")).unwrap();
    let (code, out) = verify_in(dir.path(), &["--junit", "j.xml", "--report", "r.html"]);
    assert_eq!(code, Some(1));
    assert!(
        out.contains("FAIL     shot frame 4:") && out.contains("— renderer changed"),
        "{out}"
    );
    let junit = std::fs::read_to_string(dir.path().join("j.xml")).unwrap();
    assert!(junit.contains("<failure type=\"renderer-changed\""), "{junit}");
    let html = std::fs::read_to_string(dir.path().join("r.html")).unwrap();
    assert!(
        html.contains("renderer changed: the same inputs as the golden"),
        "{html}"
    );
    std::fs::write(golden.join("0004.png"), frame_4).unwrap();
    // A scene change: the key moves.
    let scene = dir.path().join("shot.dope");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&scene, text.replace("(56, 40)", "(60, 44)")).unwrap();
    let (code, out) = verify_in(dir.path(), &["--junit", "j.xml"]);
    assert_eq!(code, Some(1));
    assert!(
        out.contains("FAIL     shot frame 4:") && out.contains("— scene changed"),
        "{out}"
    );
    assert!(
        out.contains("pass     shot frame 0"),
        "frame 0 is key a, unmoved: {out}"
    );
    let junit = std::fs::read_to_string(dir.path().join("j.xml")).unwrap();
    assert!(junit.contains("<failure type=\"scene-changed\""), "{junit}");
    let (code, out) = verify_in(dir.path(), &["--list-changed"]);
    assert_eq!((code, out.trim()), (Some(0), "shot.dope 4"));
    // Re-blessed, the keys follow: nothing changed any more.
    verify_in(dir.path(), &["--update"]);
    assert_eq!(verify_in(dir.path(), &["--list-changed"]).1, "");
    // Goldens without keys are judged as before, without a cause; every frame is listed as changed.
    std::fs::remove_file(golden.join("keys.json")).unwrap();
    std::fs::write(&scene, text.replace("(56, 40)", "(10, 44)")).unwrap();
    let (code, out) = verify_in(dir.path(), &[]);
    assert_eq!(code, Some(1));
    assert!(
        out.contains("FAIL     shot frame 4:") && !out.contains("changed"),
        "{out}"
    );
    assert_eq!(verify_in(dir.path(), &["--list-changed"]).1.trim(), "shot.dope 0,4");
}
