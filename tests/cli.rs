//! The command line: exit codes, what is written, what is printed.

use std::path::Path;
use std::process::{Command, Output};

const GOOD: &str = r#"film "t" { size 64 x 48 frames 12 background #fff }
drawing a { stroke (4,4) (30,20) width 3 color #222 }
drawing b { stroke (10,30) (20,40) (60,10) width 2 color #c84 }
cel c { key 0 a ease-in-out  key 11 b }
"#;

const BAD: &str = r#"film "t" { size 64 x 48 frames 12 }
drawing a { stroke (4,4) (30,20) }
cel c { key 0 a  key 4 missing  key 2 a }
"#;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_inbetween"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run inbetween")
}

fn scene(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// The files of a folder, hidden ones (a render's manifest) apart.
fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .filter(|n| !n.starts_with('.'))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn check_accepts_a_good_scene() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "good.dope", GOOD);
    let o = run(&["check", &s]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("ok"));
}

#[test]
fn check_reports_every_error_with_its_location() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "bad.dope", BAD);
    let o = run(&["check", &s]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("bad.dope:3:24"), "unknown drawing located: {err}");
    assert!(err.contains("there is no drawing named `missing`"), "{err}");
    assert!(
        err.contains("not after the previous key"),
        "both errors in one run: {err}"
    );
    assert!(err.contains("2 errors"), "{err}");
}

#[test]
fn render_writes_each_frame_and_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "good.dope", GOOD);
    let out = dir.path().join("out");
    let o = run(&["render", &s, "-o", &format!("{}/f_####.png", out.display())]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let names = files(&out);
    assert_eq!(names.len(), 12);
    assert_eq!(names[0], "f_0000.png");
    assert_eq!(names[11], "f_0011.png");
    let err = stderr(&o);
    assert!(
        err.contains("rendered 12 frames in") && err.contains("frames/s"),
        "{err}"
    );
    let png = std::fs::read(out.join("f_0005.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn frame_ranges_render_part_of_the_film() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "good.dope", GOOD);
    for (range, expected) in [
        ("3..5", vec!["f_03.png", "f_04.png"]),
        ("7", vec!["f_07.png"]),
        ("9..", vec!["f_09.png", "f_10.png", "f_11.png"]),
        ("..=1", vec!["f_00.png", "f_01.png"]),
    ] {
        let out = dir
            .path()
            .join(format!("out{}", range.replace('.', "_").replace('=', "e")));
        let o = run(&[
            "render",
            &s,
            "-q",
            "--frames",
            range,
            "-o",
            &format!("{}/f_%02d.png", out.display()),
        ]);
        assert_eq!(o.status.code(), Some(0), "{range}: {}", stderr(&o));
        assert!(o.stderr.is_empty(), "--quiet prints nothing: {}", stderr(&o));
        assert_eq!(files(&out), expected, "{range}");
    }
}

#[test]
fn an_invalid_scene_writes_no_frames() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "bad.dope", BAD);
    let out = dir.path().join("out");
    let o = run(&["render", &s, "-o", &format!("{}/f_####.png", out.display())]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no frames written"));
    assert!(!out.exists(), "no output folder for an invalid scene");
}

#[test]
fn bad_usage_exits_2_with_a_reason() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "good.dope", GOOD);
    let out = |p: &str| format!("{}/{p}", dir.path().display());
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "render".into(),
                s.clone(),
                "-o".into(),
                out("f_####.png"),
                "--frames".into(),
                "5..40".into(),
            ],
            "reaches past the film",
        ),
        (
            vec![
                "render".into(),
                s.clone(),
                "-o".into(),
                out("f_####.png"),
                "--frames".into(),
                "5..5".into(),
            ],
            "is empty",
        ),
        (
            vec![
                "render".into(),
                s.clone(),
                "-o".into(),
                out("f_####.png"),
                "--frames".into(),
                "x".into(),
            ],
            "not a frame number",
        ),
        (
            vec!["render".into(), s.clone(), "-o".into(), out("still.png")],
            "placeholder",
        ),
        (
            vec!["render".into(), s.clone(), "-o".into(), out("f_####.tif")],
            "`.tif`",
        ),
        (
            vec![
                "render".into(),
                s.clone(),
                "-o".into(),
                out("f_####.png"),
                "-j".into(),
                "0".into(),
            ],
            "0",
        ),
        (
            vec!["render".into(), out("nope.dope"), "-o".into(), out("f_####.png")],
            "cannot read",
        ),
        (vec!["check".into(), out("nope.dope")], "cannot read"),
        (vec!["render".into(), s.clone()], "--output"),
    ];
    for (args, needle) in cases {
        let o = bin().args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
    assert!(
        files(dir.path()).iter().all(|f| f == "good.dope"),
        "usage errors write nothing"
    );
}

#[test]
fn one_frame_may_be_written_without_a_placeholder() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "good.dope", GOOD);
    let still = dir.path().join("still.png");
    let o = run(&["render", &s, "-q", "--frames", "4", "-o", &still.display().to_string()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(still.exists());
}

#[test]
fn unwritable_output_exits_3() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "good.dope", GOOD);
    // A file where the output folder should be.
    std::fs::write(dir.path().join("blocked"), b"").unwrap();
    let o = run(&[
        "render",
        &s,
        "-o",
        &format!("{}/blocked/f_####.png", dir.path().display()),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot write"), "{}", stderr(&o));
}

#[test]
fn help_is_complete_enough_to_use() {
    let o = run(&["--help"]);
    let text = String::from_utf8_lossy(&o.stdout);
    for word in ["render", "check", "Exit status"] {
        assert!(text.contains(word), "--help mentions {word}: {text}");
    }
    let o = run(&["render", "--help"]);
    let text = String::from_utf8_lossy(&o.stdout);
    for word in [
        "--output",
        "####",
        "--frames",
        "10..20",
        "--jobs",
        "--quiet",
        "--png-compression",
        "--perf",
    ] {
        assert!(text.contains(word), "render --help mentions {word}: {text}");
    }
}

#[test]
fn raster_vello_renders_close_to_tiny_skia_and_resume_tells_them_apart() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "s.dope", GOOD);
    let out = |name: &str| dir.path().join(name).join("f_####.png").display().to_string();
    let skia = run(&["render", &s, "-o", &out("skia"), "-q", "--raster", "tiny-skia"]);
    assert!(skia.status.success(), "{}", stderr(&skia));
    // vello is the default.
    let vello = run(&["render", &s, "-o", &out("vello"), "-q"]);
    assert!(vello.status.success(), "{}", stderr(&vello));
    let named = run(&["render", &s, "-o", &out("named"), "-q", "--raster", "vello"]);
    assert!(named.status.success(), "{}", stderr(&named));
    assert_eq!(
        std::fs::read(dir.path().join("named/f_0006.png")).unwrap(),
        std::fs::read(dir.path().join("vello/f_0006.png")).unwrap(),
        "the default is vello"
    );
    let read = |p: std::path::PathBuf| image::open(p).expect("a PNG").to_rgba8();
    let (a, b) = (
        read(dir.path().join("skia/f_0006.png")),
        read(dir.path().join("vello/f_0006.png")),
    );
    assert_eq!(a.dimensions(), b.dimensions());
    let max = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(p, q)| p.abs_diff(*q))
        .max()
        .unwrap();
    assert!(max > 0 && max <= 96, "vello differs from tiny-skia by {max} levels");
    // Resuming the tiny-skia render with vello renders every frame again: the manifest names the backend.
    let resumed = run(&[
        "render",
        &s,
        "-o",
        &out("skia"),
        "--resume",
        "--raster",
        "vello",
        "--log-format",
        "json",
    ]);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    assert_eq!(
        read(dir.path().join("skia/f_0006.png")),
        b,
        "frames were rendered anew with vello"
    );
    let bad = run(&["render", &s, "-o", &out("x"), "--raster", "cairo"]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn motion_export_writes_the_library_file_a_scene_reads() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("wave.motion");
    let source = "scenes/motions/wave_source.dope";
    let o = run(&[
        "motion",
        "export",
        source,
        "--control",
        "wave",
        "-o",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let written = std::fs::read_to_string(&out).unwrap();
    // The example's motion file is what the command writes today.
    assert_eq!(written, std::fs::read_to_string("scenes/motions/wave.motion").unwrap());
    assert!(written.contains("motion wave {") && written.contains("nodes 3 3 attach 1.1 3 attach 1.1"));
    // A scene beside it reads it and applies it to a skeleton of other proportions.
    let s = scene(
        dir.path(),
        "use.dope",
        "film \"t\" { size 100 x 100  frames 30 }\nmotion wave from \"wave.motion\"\n\
         skeleton s { core (50,90) (50,70) (50,60) plus (55,90) (55,70) (55,60) minus (45,90) (45,70) (45,60)\n\
         core attach 1.1 (50,70) (60,70) (60,60) plus (50,72) (62,72) (62,60) minus (50,68) (58,68) (58,60)\n\
         core attach 1.1 (50,70) (40,70) (40,80) plus (50,68) (38,68) (38,80) minus (50,72) (42,72) (42,80) }\n\
         control c from motion wave on s at 2\n\
         drawing d { stroke (50,88) (50,62) }\ncel k skeleton s control c { key 0 d }\n",
    );
    let o = run(&["check", &s]);
    assert!(o.status.success(), "{}", stderr(&o));
    // An unknown control sequence or rest skeleton is bad usage.
    let o = run(&["motion", "export", source, "--control", "nope", "-o", "-"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`nope`") && stderr(&o).contains("wave"),
        "{}",
        stderr(&o)
    );
    let o = run(&[
        "motion",
        "export",
        source,
        "--control",
        "wave",
        "--rest",
        "figure_left",
        "-o",
        "-",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("measured from `figure_left`"));
}

/// Workers are fitted to the memory available (here told by `INBETWEEN_MEMORY`): fewer threads, said in
/// one line, when every worker's frame would not fit, and an error naming the estimate, with no frame
/// written, when not even one does. The files are the same for any number of threads.
#[test]
fn render_fits_its_workers_to_the_memory_available() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "s.dope", GOOD);
    let out = |name: &str| dir.path().join(name).join("f_####.png").display().to_string();
    let render = |name: &str, memory: &str| {
        Command::new(env!("CARGO_BIN_EXE_inbetween"))
            .args(["render", &s, "-o", &out(name), "-j", "2"])
            .env("INBETWEEN_MEMORY", memory)
            .output()
            .unwrap()
    };
    let roomy = render("roomy", "8G");
    assert!(
        roomy.status.success() && !stderr(&roomy).contains("threads so that"),
        "{}",
        stderr(&roomy)
    );
    let tight = render("tight", "30K");
    assert!(tight.status.success(), "{}", stderr(&tight));
    assert!(
        stderr(&tight).contains("rendering with 1 of 2 threads"),
        "{}",
        stderr(&tight)
    );
    let none = render("none", "10K");
    assert_eq!(none.status.code(), Some(3));
    assert!(stderr(&none).contains("a frame needs about"), "{}", stderr(&none));
    assert!(!dir.path().join("none").exists(), "no frame and no folder written");
    for f in std::fs::read_dir(dir.path().join("roomy")).unwrap() {
        let f = f.unwrap();
        let name = f.file_name();
        if !name.to_string_lossy().starts_with('.') {
            assert_eq!(
                std::fs::read(f.path()).unwrap(),
                std::fs::read(dir.path().join("tight").join(&name)).unwrap()
            );
        }
    }
}

#[test]
fn fmt_says_a_glob_that_matches_nothing_and_formats_the_other_files() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "messy.dope", &GOOD.replace("  key 11", "\n     key 11"));
    let none = dir.path().join("nomatch/*.dope");
    let o = run(&["fmt", none.to_str().unwrap(), &s]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let folder = dir.path().display().to_string();
    insta::assert_snapshot!("fmt_glob_matching_nothing", stderr(&o).replace(&folder, "[DIR]"));
    let formatted = std::fs::read_to_string(&s).unwrap();
    assert!(
        !formatted.contains("\n     key 11"),
        "the other file is formatted: {formatted}"
    );
}

#[test]
fn a_closed_stdout_ends_a_command_quietly_without_a_panic() {
    // Each runs with its standard output a pipe whose reader is gone (as `| head` leaves it).
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "good.dope", GOOD);
    let messy = scene(dir.path(), "messy.dope", &GOOD.replace("  key 11", "\n     key 11"));
    for args in [
        &["check", &s, &s][..],
        &["check", "--message-format", "json", &s],
        &["fmt", "--check", &messy],
        &["fmt", "-"],
        &["eval", &s, "--frame", "3"],
        &["completions", "bash"],
        &["man", "render"],
        &[
            "motion",
            "export",
            "scenes/motions/wave_source.dope",
            "--control",
            "wave",
            "-o",
            "-",
        ],
    ] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let mut child = bin()
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdin(std::process::Stdio::piped())
            .stdout(writer)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        if let Some(mut stdin) = child.stdin.take() {
            use std::io::Write;
            let _ = stdin.write_all(GOOD.as_bytes());
        }
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(141), "{args:?}: {}", stderr(&o));
        assert_eq!(stderr(&o), "", "{args:?}");
    }
}

#[test]
fn a_full_stdout_is_said_and_exits_3() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "good.dope", GOOD);
    let full = std::fs::File::create("/dev/full").unwrap();
    let o = bin().args(["check", &s]).stdout(full).output().unwrap();
    assert_eq!(o.status.code(), Some(3));
    insta::assert_snapshot!("check_to_a_full_device", stderr(&o));
}

#[test]
fn fmt_and_motion_export_say_what_they_did_in_the_singular_for_one() {
    let dir = tempfile::tempdir().unwrap();
    let good = scene(dir.path(), "good.dope", GOOD);
    let messy = scene(dir.path(), "messy.dope", &GOOD.replace("  key 11", "\n     key 11"));
    let folder = dir.path().display().to_string();
    let said = |o: &Output| stderr(o).replace(&folder, "[DIR]");
    assert_eq!(run(&["fmt", &good]).status.code(), Some(0), "GOOD laid out canonically");
    let o = run(&["fmt", "--check", &good, &messy]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), messy, "the list, as before");
    insta::assert_snapshot!("fmt_check_summary", said(&o));
    let o = run(&["fmt", &good, &messy]);
    assert_eq!(o.status.code(), Some(0));
    insta::assert_snapshot!("fmt_summary", said(&o));
    let o = run(&["fmt", &good, &messy]);
    insta::assert_snapshot!("fmt_summary_nothing_to_do", said(&o));

    let out = dir.path().join("wave.motion");
    let o = run(&[
        "motion",
        "export",
        "scenes/motions/wave_source.dope",
        "--control",
        "wave",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    insta::assert_snapshot!("motion_export_summary", said(&o));

    // One frame, one thread.
    let one = scene(
        dir.path(),
        "one.dope",
        &GOOD.replace("frames 12", "frames 1").replace("  key 11 b", ""),
    );
    let o = run(&["check", &one]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let ok = String::from_utf8_lossy(&o.stdout).replace(&folder, "[DIR]");
    insta::assert_snapshot!("check_one_frame", ok);
    let o = run(&["render", &one, "-o", &format!("{folder}/f.png"), "-j", "1"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("rendered 1 frame in ") && stderr(&o).contains("/s, 1 thread) to "),
        "{}",
        stderr(&o)
    );
}

#[test]
fn quiet_leaves_nothing_but_errors_on_every_command_that_says_what_it_did() {
    let dir = tempfile::tempdir().unwrap();
    let warned = format!("{GOOD}drawing spare {{ stroke (0,0) (9,9) }}\n");
    let s = scene(dir.path(), "warned.dope", &warned.replace("  key 11", "\n     key 11"));
    let out = |name: &str| dir.path().join(name).display().to_string();
    let wave = "scenes/motions/wave_source.dope";
    for args in [
        vec!["check", "-q", &s],
        vec!["fmt", "-q", &s],
        vec!["onion", "-q", &s, "-o", &out("onion.png")],
        vec!["sheet", "-q", &s, "-o", &out("sheet.png")],
        vec!["render", "-q", &s, "-o", &out("f_####.png")],
        vec![
            "motion",
            "export",
            "-q",
            wave,
            "--control",
            "wave",
            "-o",
            &out("w.motion"),
        ],
        vec!["new", "-q", &out("shot")],
        vec![
            "watch",
            "-q",
            &s,
            "-o",
            &out("w_####.png"),
            "--frames",
            "0",
            "--exit-after",
            "1",
        ],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert_eq!((stderr(&o), o.stdout.len()), (String::new(), 0), "{args:?}");
    }
    assert!(dir.path().join("onion.png").exists() && dir.path().join("shot.dope").exists());
    // An error is still said.
    let o = run(&["check", "-q", &scene(dir.path(), "bad.dope", BAD)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("error"), "{}", stderr(&o));
}

#[test]
fn a_closed_stderr_loses_the_messages_not_the_exit_status() {
    let dir = tempfile::tempdir().unwrap();
    let good = scene(dir.path(), "good.dope", GOOD);
    let bad = scene(dir.path(), "bad.dope", BAD);
    let pattern = dir.path().join("f_####.png").display().to_string();
    for (args, code) in [
        (vec!["render", good.as_str(), "-o", &pattern], 0),
        (vec!["check", &bad], 1),
        (vec!["check", "nomatch/*.dope"], 2),
    ] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let o = bin().args(&args).stderr(writer).output().unwrap();
        assert_eq!(o.status.code(), Some(code), "no panic: {args:?}");
    }
    assert_eq!(files(dir.path()).iter().filter(|f| f.starts_with("f_")).count(), 12);
}

/// A scene named through `..` (a Makefile in a subfolder: `cd shots/sub && inbetween check
/// ../scene.dope`) reads its `include`s and SVG drawings as it does when named from its own folder, as an
/// absolute path or as `sub/../scene.dope`; a path that climbs out of its folder is still refused.
#[test]
fn a_scene_named_through_dotdot_reads_the_files_of_its_own_folder() {
    let dir = tempfile::tempdir().unwrap();
    let shots = dir.path().join("shots");
    let sub = shots.join("sub");
    std::fs::create_dir_all(shots.join("art")).unwrap();
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::write(
        shots.join("art/bird.svg"),
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="48">
  <g id="wing"><path id="edge" d="M 4 4 L 30 20 L 4 30" fill="none" stroke="#222" stroke-linejoin="round" stroke-linecap="round"/></g>
</svg>
"##,
    )
    .unwrap();
    std::fs::write(
        shots.join("art/part.dope"),
        "drawing stick {\n  stroke (0, 0) (9, 9)\n}\n",
    )
    .unwrap();
    let text = "film \"t\" {\n  size 64 x 48\n  frames 2\n}\ninclude \"art/part.dope\"\ndrawing bird from \"art/bird.svg#wing\"\ncel c {\n  key 0 bird\n}\ncel d {\n  key 0 stick\n}\n";
    std::fs::write(shots.join("scene.dope"), text).unwrap();
    let absolute = shots.join("scene.dope").display().to_string();
    for (cwd, named) in [
        (&sub, "../scene.dope"),
        (&sub, "../sub/../scene.dope"),
        (&sub, absolute.as_str()),
        (&shots, "sub/../scene.dope"),
        (&shots, "scene.dope"),
    ] {
        let o = bin().args(["check", named]).current_dir(cwd).output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{named} from {}: {}",
            cwd.display(),
            stderr(&o)
        );
    }
    let o = bin()
        .args(["render", "../scene.dope", "-q", "-o", "out/f_#.png"])
        .current_dir(&sub)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(files(&sub.join("out")), ["f_0.png", "f_1.png"]);
    // Out of the folder is out, however the scene is named.
    std::fs::write(
        dir.path().join("secret.dope"),
        "drawing secret {\n  stroke (0, 0) (1, 1)\n}\n",
    )
    .unwrap();
    std::fs::write(
        shots.join("leaky.dope"),
        "film \"t\" {\n  size 64 x 48\n}\ninclude \"../secret.dope\"\n",
    )
    .unwrap();
    let o = bin()
        .args(["check", "../leaky.dope"])
        .current_dir(&sub)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    insta::assert_snapshot!(stderr(&o));
}
