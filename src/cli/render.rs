//! `inbetween render`: frames of a scene to numbered PNG, EXR or SVG files.

use super::args::{Cels, Frames, Jobs, Quiet, Raster, Scene};
use super::scene::{EXIT_OUTPUT, load, output_failed, plural, progress, usage};
use clap::ValueEnum;
use inbetween::batch::{self, Farm, ShardSpec, Written};
use inbetween::export::{self, FramePattern, PngCompression};
use inbetween::paint::Pass;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Render frames of a scene to numbered image files
#[derive(clap::Args)]
#[command(after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 frames could not be written.")]
pub struct Args {
    #[command(flatten)]
    scene: Scene,
    /// Output file pattern: `####` (one `#` per digit) or `%04d` is replaced by the zero-padded frame
    /// number, e.g. `out/shot_####.png`; `.png`, `.exr` (OpenEXR, linear, half floats, ZIP) or `.svg`
    /// (vector; the lines pass has hidden lines removed geometrically); folders are created
    #[arg(short, long, value_name = "PATTERN")]
    output: String,
    #[command(flatten)]
    frames: Frames,
    #[command(flatten)]
    jobs: Jobs,
    #[command(flatten)]
    raster: Raster,
    #[command(flatten)]
    quiet: Quiet,
    /// PNG encoder effort
    #[arg(long, value_enum, default_value_t = Compression::Fast)]
    png_compression: Compression,
    /// Print the time spent in each stage (evaluate, raster, encode, write) and the peak memory
    #[arg(long)]
    perf: bool,
    /// Draw the skeletons of skeleton-bound cels (core, nodes and boundaries) over the frames
    #[arg(long)]
    show_skeletons: bool,
    /// Which image: the composite, only the lines (hidden lines removed: a cel's fills still hide the
    /// strokes below it), or only the surfaces (fills)
    #[arg(long, value_enum, default_value_t = PassArg::Composite)]
    pass: PassArg,
    #[command(flatten)]
    cels: Cels,
    /// With --cels, leave the other cels out entirely instead of letting them hide the chosen ones
    #[arg(long, requires = "cels")]
    no_occlusion: bool,
    /// Render on a transparent background (straight alpha in the PNG) instead of the film's
    #[arg(long)]
    transparent: bool,
    /// EXR: write one multi-layer file per frame: the composite (R G B A), `lines.*`, `surfaces.*` and
    /// one `cel_NAME.*` layer per cel (each cel alone)
    #[arg(long)]
    layers: bool,
    /// EXR: 32-bit float channels instead of half floats
    #[arg(long)]
    float: bool,
    /// EXR compression (`zip` is read by every compositor; see README for sizes and speeds)
    #[arg(long, value_enum, value_name = "KIND", default_value_t = ExrCompressionArg::Zip)]
    exr_compression: ExrCompressionArg,
    /// Render only shard I of N of the frames (`I/N`, 0-based: N contiguous blocks differing by at most
    /// one frame), or `auto` / `auto/N` from a Slurm job array or Kubernetes Indexed Job (docs/farm.md)
    #[arg(long, value_name = "I/N|auto")]
    shard: Option<ShardSpec>,
    /// Skip frames already written whole by this scene with these options (checked against the
    /// manifest beside the frames, by SHA-256), and render the rest
    #[arg(long)]
    resume: bool,
    /// Sync every file to disk before it is renamed into place (for network file systems)
    #[arg(long)]
    fsync: bool,
    /// `text`: a progress bar and a summary; `json`: one JSON line per frame written and a summary line
    #[arg(long, value_enum, default_value_t = LogFormat::Text)]
    log_format: LogFormat,
    /// The format of a frame written to standard output (`-o -`)
    #[arg(long, value_enum, value_name = "FORMAT")]
    format: Option<StdoutFormat>,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ExrCompressionArg {
    None,
    Rle,
    Zips,
    Zip,
    Piz,
    Pxr24,
    B44,
    B44a,
}

impl From<ExrCompressionArg> for export::ExrCompression {
    fn from(a: ExrCompressionArg) -> Self {
        use export::ExrCompression as C;
        match a {
            ExrCompressionArg::None => C::None,
            ExrCompressionArg::Rle => C::Rle,
            ExrCompressionArg::Zips => C::Zips,
            ExrCompressionArg::Zip => C::Zip,
            ExrCompressionArg::Piz => C::Piz,
            ExrCompressionArg::Pxr24 => C::Pxr24,
            ExrCompressionArg::B44 => C::B44,
            ExrCompressionArg::B44a => C::B44a,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum LogFormat {
    Text,
    Json,
}

#[derive(Clone, Copy, ValueEnum)]
enum StdoutFormat {
    Png,
    Exr,
    Svg,
}

#[derive(Clone, Copy, ValueEnum)]
enum PassArg {
    /// paint and ink of every cel
    Composite,
    /// ink only, hidden lines removed by the cels' paint
    Lines,
    /// paint only
    Surfaces,
}

#[derive(Clone, Copy, ValueEnum)]
enum Compression {
    /// deflated from runs of equal pixels, fastest (default)
    Fast,
    /// zlib level 6, adaptive filters
    Default,
    /// zlib level 9, smallest files
    Best,
}

pub fn run(args: Args) -> ExitCode {
    let output = &args.output;
    let to_stdout = output == "-";
    let pattern = if to_stdout {
        FramePattern::stdout(match args.format.unwrap_or(StdoutFormat::Png) {
            StdoutFormat::Png => export::Format::Png,
            StdoutFormat::Exr => export::Format::Exr,
            StdoutFormat::Svg => export::Format::Svg,
        })
    } else {
        if args.format.is_some() {
            return usage("--format is for `-o -` (standard output); a file's format comes from its extension");
        }
        match FramePattern::parse(output) {
            Ok(p) => p,
            Err(e) => return usage(&e.0),
        }
    };
    let exr_flag = args.exr_compression != ExrCompressionArg::Zip;
    if (args.layers || args.float || exr_flag) && pattern.format != export::Format::Exr {
        let flag = if args.layers {
            "--layers"
        } else if args.float {
            "--float"
        } else {
            "--exr-compression"
        };
        return usage(&format!(
            "{flag} is for EXR output; name the output like `out/shot_####.exr`"
        ));
    }
    let quiet = args.quiet.quiet;
    let checked = match load(&args.scene.scene, quiet, "; no frames written") {
        Ok(c) => c,
        Err(code) => return code,
    };
    let sheet = checked.sheet.as_ref().expect("checked");
    let frames = match args.frames.of(sheet.film.frames) {
        Ok(f) => f,
        Err(e) => return usage(&e),
    };
    let shard = match args
        .shard
        .map(|s| s.resolve(&|name| std::env::var(name).ok()))
        .transpose()
    {
        Ok(s) => s,
        Err(e) => return usage(&e),
    };
    let frames = shard.map_or(frames.clone(), |s| frames.shard(s));
    if to_stdout && frames.len() != 1 {
        return usage(&format!(
            "`-o -` writes one frame to standard output, and {} frames are chosen; pick one with `--frames N`",
            frames.len()
        ));
    }
    if to_stdout && (args.resume || shard.is_some()) {
        return usage("--resume and --shard write frame files; `-o -` writes standard output");
    }
    if frames.len() > 1 && !pattern.is_sequence() {
        return usage(&format!(
            "`{output}` has no frame number placeholder, so {} frames would overwrite one file; \
             use `####` or `%04d`, e.g. `out/shot_####.png`",
            frames.len()
        ));
    }
    let chosen = match args.cels.of(sheet) {
        Ok(c) => c,
        Err(message) => return usage(&message),
    };
    let json = args.log_format == LogFormat::Json;
    let bar = progress(frames.len() as u64, quiet || json || to_stdout);
    let digest = export::manifest::sha256_hex(checked.sources.texts().collect::<Vec<_>>().join("\0").as_bytes());
    let signal = Arc::new(AtomicUsize::new(0));
    if let Err(e) = watch_signals(&signal) {
        return usage(&format!("cannot watch for interruptions: {e}"));
    }
    let stop = || signal.load(Ordering::Relaxed) != 0;
    let shard_text = shard.map(|s| s.to_string());
    let mut job = batch::Job {
        sheet,
        frames,
        pattern: &pattern,
        compression: match args.png_compression {
            Compression::Fast => PngCompression::Fast,
            Compression::Default => PngCompression::Default,
            Compression::Best => PngCompression::Best,
        },
        threads: args.jobs.threads(),
        look: batch::Look {
            pass: match args.pass {
                PassArg::Composite => Pass::Composite,
                PassArg::Lines => Pass::Lines,
                PassArg::Surfaces => Pass::Surfaces,
            },
            cels: chosen,
            no_occlusion: args.no_occlusion,
            transparent: args.transparent,
            show_skeletons: args.show_skeletons,
            layers: args.layers,
            float: args.float,
            exr_compression: args.exr_compression.into(),
            raster: args.raster.backend(),
        },
        farm: Farm {
            shard,
            scene: (!to_stdout).then_some(digest.as_str()),
            resume: args.resume,
            fsync: args.fsync,
            stop: Some(&stop),
        },
    };
    let on_frame = |w: &Written<'_>| {
        bar.inc(1);
        if json {
            let line = serde_json::json!({
                "event": "frame",
                "frame": w.frame,
                "path": w.path.display().to_string(),
                "bytes": w.bytes,
                "milliseconds": (w.elapsed.as_secs_f64() * 1000.0 * 1000.0).round() / 1000.0,
                "shard": shard_text,
            });
            println!("{line}");
        }
    };
    match fit_workers(&job, pattern.format) {
        Ok(Some((threads, note))) => {
            job.threads = Some(threads);
            if !quiet && !json {
                bar.suspend(|| eprintln!("{note}"));
            }
        }
        Ok(None) => {}
        Err(message) => {
            bar.finish_and_clear();
            eprintln!("error: {message}");
            return ExitCode::from(EXIT_OUTPUT);
        }
    }
    let result = batch::render(&job, &on_frame);
    bar.finish_and_clear();
    let stats = match result {
        Ok(stats) => stats,
        Err(batch::Error::Interrupted(stats)) => return interrupted(&stats, signal.load(Ordering::Relaxed), json),
        Err(e) => return output_failed(&e),
    };
    if json {
        summary_line(&stats, &shard_text, "done");
    }
    let past = batch::frames_past_the_film(&job);
    if !past.is_empty() && !quiet {
        eprintln!(
            "warning: {} in `{}` {} past this film's last frame {} (left by an older, longer render?): frames {}",
            plural(past.len(), "file"),
            job.pattern.as_str(),
            if past.len() == 1 { "is" } else { "are" },
            sheet.film.frames - 1,
            describe_frames(&past)
        );
    }
    if shard.is_some() && stats.frames + stats.skipped == 0 && !quiet {
        eprintln!("shard {} has no frames to render", shard_text.as_deref().unwrap_or(""));
    }
    if !quiet && !json && !to_stdout {
        eprintln!(
            "wrote {} in {:.2} s ({:.1} frames/s, {} threads) to {}",
            plural(stats.frames as usize, "frame"),
            stats.elapsed.as_secs_f64(),
            stats.frames_per_second(),
            stats.threads,
            output
        );
    }
    if stats.skipped > 0 && !quiet && !json {
        eprintln!(
            "skipped {} already whole (--resume)",
            plural(stats.skipped as usize, "frame")
        );
    }
    if args.perf && stats.frames > 0 {
        print_perf(&stats);
    }
    ExitCode::SUCCESS
}

/// `--perf`: each stage's time per frame on one thread, and the process's peak memory.
fn print_perf(stats: &batch::Stats) {
    let per = |d: std::time::Duration| d.as_secs_f64() * 1000.0 / f64::from(stats.frames);
    let s = stats.stages;
    eprintln!(
        "per frame, one thread: evaluate {:.2} ms, raster {:.2} ms, encode {:.2} ms, write {:.2} ms",
        per(s.evaluate),
        per(s.raster),
        per(s.encode),
        per(s.write)
    );
    if let Some(peak) = peak_memory() {
        eprintln!("peak memory {:.1} MiB", peak as f64 / f64::from(1 << 20));
    }
}

/// The process's peak resident set (Linux's `VmHWM`), in bytes; `None` where it cannot be read.
fn peak_memory() -> Option<u64> {
    proc_bytes("/proc/self/status", "VmHWM:")
}

/// The `KEY   N kB` line of a /proc file, in bytes; `None` where it cannot be read.
fn proc_bytes(path: &str, key: &str) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    let kib = text.lines().find_map(|l| l.strip_prefix(key))?;
    kib.trim()
        .trim_end_matches("kB")
        .trim()
        .parse::<u64>()
        .ok()
        .map(|k| k * 1024)
}

/// SIGINT and SIGTERM set `signal` (to the signal's number) so that no new frame starts; a second one
/// ends the process at once.
fn watch_signals(signal: &Arc<AtomicUsize>) -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let again = Arc::new(AtomicBool::new(false));
    for sig in [SIGINT, SIGTERM] {
        signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, Arc::clone(&again))?;
        signal_hook::flag::register(sig, Arc::clone(&again))?;
        signal_hook::flag::register_usize(sig, Arc::clone(signal), sig as usize)?;
    }
    Ok(())
}

/// Reports an interrupted render and the command that finishes it; the exit status is 128 + the signal
/// (130 for SIGINT, 143 for SIGTERM), as shells report it.
fn interrupted(stats: &batch::Stats, signal: usize, json: bool) -> ExitCode {
    let name = match signal as i32 {
        signal_hook::consts::SIGINT => "SIGINT",
        signal_hook::consts::SIGTERM => "SIGTERM",
        _ => "a signal",
    };
    let mut argv: Vec<String> = std::env::args().map(|a| shell_word(&a)).collect();
    if !argv.iter().any(|a| a == "--resume") {
        argv.push("--resume".into());
    }
    if json {
        summary_line(stats, &None, "interrupted");
    }
    eprintln!(
        "interrupted by {name}: {} written ({} already whole); finish with:\n  {}",
        plural(stats.frames as usize, "frame"),
        stats.skipped,
        argv.join(" ")
    );
    ExitCode::from((128 + signal.min(127)) as u8)
}

/// The final JSON log line.
fn summary_line(stats: &batch::Stats, shard: &Option<String>, event: &str) {
    let line = serde_json::json!({
        "event": event,
        "frames": stats.frames,
        "skipped": stats.skipped,
        "seconds": (stats.elapsed.as_secs_f64() * 1000.0).round() / 1000.0,
        "frames_per_second": (stats.frames_per_second() * 10.0).round() / 10.0,
        "threads": stats.threads,
        "shard": shard,
    });
    println!("{line}");
}

/// A word quoted for a POSIX shell when it needs to be.
fn shell_word(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=#%:,+@".contains(c));
    if plain {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// `240..=299` or `240, 250` for a short list of frames.
fn describe_frames(frames: &[u32]) -> String {
    let (first, last) = (frames[0], frames[frames.len() - 1]);
    if frames.len() > 2 && (last - first) as usize + 1 == frames.len() {
        format!("{first}..={last}")
    } else if frames.len() <= 4 {
        frames.iter().map(u32::to_string).collect::<Vec<_>>().join(", ")
    } else {
        format!("{first} … {last}")
    }
}

/// The memory this process may use: the cgroup's limit or the machine's available memory, whichever
/// is less (Linux), or `INBETWEEN_MEMORY` (bytes, with an optional K, M or G) when set; `None` when
/// neither can be read.
fn memory_available() -> Option<u64> {
    if let Ok(text) = std::env::var("INBETWEEN_MEMORY") {
        return parse_bytes(&text);
    }
    let cgroup = std::fs::read_to_string("/sys/fs/cgroup/memory.max")
        .ok()
        .and_then(|t| t.trim().parse::<u64>().ok());
    let meminfo = proc_bytes("/proc/meminfo", "MemAvailable:");
    match (cgroup, meminfo) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

fn parse_bytes(text: &str) -> Option<u64> {
    let text = text.trim();
    let (digits, unit) = match text.char_indices().find(|(_, c)| !c.is_ascii_digit()) {
        Some((i, _)) => text.split_at(i),
        None => (text, ""),
    };
    let n: u64 = digits.parse().ok()?;
    let scale = match unit.trim().to_ascii_uppercase().as_str() {
        "" | "B" => 1,
        "K" | "KB" | "KIB" => 1 << 10,
        "M" | "MB" | "MIB" => 1 << 20,
        "G" | "GB" | "GIB" => 1 << 30,
        _ => return None,
    };
    n.checked_mul(scale)
}

fn megabytes(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.0} MB", b / 1e6)
    } else {
        format!("{:.0} KB", b / 1e3)
    }
}

/// Fewer workers when every worker's frame would not fit in the memory available (nine tenths of it,
/// for everything else), with the line that says so; an error naming the estimate when not even one
/// frame fits. `None`: the workers asked for fit (or the memory cannot be read).
fn fit_workers(job: &batch::Job<'_>, format: export::Format) -> Result<Option<(usize, String)>, String> {
    let Some(available) = memory_available() else {
        return Ok(None);
    };
    let budget = available / 10 * 9;
    let per_frame = job.look.frame_bytes(job.sheet, format).max(1);
    let asked = job
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from))
        .min(job.frames.len().max(1));
    let fit = usize::try_from(budget / per_frame).unwrap_or(usize::MAX);
    if fit == 0 {
        return Err(format!(
            "a frame needs about {} to render and encode, more than the {} available; render fewer layers, a smaller size or half floats",
            megabytes(per_frame),
            megabytes(available)
        ));
    }
    if fit >= asked {
        return Ok(None);
    }
    Ok(Some((
        fit,
        format!(
            "rendering with {fit} of {asked} threads so that the frames in flight fit in the {} available (about {} a frame)",
            megabytes(available),
            megabytes(per_frame)
        ),
    )))
}
