//! The reference film drawn by inbetween and by its peers in the same run: ThorVG (pip's
//! `thorvg-python`, its software canvas) and Blend2D (`blend2d-python`, the C++ library built into
//! the wheel), interleaved round by round on one pinned core, then the film to PNG files on both cores.
//!
//! `cargo bench --bench peers` (rounds: `INBETWEEN_PEER_ROUNDS`, default 7). The peers run in Python
//! processes (`scripts/peers.py`) and inbetween's raster in a process of this bench's own, each
//! pinned with `taskset` to the same core; each round asks every rasteriser in turn (A B C A B C) to
//! draw every frame of the film into one preallocated buffer and to answer each frame's time, so a
//! minute of the shared host's slowness falls on all of them. Only the drawing is timed: the frames'
//! geometry is evaluated, and the peers' paths built, before. What each side draws is the same
//! picture: `scripts/reference_lottie.py` makes ThorVG's Lottie twin from inbetween's own frames
//! (`eval`), and Blend2D draws the same frames' fills and strokes with round caps and joins.
//!
//! Where Debian's `synfig` is installed, a second of the film also goes to PNG files through Synfig's
//! CLI, from the film's Synfig twin (`scripts/reference_sif.py`, inbetween's frames again).
//!
//! The figures that count are the ratios of medians it prints; README's benchmark section quotes
//! them with the date. Without python3, `taskset` or either module the bench says what is missing
//! and draws nothing.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::Instant;

use inbetween::frame::{self, Frame};
use inbetween::paint::{self, Pass, Raster};

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/reference.dope");
const SCRIPTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts");
const WORKER: &str = "INBETWEEN_PEER_WORKER";

fn main() {
    if std::env::var_os(WORKER).is_some() {
        vello_worker();
        return;
    }
    if let Err(missing) = ready() {
        println!("peers: skipped, {missing}");
        return;
    }
    let rounds = std::env::var("INBETWEEN_PEER_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(7usize)
        .max(1);
    let folder = tempfile::tempdir().expect("a temporary folder");
    let (lottie, frames) = (
        folder.path().join("reference.lottie.json"),
        folder.path().join("frames.json"),
    );
    let made = Command::new("python3")
        .arg(Path::new(SCRIPTS).join("reference_lottie.py"))
        .args([env!("CARGO_BIN_EXE_inbetween"), SCENE])
        .args([&lottie, &frames])
        .status()
        .expect("python3 runs");
    assert!(made.success(), "scripts/reference_lottie.py failed");
    let core = pinned_core();
    println!("peers: the reference film, {rounds} rounds, each rasteriser pinned to CPU {core}");
    raster_rounds(rounds, core, &lottie, &frames);
    png_rounds(rounds, folder.path(), &lottie);
    synfig_rounds(rounds.min(3), folder.path(), &frames);
}

/// Why the bench cannot run here, if it cannot.
fn ready() -> Result<(), String> {
    let probe = Command::new("python3")
        .args([
            "-c",
            "import thorvg_python, blend2d, PIL; blend2d.BLContext.stroke_path",
        ])
        .stderr(Stdio::null())
        .status();
    if !probe.is_ok_and(|s| s.success()) {
        return Err("needs python3 with thorvg-python, blend2d-python and Pillow \
                    (pip install thorvg-python==1.1.3 blend2d-python pillow)"
            .into());
    }
    let taskset = Command::new("taskset").arg("-V").stdout(Stdio::null()).status();
    if !taskset.is_ok_and(|s| s.success()) {
        return Err("needs taskset (util-linux) to pin the rasterisers to one core".into());
    }
    Ok(())
}

/// The last CPU: the first one takes the host's interrupts and the bench's own bookkeeping.
fn pinned_core() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get()) - 1
}

/// A rasteriser in a process of its own, answering a line of JSON for each command.
struct Worker {
    name: &'static str,
    child: Child,
    input: ChildStdin,
    output: BufReader<ChildStdout>,
}

impl Worker {
    fn start(name: &'static str, command: &mut Command) -> Worker {
        let mut child = command
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let input = child.stdin.take().expect("piped");
        let output = BufReader::new(child.stdout.take().expect("piped"));
        let mut worker = Worker {
            name,
            child,
            input,
            output,
        };
        let hello: String = worker.read();
        assert_eq!(hello, "ready", "{name}");
        worker
    }

    fn send(&mut self, command: &str) {
        writeln!(self.input, "{command}").expect("the worker reads");
        self.input.flush().expect("the worker reads");
    }

    fn read<T: serde::de::DeserializeOwned>(&mut self) -> T {
        let mut line = String::new();
        self.output.read_line(&mut line).expect("the worker answers");
        serde_json::from_str(&line).unwrap_or_else(|e| panic!("{}: {e}: {line:?}", self.name))
    }

    fn ask(&mut self, command: &str) -> Vec<u64> {
        self.send(command);
        self.read()
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        let _ = writeln!(self.input, "quit");
        let _ = self.input.flush();
        let _ = self.child.wait();
    }
}

fn pinned(core: usize) -> Command {
    let mut c = Command::new("taskset");
    c.args(["-c", &core.to_string()]);
    c
}

fn python(core: usize, args: &[&dyn AsRef<std::ffi::OsStr>]) -> Command {
    let mut c = pinned(core);
    c.arg("python3").arg(Path::new(SCRIPTS).join("peers.py"));
    for a in args {
        c.arg(a);
    }
    c
}

/// The mean of a round's frame times, in milliseconds.
fn mean_ms(times: &[u64]) -> f64 {
    times.iter().sum::<u64>() as f64 / times.len() as f64 / 1e6
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// The film and the background alone, drawn by each rasteriser in turn, every round.
fn raster_rounds(rounds: usize, core: usize, lottie: &Path, frames: &Path) {
    let mut vello = Worker::start(
        "inbetween (vello)",
        pinned(core)
            .arg(std::env::current_exe().expect("this bench"))
            .env(WORKER, "vello"),
    );
    let mut thorvg = Worker::start("ThorVG", &mut python(core, &[&"thorvg", &lottie]));
    let mut blend2d = Worker::start("Blend2D", &mut python(core, &[&"blend2d", &frames]));
    for what in ["film", "empty"] {
        let mut ms: [Vec<f64>; 3] = Default::default();
        for _ in 0..rounds {
            for (w, worker) in [&mut vello, &mut thorvg, &mut blend2d].into_iter().enumerate() {
                ms[w].push(mean_ms(&worker.ask(what)));
            }
        }
        let ratios = |a: usize, b: usize| -> (f64, f64) {
            let r: Vec<f64> = ms[b].iter().zip(&ms[a]).map(|(b, a)| b / a).collect();
            let lo = r.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = r.iter().copied().fold(0.0, f64::max);
            (lo, hi)
        };
        let [v, t, b] = [0, 1, 2].map(|w| median(ms[w].clone()));
        let title = match what {
            "film" => "raster, the film's 240 frames, one core, ms a frame (median of the rounds' means)",
            _ => "raster, the background alone (clearing the 1920 x 1080 frame), ms a frame",
        };
        println!("\n{title}");
        println!("  inbetween (vello) {v:.3}   ThorVG {t:.3}   Blend2D {b:.3}");
        let (lo, hi) = ratios(0, 1);
        println!("  inbetween is {:.2}x ThorVG's speed (rounds {lo:.2}-{hi:.2}x)", t / v);
        let (lo, hi) = ratios(0, 2);
        println!("  inbetween is {:.2}x Blend2D's speed (rounds {lo:.2}-{hi:.2}x)", b / v);
        println!("  Blend2D is {:.2}x ThorVG's speed", t / b);
    }
}

/// The whole film to PNG files on both cores: `inbetween render -j 2` against two ThorVG processes
/// (even and odd frames) each saving its frames with Pillow at zlib level 1, into empty folders.
fn png_rounds(rounds: usize, scratch: &Path, lottie: &Path) {
    let ours = scratch.join("ours");
    let theirs = scratch.join("thorvg");
    std::fs::create_dir_all(&theirs).expect("a folder for ThorVG's frames");
    let all: Vec<usize> = (0..std::thread::available_parallelism().map_or(1, |n| n.get())).collect();
    let cores = all.iter().map(usize::to_string).collect::<Vec<_>>().join(",");
    let mut halves: Vec<Worker> = (0..2)
        .map(|k| {
            let mut c = Command::new("taskset");
            c.args(["-c", &cores, "python3"])
                .arg(Path::new(SCRIPTS).join("peers.py"));
            c.arg("thorvg-png")
                .arg(lottie)
                .arg(&theirs)
                .args([k.to_string(), "2".into()]);
            Worker::start("ThorVG + Pillow", &mut c)
        })
        .collect();
    let (mut ms_ours, mut ms_theirs) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        ms_ours.push(render_ms(&ours, None));
        empty(&theirs);
        let start = Instant::now();
        halves.iter_mut().for_each(|w| w.send("film"));
        for w in &mut halves {
            let _: u64 = w.read();
        }
        ms_theirs.push(start.elapsed().as_secs_f64() * 1e3);
    }
    let (o, t) = (median(ms_ours), median(ms_theirs));
    println!("\nthe film to PNG files, both cores, into an empty folder (median of the rounds)");
    println!(
        "  inbetween render -j 2: {o:.0} ms ({:.0} frames/s)   ThorVG + Pillow (level 1), two processes: {t:.0} ms ({:.0} frames/s)",
        240e3 / o,
        240e3 / t
    );
    println!("  inbetween is {:.2}x ThorVG + Pillow's speed", t / o);
    let size = |d: &Path| -> u64 {
        std::fs::read_dir(d)
            .map(|r| r.flatten().filter_map(|e| e.metadata().ok()).map(|m| m.len()).sum())
            .unwrap_or(0)
    };
    println!(
        "  files: inbetween {} KiB a frame, ThorVG + Pillow {} KiB",
        size(&ours) / 240 / 1024,
        size(&theirs) / 240 / 1024
    );
}

/// A second of the film (frames 108 to 131) to PNG files on both cores: `inbetween render -j 2`
/// against Synfig's CLI (`synfig -T 2`) rendering the film's Synfig twin (scripts/reference_sif.py),
/// where Debian's synfig is installed. Synfig's time includes loading the twin, as a render's does.
fn synfig_rounds(rounds: usize, scratch: &Path, frames: &Path) {
    // `synfig --version` prints its version on standard error and exits with 1.
    let probe = Command::new("synfig").arg("--version").output();
    if !probe.is_ok_and(|o| String::from_utf8_lossy(&o.stderr).contains("synfig")) {
        println!("\nSynfig: skipped, needs Debian's synfig (apt-get install synfig)");
        return;
    }
    let (first, count) = (108, 24);
    let twin = scratch.join("reference.sif");
    let made = Command::new("python3")
        .arg(Path::new(SCRIPTS).join("reference_sif.py"))
        .arg(frames)
        .arg(&twin)
        .args([first.to_string(), count.to_string()])
        .status()
        .expect("python3 runs");
    assert!(made.success(), "scripts/reference_sif.py failed");
    let (ours, theirs) = (scratch.join("ours-synfig"), scratch.join("synfig"));
    let (mut ms_ours, mut ms_theirs) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        ms_ours.push(render_ms(&ours, Some(&format!("{first}..{}", first + count))));
        empty(&theirs);
        let start = Instant::now();
        let status = Command::new("synfig")
            .args(["-T", "2", "-t", "png"])
            .arg(&twin)
            .arg("-o")
            .arg(theirs.join("f.png"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .expect("synfig runs");
        assert!(status.success(), "synfig failed");
        ms_theirs.push(start.elapsed().as_secs_f64() * 1e3);
    }
    let (o, t) = (median(ms_ours), median(ms_theirs));
    let fps = |ms: f64| f64::from(count) * 1e3 / ms;
    println!(
        "\nframes {first} to {} to PNG files, both cores, into an empty folder (median of {rounds} rounds)",
        first + count - 1
    );
    println!(
        "  inbetween render -j 2: {o:.0} ms ({:.0} frames/s)   synfig -T 2: {t:.0} ms ({:.2} frames/s)",
        fps(o),
        fps(t)
    );
    println!("  inbetween is {:.0}x Synfig's speed", t / o);
}

/// `inbetween render -j 2` of the film (or `frames` of it) to PNG files in the emptied `folder`: its
/// wall time in milliseconds.
fn render_ms(folder: &PathBuf, frames: Option<&str>) -> f64 {
    empty(folder);
    let start = Instant::now();
    let mut render = Command::new(env!("CARGO_BIN_EXE_inbetween"));
    render.args(["render", SCENE, "-q", "-j", "2"]);
    if let Some(frames) = frames {
        render.args(["--frames", frames]);
    }
    let status = render
        .arg("-o")
        .arg(folder.join("f_####.png"))
        .status()
        .expect("inbetween runs");
    assert!(status.success(), "inbetween render failed");
    start.elapsed().as_secs_f64() * 1e3
}

fn empty(folder: &PathBuf) {
    let _ = std::fs::remove_dir_all(folder);
    std::fs::create_dir_all(folder).expect("an empty folder");
}

/// This bench's own process as a worker: inbetween's raster (vello, the default) of every frame.
fn vello_worker() {
    let text = std::fs::read_to_string(SCENE).expect("scenes/reference.dope");
    let sheet = inbetween::check(SCENE, &text)
        .sheet
        .expect("the reference film is valid");
    let frames: Vec<Frame> = (0..sheet.film.frames).map(|n| frame::frame(&sheet, n)).collect();
    let background = Frame {
        planes: Vec::new(),
        ..frames[0].clone()
    };
    let time = |f: &Frame| {
        let start = Instant::now();
        let pixmap = paint::raster_with(f, Pass::Composite, Raster::Vello);
        let ns = start.elapsed().as_nanos() as u64;
        paint::recycle(pixmap);
        ns
    };
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    writeln!(out, "\"ready\"").expect("the bench reads");
    out.flush().expect("the bench reads");
    for line in std::io::stdin().lock().lines() {
        let times: Vec<u64> = match line.expect("the bench writes").trim() {
            "film" => frames.iter().map(time).collect(),
            "empty" => frames.iter().map(|_| time(&background)).collect(),
            _ => return,
        };
        writeln!(out, "{}", serde_json::to_string(&times).expect("numbers")).expect("the bench reads");
        out.flush().expect("the bench reads");
    }
}
