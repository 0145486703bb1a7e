//! Rendering on a farm, from the command line: shards, resume after a kill, clean interruption, frames
//! whole or absent (racing renders, a full disk), output paths respected, JSON logs, frame lists.

use std::collections::BTreeMap;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn reference() -> String {
    root().join("scenes/reference.dope").display().to_string()
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_inbetween"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run inbetween")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn spawn(args: &[&str]) -> Child {
    bin()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start inbetween")
}

/// The frame files of a folder and their bytes (hidden files — manifests, temporaries — apart).
fn frames(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .map(|e| e.unwrap())
                .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
                .map(|e| {
                    (
                        e.file_name().to_string_lossy().into_owned(),
                        std::fs::read(e.path()).unwrap(),
                    )
                })
                .collect()
        })
        .unwrap_or_default()
}

/// Temporary files left in a folder.
fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".part"))
                .collect()
        })
        .unwrap_or_default()
}

/// The whole reference film rendered in one go, once per test binary run.
fn whole_film() -> &'static BTreeMap<String, Vec<u8>> {
    static FILM: std::sync::OnceLock<BTreeMap<String, Vec<u8>>> = std::sync::OnceLock::new();
    FILM.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let o = run(&[
            "render",
            &reference(),
            "-q",
            "-o",
            &format!("{}/f_####.png", dir.path().display()),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        frames(dir.path())
    })
}

#[test]
fn shards_make_up_the_film_each_frame_once() {
    let dir = tempfile::tempdir().unwrap();
    let pattern = format!("{}/f_####.png", dir.path().display());
    let mut sizes = Vec::new();
    for i in 0..3 {
        let before = frames(dir.path()).len();
        let o = run(&[
            "render",
            &reference(),
            "-q",
            "-o",
            &pattern,
            "--shard",
            &format!("{i}/3"),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        sizes.push(frames(dir.path()).len() - before);
    }
    assert_eq!(sizes, [80, 80, 80], "contiguous near-equal blocks, no frame twice");
    assert_eq!(
        &frames(dir.path()),
        whole_film(),
        "the union is the film, byte for byte"
    );
}

#[test]
fn shard_auto_reads_slurm_and_kubernetes() {
    let dir = tempfile::tempdir().unwrap();
    let pattern = format!("{}/f_####.png", dir.path().display());
    let args = [
        "render",
        &reference(),
        "-q",
        "-o",
        &pattern,
        "--frames",
        "0..10",
        "--shard",
    ];
    // Slurm: `--array=4-6` → task 5 of 3 is shard 1.
    let o = bin()
        .args(args)
        .arg("auto")
        .env("SLURM_ARRAY_TASK_ID", "5")
        .env("SLURM_ARRAY_TASK_MIN", "4")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let names: Vec<String> = frames(dir.path()).into_keys().collect();
    assert_eq!(names, ["f_0003.png", "f_0004.png", "f_0005.png"]);
    // Kubernetes: the index from the Job, the count on the command line.
    let o = bin()
        .args(args)
        .arg("auto/5")
        .env("JOB_COMPLETION_INDEX", "4")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(frames(dir.path()).contains_key("f_0009.png"));
    let o = bin()
        .args(args)
        .arg("auto")
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("found no scheduler"), "{}", stderr(&o));
    let o = run(&["render", &reference(), "-o", &pattern, "--shard", "4/4"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
}

#[test]
fn a_render_killed_again_and_again_resumes_to_the_same_film() {
    let dir = tempfile::tempdir().unwrap();
    let pattern = format!("{}/f_####.png", dir.path().display());
    for wait in [150, 300, 200] {
        let mut child = spawn(&["render", &reference(), "-q", "-o", &pattern, "--resume"]);
        std::thread::sleep(Duration::from_millis(wait));
        child.kill().unwrap(); // SIGKILL: no chance to clean up
        child.wait().unwrap();
    }
    let written = frames(dir.path());
    assert!(
        written.len() < 240,
        "the kills landed mid-render ({} frames)",
        written.len()
    );
    // A frame torn by hand is found by its hash, not assumed whole.
    if let Some(name) = written.keys().next() {
        std::fs::write(dir.path().join(name), b"torn").unwrap();
    }
    let o = run(&["render", &reference(), "-q", "-o", &pattern]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(&frames(dir.path()), whole_film());
    // `--resume`, which finished an interrupted render before every render was incremental, still does.
    let o = run(&["render", &reference(), "-o", &pattern, "--resume"]);
    assert!(
        stderr(&o).contains("rendered 0 frames, unchanged 240,"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn sigint_and_sigterm_stop_cleanly_and_say_how_to_resume() {
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let dir = tempfile::tempdir().unwrap();
        let pattern = format!("{}/f_####.png", dir.path().display());
        let child = spawn(&["render", &reference(), "-o", &pattern, "-j", "2"]);
        // Once frames are landing (the handlers are in place by then), mid-film.
        for _ in 0..1000 {
            if !frames(dir.path()).is_empty() {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let kill = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(code), "SIG{signal}: {}", stderr(&o));
        let text = stderr(&o);
        assert!(text.contains(&format!("interrupted by SIG{signal}")), "{text}");
        let command = text.lines().last().unwrap().trim();
        assert!(
            command.contains(" render ") && command.ends_with(" -j 2") && !command.contains("--force"),
            "the command that finishes the film: {text}"
        );
        assert!(temporaries(dir.path()).is_empty(), "{:?}", temporaries(dir.path()));
        let o = run(&["render", &reference(), "-q", "-o", &pattern]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_eq!(&frames(dir.path()), whole_film());
    }
}

#[test]
fn racing_renders_to_one_pattern_leave_every_frame_whole() {
    let dir = tempfile::tempdir().unwrap();
    let pattern = format!("{}/f_####.png", dir.path().display());
    for _ in 0..3 {
        let args = ["render", &reference(), "-q", "-o", &pattern, "--frames", "0..40"];
        let (a, b) = (spawn(&args), spawn(&args));
        for child in [a, b] {
            let o = child.wait_with_output().unwrap();
            assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        }
        let written = frames(dir.path());
        assert_eq!(written.len(), 40);
        for (name, bytes) in &written {
            assert_eq!(Some(bytes), whole_film().get(name), "{name} is whole");
        }
        assert!(temporaries(dir.path()).is_empty());
    }
}

#[test]
fn a_full_disk_stops_naming_the_frame_and_resume_finishes_the_film() {
    let dir = tempfile::tempdir().unwrap();
    let mount = |args: &[&str]| Command::new("mount").args(args).status().map(|s| s.success());
    let at = dir.path().display().to_string();
    assert_eq!(
        mount(&["-t", "tmpfs", "-o", "size=2m", "tmpfs", &at]).ok(),
        Some(true),
        "this test mounts a small tmpfs (run as root)"
    );
    let pattern = format!("{at}/f_####.png");
    let o = run(&["render", &reference(), "-q", "-o", &pattern]);
    let text = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{text}");
    assert!(
        text.contains("f_0") && text.contains("No space left on device"),
        "{text}"
    );
    assert!(temporaries(dir.path()).is_empty(), "{:?}", temporaries(dir.path()));
    let written = frames(dir.path());
    assert!(!written.is_empty() && written.len() < 240);
    for (name, bytes) in &written {
        assert_eq!(
            Some(bytes),
            whole_film().get(name),
            "{name} written before the disk filled is intact"
        );
    }
    assert_eq!(mount(&["-o", "remount,size=200m", &at]).ok(), Some(true));
    let o = run(&["render", &reference(), "-q", "-o", &pattern, "--resume"]);
    let finished = frames(dir.path());
    let _ = Command::new("umount").arg(&at).status();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(&finished, whole_film());
}

#[test]
fn output_paths_are_respected() {
    let dir = tempfile::tempdir().unwrap();
    let scene = reference();
    // A symbolic link is written through: the link stays, its target is replaced.
    let target = dir.path().join("real.svg");
    std::fs::write(&target, "old").unwrap();
    let link = dir.path().join("link.svg");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let o = run(&["eval", &scene, "--frame", "3", "--svg", &link.display().to_string()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert!(std::fs::read_to_string(&target).unwrap().starts_with("<svg"));
    // A device is written directly (this one is always full); a folder is refused, and left as it is.
    for (path, says) in [
        ("/dev/full", "No space left on device"),
        (&dir.path().display().to_string(), "it is a folder"),
    ] {
        let o = run(&["eval", &scene, "--frame", "3", "--svg", path]);
        assert_eq!(o.status.code(), Some(3), "{path}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{}", stderr(&o));
    }
    assert!(Path::new("/dev/full").metadata().unwrap().file_type().is_char_device());
    // `-` is standard output.
    let o = run(&["eval", &scene, "--frame", "3", "--svg", "-"]);
    assert!(o.stdout.starts_with(b"<svg"));
    let o = run(&["sheet", &scene, "--frames", "0..4", "-o", "-"]);
    assert!(o.stdout.starts_with(b"\x89PNG"), "{}", stderr(&o));
    let o = run(&["render", &scene, "--frames", "7", "-o", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(Some(&o.stdout), whole_film().get("f_0007.png"));
    let o = run(&["render", &scene, "--frames", "7..9", "-o", "-"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(frames(dir.path()).len(), 2, "nothing else was written");
}

#[test]
fn json_logs_a_line_per_frame_and_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    let pattern = format!("{}/f_####.png", dir.path().display());
    let o = run(&[
        "render",
        &reference(),
        "-o",
        &pattern,
        "--frames",
        "0,10..13",
        "--log-format",
        "json",
        "--shard",
        "0/1",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let lines: Vec<serde_json::Value> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect();
    assert_eq!(lines.len(), 5);
    let mut logged: Vec<u64> = lines[..4].iter().map(|l| l["frame"].as_u64().unwrap()).collect();
    logged.sort_unstable();
    assert_eq!(logged, [0, 10, 11, 12]);
    for l in &lines[..4] {
        assert_eq!(l["event"], "frame");
        assert!(l["bytes"].as_u64().unwrap() > 0 && l["milliseconds"].as_f64().is_some());
        assert_eq!(l["shard"], "0/1");
        assert!(Path::new(l["path"].as_str().unwrap()).exists());
    }
    assert_eq!(lines[4]["event"], "done");
    assert_eq!(lines[4]["frames"], 4);
}

#[test]
fn frame_lists_and_their_messages_match_verify() {
    let dir = tempfile::tempdir().unwrap();
    let pattern = format!("{}/f_####.png", dir.path().display());
    let o = run(&["render", &reference(), "-q", "-o", &pattern, "--frames", "239"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run(&["render", &reference(), "-o", &pattern, "--frames", "240"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("frame 240 is past the film's last frame, 239"),
        "{}",
        stderr(&o)
    );
    let o = run(&["render", &reference(), "-o", &pattern, "--frames", "3,0..2,1"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let names: Vec<String> = frames(dir.path()).into_keys().collect();
    assert_eq!(names, ["f_0000.png", "f_0001.png", "f_0003.png", "f_0239.png"]);
}

#[test]
fn frames_of_an_older_longer_render_are_pointed_out() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("f_0300.png"), b"old").unwrap();
    let pattern = format!("{}/f_####.png", dir.path().display());
    let o = run(&["render", &reference(), "-o", &pattern, "--frames", "0..2"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("past this film's last frame 239"), "{}", stderr(&o));
}

#[test]
fn verify_checks_one_shard_of_the_frames() {
    let scene = root().join("scenes/reference.dope").display().to_string();
    let golden = root().join("golden").display().to_string();
    let mut checked = Vec::new();
    for shard in ["0/2", "1/2"] {
        let o = run(&[
            "verify",
            &scene,
            "--golden",
            &golden,
            "--shard",
            shard,
            "--diff-dir",
            "/nonexistent",
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        checked.push(text.lines().filter(|l| l.starts_with("pass")).count());
    }
    assert_eq!(checked, [1, 2], "the scene's 3 verify frames split 1 + 2");
}

/// Runs `inbetween` with its standard output on `stdout`.
fn run_to(args: &[&str], stdout: Stdio) -> Output {
    bin().args(args).stdout(stdout).output().expect("run inbetween")
}

#[test]
fn devices_pipes_and_descriptors_named_as_outputs_are_written_directly() {
    use std::io::{Read, Seek};
    let scene = reference();
    let eval = |path: &str| run(&["eval", &scene, "--frame", "3", "--svg", path]);
    // `/dev/null` takes the frame.
    let o = eval("/dev/null");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // `/dev/stdout` behind a pipe is the pipe.
    let o = eval("/dev/stdout");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(o.stdout.starts_with(b"<svg"), "{}", stderr(&o));
    // `/dev/stdout` on a file: the reader of the open descriptor sees the frame, and the file stays.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let mut file = std::fs::OpenOptions::new()
        .create_new(true)
        .read(true)
        .write(true)
        .open(&out)
        .unwrap();
    let sheet = ["sheet", &scene, "--frames", "0..4", "-o", "/dev/stdout"];
    let o = run_to(&sheet, Stdio::from(file.try_clone().unwrap()));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mut seen = Vec::new();
    file.rewind().unwrap();
    file.read_to_end(&mut seen).unwrap();
    assert!(
        seen.starts_with(b"\x89PNG"),
        "{} bytes through the descriptor",
        seen.len()
    );
    assert_eq!(
        std::fs::read(&out).unwrap(),
        seen,
        "the same file, not one renamed over it"
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file");
    // A FIFO is written, not replaced.
    let fifo = dir.path().join("frame.svg");
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success());
    let (tx, rx) = std::sync::mpsc::channel();
    let reading = fifo.clone();
    std::thread::spawn(move || {
        let mut text = String::new();
        let _ = std::fs::File::open(&reading).and_then(|mut f| f.read_to_string(&mut text));
        let _ = tx.send(text);
    });
    let o = eval(&fifo.display().to_string());
    let text = rx.recv_timeout(Duration::from_secs(5)).unwrap_or_else(|_| {
        // The render never opened the FIFO: let the reader go.
        drop(std::fs::OpenOptions::new().write(true).open(&fifo));
        rx.recv().unwrap_or_default()
    });
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(text.starts_with("<svg"), "the reader got {} bytes", text.len());
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn a_socket_or_a_folder_as_an_output_is_refused_suggesting_standard_output() {
    let dir = tempfile::tempdir().unwrap();
    let at = dir.path().display().to_string();
    let socket = dir.path().join("frame.svg");
    let _listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
    let mut said = String::new();
    for path in [socket.display().to_string(), at.clone()] {
        let o = run(&["eval", &reference(), "--frame", "3", "--svg", &path]);
        assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
        said.push_str(&stderr(&o).replace(&at, "[dir]"));
    }
    insta::assert_snapshot!(said);
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "nothing written beside it"
    );
}

#[test]
fn a_later_render_removes_the_temporary_files_of_dead_writers_only() {
    use inbetween::export::PartOwner;
    let dir = tempfile::tempdir().unwrap();
    let pattern = format!("{}/f_####.png", dir.path().display());
    // A writer gone, as after a SIGKILL; one still running; this test itself.
    let mut gone = Command::new("sleep").arg("0.1").spawn().unwrap();
    let dead = PartOwner::of(gone.id()).expect("`/proc` says who runs");
    gone.wait().unwrap();
    let mut sleeper = Command::new("sleep").arg("60").spawn().unwrap();
    let asleep = PartOwner::of(sleeper.id()).unwrap();
    let me = PartOwner::of(std::process::id()).unwrap();
    let stale = [dead.part_name("f_0001.png", 0), dead.part_name("f_0500.png", 3)];
    let mut kept = vec![
        asleep.part_name("f_0002.png", 0),
        me.part_name("f_0003.png", 1),
        dead.part_name("g_0001.png", 0), // another pattern's
    ];
    for name in stale.iter().chain(&kept) {
        std::fs::write(dir.path().join(name), b"torn").unwrap();
    }
    let o = run(&[
        "render",
        &reference(),
        "-q",
        "-o",
        &pattern,
        "--frames",
        "0..2",
        "--resume",
    ]);
    let _ = sleeper.kill();
    let _ = sleeper.wait();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mut left = temporaries(dir.path());
    left.sort();
    kept.sort();
    assert_eq!(
        left, kept,
        "the dead writer's parts of this pattern are gone, the rest kept"
    );
    assert_eq!(frames(dir.path()).len(), 2);
}

/// The command run with its standard output a pipe whose reader is gone (as `| head` leaves it).
fn closed_stdout(args: &[&str]) -> Output {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    bin().args(args).stdout(writer).output().expect("run inbetween")
}

#[test]
fn a_closed_stdout_ends_the_json_log_not_the_render() {
    let dir = tempfile::tempdir().unwrap();
    let pattern = format!("{}/f_####.png", dir.path().display());
    let args = [
        "render",
        &reference(),
        "-o",
        &pattern,
        "--frames",
        "0..8",
        "--log-format",
        "json",
    ];
    let o = closed_stdout(&args);
    assert_eq!(o.status.code(), Some(0), "no panic: {}", stderr(&o));
    assert_eq!(stderr(&o), "", "a closed reader is not worth a message");
    assert_eq!(frames(dir.path()).len(), 8, "every frame written");
    assert!(temporaries(dir.path()).is_empty());

    // Any other failure of standard output is said once, and the render goes on.
    if Path::new("/dev/full").exists() {
        std::fs::remove_dir_all(dir.path()).unwrap();
        let full = std::fs::File::create("/dev/full").unwrap();
        let o = bin().args(args).stdout(full).output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        insta::assert_snapshot!("json_log_to_a_full_device", stderr(&o));
        assert_eq!(frames(dir.path()).len(), 8);
    }
}

#[test]
fn a_frame_to_a_closed_stdout_exits_quietly() {
    let o = closed_stdout(&["render", &reference(), "-o", "-", "--frames", "3"]);
    assert_eq!(
        o.status.code(),
        Some(141),
        "128 + SIGPIPE, as a shell reports `| head`: {}",
        stderr(&o)
    );
    assert_eq!(stderr(&o), "", "no `Broken pipe` message");
}

/// A render leaves a frame as it is only while what it shows is unchanged, wherever that comes from: an
/// SVG the scene draws from (no text of the scene's) as much as the scene and its includes.
#[test]
fn resume_renders_again_after_an_svg_the_scene_draws_from_changes() {
    let dir = tempfile::tempdir().unwrap();
    let svg = |x: u32| {
        format!(
            r##"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="48">
  <g id="moon"><circle id="disc" cx="{x}" cy="20" r="8" fill="#ec4" stroke="#222" stroke-linejoin="round"/></g>
</svg>
"##
        )
    };
    std::fs::create_dir_all(dir.path().join("art")).unwrap();
    std::fs::write(dir.path().join("art/moon.svg"), svg(20)).unwrap();
    std::fs::write(
        dir.path().join("part.dope"),
        "drawing dot {\n  stroke (2, 2) (6, 6)\n}\n",
    )
    .unwrap();
    let scene = dir.path().join("night.dope");
    std::fs::write(
        &scene,
        "film \"t\" {\n  size 64 x 48\n  frames 4\n}\ninclude \"part.dope\"\ndrawing moon from \"art/moon.svg#moon\"\ncel c {\n  key 0 moon\n}\ncel d {\n  key 0 dot\n}\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let pattern = format!("{}/f_####.png", out.display());
    let render = || {
        let o = run(&["render", &scene.display().to_string(), "-o", &pattern]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        stderr(&o)
    };
    render();
    let first = frames(&out);
    assert_eq!(first.len(), 4);
    assert!(render().contains("rendered 0 frames, unchanged 4,"), "nothing changed");
    // The moon moves in the SVG: every frame is stale.
    std::fs::write(dir.path().join("art/moon.svg"), svg(40)).unwrap();
    let text = render();
    assert!(!text.contains("unchanged"), "stale frames kept: {text}");
    let moved = frames(&out);
    assert!(
        first.keys().all(|k| first[k] != moved[k]),
        "every frame shows the moved moon"
    );
    assert!(render().contains("unchanged 4,"));
    // An included file changes: stale too.
    std::fs::write(
        dir.path().join("part.dope"),
        "drawing dot {\n  stroke (2, 2) (9, 6)\n}\n",
    )
    .unwrap();
    assert!(!render().contains("unchanged"));
}

/// `sbatch --array=0,3,7`: every task refuses the sparse array at once, saying why and what to write.
#[test]
fn shard_auto_refuses_a_sparse_slurm_array() {
    let dir = tempfile::tempdir().unwrap();
    let pattern = format!("{}/f_####.png", dir.path().display());
    for id in ["0", "3", "7"] {
        let o = bin()
            .args(["render", &reference(), "-q", "-o", &pattern, "--shard", "auto"])
            .env("SLURM_ARRAY_TASK_ID", id)
            .env("SLURM_ARRAY_TASK_MIN", "0")
            .env("SLURM_ARRAY_TASK_MAX", "7")
            .env("SLURM_ARRAY_TASK_STEP", "1")
            .env("SLURM_ARRAY_TASK_COUNT", "3")
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "task {id}: {}", stderr(&o));
        assert!(frames(dir.path()).is_empty(), "task {id} rendered frames");
        if id == "3" {
            insta::assert_snapshot!(stderr(&o));
        }
    }
}

/// A shard stopped by SIGTERM says its shard in the `interrupted` line, and the command it prints to
/// finish runs outside the scheduler: `--shard auto` resolved to `--shard I/N`.
#[test]
fn an_interrupted_shard_names_itself_and_resumes_without_the_scheduler() {
    let dir = tempfile::tempdir().unwrap();
    let pattern = format!("{}/f_####.png", dir.path().display());
    let child = bin()
        .args([
            "render",
            &reference(),
            "-o",
            &pattern,
            "-j",
            "1",
            "--log-format",
            "json",
        ])
        .args(["--shard", "auto"])
        .env("SLURM_ARRAY_TASK_ID", "11")
        .env("SLURM_ARRAY_TASK_MIN", "1")
        .env("SLURM_ARRAY_TASK_MAX", "21")
        .env("SLURM_ARRAY_TASK_STEP", "10")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    for _ in 0..1000 {
        if !frames(dir.path()).is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let kill = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(143), "{}", stderr(&o));
    let text = stderr(&o);
    let stdout = String::from_utf8(o.stdout).unwrap();
    let last: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
    assert_eq!(last["event"], "interrupted");
    assert_eq!(last["shard"], "1/3", "{stdout}");
    let command = text.lines().last().unwrap().trim();
    assert!(
        command.ends_with(" --shard 1/3") && !command.contains("--resume"),
        "{text}"
    );
    assert!(!command.contains("--shard auto"), "{text}");
}
