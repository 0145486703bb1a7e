//! `inbetween render`: frames of a scene to numbered PNG, EXR or SVG files.

use super::args::{Cels, Deny, Quiet, SceneFrames, Words, Workers};
use super::scene::{Log, open, output_failed, plural, progress, usage};
use inbetween::batch::{self, Farm, Shard, ShardSpec, Written};
use inbetween::export::{self, ExrCompression, Format, FramePattern, PngCompression};
use inbetween::paint::Pass;
use indicatif::ProgressBar;
use std::borrow::Cow;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Render frames of a scene to numbered image files
#[derive(clap::Args)]
#[command(
    after_help = "Exit status: 0 success, 1 the scene has errors (or warnings, with --deny-warnings), 2 bad usage, 3 frames could not be written, \
    141 with `-o -` the reader of standard output closed it (`| head`; nothing is said).\n\n\
    With --log-format json, a reader that closes standard output ends the log lines, not the render."
)]
pub struct Args {
    /// Output file pattern: `####` (one `#` per digit) or `%04d` is replaced by the zero-padded frame
    /// number, e.g. `out/shot_####.png`; `.png`, `.exr` (OpenEXR, linear, half floats, ZIP) or `.svg`
    /// (vector; the lines pass has hidden lines removed geometrically); folders are created
    #[arg(short, long, value_name = "PATTERN")]
    output: String,
    #[command(flatten)]
    scene: SceneFrames,
    #[command(flatten)]
    workers: Workers,
    #[command(flatten)]
    quiet: Quiet,
    #[command(flatten)]
    deny: Deny,
    /// PNG encoder effort
    #[arg(long, value_parser = PNG_COMPRESSIONS, default_value = PNG_COMPRESSIONS.word(PngCompression::Fast))]
    png_compression: PngCompression,
    /// Print the time spent in each stage (keys, evaluate, raster, encode, write) and the peak memory
    #[arg(long)]
    perf: bool,
    /// Draw the skeletons of skeleton-bound cels (core, nodes and boundaries) over the frames
    #[arg(long)]
    show_skeletons: bool,
    /// Which image: the composite, only the lines (hidden lines removed: a cel's fills still hide the
    /// strokes below it), or only the surfaces (fills)
    #[arg(long, value_parser = PASSES, default_value = PASSES.word(Pass::Composite))]
    pass: Pass,
    #[command(flatten)]
    cels: Cels,
    /// With --cels, leave the other cels out entirely instead of letting them hide the chosen ones
    #[arg(long, requires = "cels")]
    no_occlusion: bool,
    /// Render on a transparent background (straight alpha in the PNG) instead of the film's
    #[arg(long)]
    transparent: bool,
    /// EXR: write one multi-layer file per frame: alone, every layer — the composite (R G B A, the
    /// --pass image), `lines.*`, `surfaces.*` and one `cel_NAME.*` layer per cel (each cel alone);
    /// or those named, comma-separated: `all`, `composite`, `lines`, `surfaces`, `cels` (every cel),
    /// `cel:NAME`, e.g. `--layers cels` or `--layers composite,cel:arm`
    #[arg(long, value_name = "LAYERS", num_args = 0..=1, default_missing_value = "all")]
    layers: Option<String>,
    /// EXR: 32-bit float channels instead of half floats
    #[arg(long)]
    float: bool,
    /// EXR compression (`zip` is read by every compositor; see README for sizes and speeds)
    #[arg(long, value_name = "KIND", value_parser = EXR_COMPRESSIONS, default_value = EXR_COMPRESSIONS.word(ExrCompression::Zip))]
    exr_compression: ExrCompression,
    /// Render only shard I of N of the frames (`I/N`, 0-based: N contiguous blocks differing by at most
    /// one frame), or `auto` / `auto/N` from a Slurm job array or Kubernetes Indexed Job (docs/farm.md)
    #[arg(long, value_name = "I/N|auto")]
    shard: Option<ShardSpec>,
    /// Render every frame, even one whose file is already what this render would write (by default
    /// a frame is left as it is when the manifest beside the frames records its file for the frame's
    /// key, and the file still has the SHA-256 recorded)
    #[arg(long)]
    force: bool,
    /// What every render does now: frames already whole are left as they are (kept for scripts that
    /// finish an interrupted render with it)
    #[arg(long, hide = true, conflicts_with = "force")]
    resume: bool,
    /// Sync every file to disk before it is renamed into place (for network file systems)
    #[arg(long)]
    fsync: bool,
    /// `text`: a progress bar and a summary; `json`: one JSON line per frame written and a summary line
    #[arg(long, value_enum, default_value_t = LogFormat::Text)]
    log_format: LogFormat,
    /// The format of a frame written to standard output (`-o -`)
    #[arg(long, value_name = "FORMAT", value_parser = stdout_formats())]
    format: Option<Format>,
    /// Also write the film's sound, every `sound` mixed, to this `.wav` file (16-bit stereo at the
    /// film's `audio` rate; frame F starts at sample round(F x rate / fps)), whatever `--frames` says
    #[arg(long, value_name = "FILE.wav")]
    sound: Option<std::path::PathBuf>,
}

/// `--png-compression`.
const PNG_COMPRESSIONS: Words<PngCompression> = Words::of(PngCompression::WORDS);
/// `--pass`.
const PASSES: Words<Pass> = Words::of(Pass::WORDS);
/// `--exr-compression`.
const EXR_COMPRESSIONS: Words<ExrCompression> = Words::of(ExrCompression::WORDS);

/// `--format`: the still formats a frame on standard output can take.
fn stdout_formats() -> Words<Format> {
    Words(Cow::Owned(Format::words()))
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum LogFormat {
    Text,
    Json,
}

/// The JSON log lines: a reader that closes standard output ends them, not the render.
static LOG: Log = Log::new();

pub fn run(args: Args) -> ExitCode {
    render(&args).unwrap_or_else(|code| code)
}

/// The command, step by step; a step that ends it early gives its exit code as the error.
fn render(args: &Args) -> Result<ExitCode, ExitCode> {
    let pattern = pattern(args)?;
    exr_options_fit(args, &pattern)?;
    if let Some(path) = &args.sound
        && !export::names_sound(path)
    {
        return Err(usage(&format!(
            "--sound writes a `.{}` file; `{}` is not one",
            export::SOUND_EXTENSION,
            path.display()
        )));
    }
    let quiet = args.quiet.quiet;
    super::scene::deny_warnings(&args.deny);
    let (scene, frames) = open(&args.scene, quiet, "; no frames written")?;
    let shard = args
        .shard
        .map(ShardSpec::resolve_from_env)
        .transpose()
        .map_err(|e| usage(&e))?;
    let frames = match shard {
        Some(s) => frames.shard(s),
        None => frames,
    };
    frames_fit(args, &pattern, frames.len(), shard.is_some())?;
    let cels = args.cels.of(&scene.sheet).map_err(|message| usage(&message))?;
    let layers = match &args.layers {
        Some(names) => export::Layers::parse(names, &scene.sheet).map_err(|message| usage(&message))?,
        None => export::Layers::default(),
    };
    let (json, to_stdout) = (args.log_format == LogFormat::Json, writes_stdout(args));
    let bar = progress(frames.len() as u64, quiet || json || to_stdout);
    let signal = Arc::new(AtomicUsize::new(0));
    if let Err(e) = watch_signals(&signal) {
        return Err(usage(&format!("cannot watch for interruptions: {e}")));
    }
    let stop = || signal.load(Ordering::Relaxed) != 0;
    let shard_text = shard.map(|s| s.to_string());
    let mut job = batch::Job {
        sheet: &scene.sheet,
        frames,
        pattern: &pattern,
        compression: args.png_compression,
        threads: args.workers.threads(),
        look: look(args, cels, layers),
        farm: Farm {
            shard,
            manifest: !to_stdout,
            force: args.force,
            fsync: args.fsync,
            stop: Some(&stop),
        },
    };
    let on_frame = |w: &Written<'_>| {
        bar.inc(1);
        if json {
            frame_line(w, &shard_text);
        }
    };
    fit_workers(&mut job, quiet || json, &bar)?;
    let result = batch::render(&job, &on_frame);
    bar.finish_and_clear();
    let stats = match result {
        Ok(stats) => stats,
        Err(batch::Error::Interrupted(stats)) => {
            return Ok(interrupted(&stats, signal.load(Ordering::Relaxed), json, shard));
        }
        Err(e) => return Err(output_failed(&e)),
    };
    if let Some(path) = &args.sound {
        export::write_sound(path, &scene.sheet).map_err(|e| output_failed(&e))?;
        if !quiet && !json {
            stderr!("wrote the film's sound to {}", path.display());
        }
    }
    report(args, &job, &stats, &shard_text);
    Ok(ExitCode::SUCCESS)
}

fn writes_stdout(args: &Args) -> bool {
    args.output == "-"
}

/// Where the frames go: the files of `-o`'s pattern, or standard output in `--format`.
fn pattern(args: &Args) -> Result<FramePattern, ExitCode> {
    if writes_stdout(args) {
        return Ok(FramePattern::stdout(args.format.unwrap_or(Format::Png)));
    }
    if args.format.is_some() {
        return Err(usage(
            "--format is for `-o -` (standard output); a file's format comes from its extension",
        ));
    }
    FramePattern::parse(&args.output).map_err(|e| usage(&e.0))
}

/// The EXR options (`--layers`, `--float`, a compression other than ZIP) are refused for other formats.
fn exr_options_fit(args: &Args, pattern: &FramePattern) -> Result<(), ExitCode> {
    let flag = if args.layers.is_some() {
        "--layers"
    } else if args.float {
        "--float"
    } else if args.exr_compression != ExrCompression::Zip {
        "--exr-compression"
    } else {
        return Ok(());
    };
    if pattern.format == Format::Exr {
        return Ok(());
    }
    Err(usage(&format!(
        "{flag} is for EXR output; name the output like `out/shot_####.exr`"
    )))
}

/// The frames fit the output: standard output takes one frame (and is no file to resume or shard), and
/// a pattern without a frame number one file.
fn frames_fit(args: &Args, pattern: &FramePattern, count: usize, sharded: bool) -> Result<(), ExitCode> {
    let to_stdout = writes_stdout(args);
    if to_stdout && count != 1 {
        return Err(usage(&format!(
            "`-o -` writes one frame to standard output, and {count} frames are chosen; pick one with `--frames N`"
        )));
    }
    if to_stdout && sharded {
        return Err(usage("--shard writes frame files; `-o -` writes standard output"));
    }
    if count > 1 && !pattern.is_sequence() {
        return Err(usage(&format!(
            "`{}` has no frame number placeholder, so {count} frames would overwrite one file; \
             use `####` or `%04d`, e.g. `out/shot_####.png`",
            args.output
        )));
    }
    Ok(())
}

/// The look the options ask for, with the chosen cels and EXR layers.
fn look(args: &Args, cels: Option<Vec<usize>>, layers: export::Layers) -> batch::Look {
    batch::Look {
        pass: args.pass,
        cels,
        no_occlusion: args.no_occlusion,
        transparent: args.transparent,
        show_skeletons: args.show_skeletons,
        layers,
        float: args.float,
        exr_compression: args.exr_compression,
        raster: args.workers.raster,
    }
}

/// Fewer workers where the frames in flight would not fit in memory, said unless `quiet`; an error
/// where not even one frame fits.
fn fit_workers(job: &mut batch::Job<'_>, quiet: bool, bar: &ProgressBar) -> Result<(), ExitCode> {
    match batch::fit_workers(job) {
        Ok(Some((threads, note))) => {
            job.threads = Some(threads);
            if !quiet {
                bar.suspend(|| stderr!("{note}"));
            }
            Ok(())
        }
        Ok(None) => Ok(()),
        Err(message) => {
            bar.finish_and_clear();
            Err(output_failed(&message))
        }
    }
}

/// What a finished render says: its JSON summary line, frames an older render left past the film, an
/// empty shard, what was written and skipped, and with `--perf` the time of each stage.
fn report(args: &Args, job: &batch::Job<'_>, stats: &batch::Stats, shard_text: &Option<String>) {
    let (quiet, json) = (args.quiet.quiet, args.log_format == LogFormat::Json);
    if json {
        summary_line(stats, shard_text, "done");
    }
    let past = batch::frames_past_the_film(job);
    if !past.is_empty() && !quiet {
        stderr!(
            "warning: {} in `{}` {} past this film's last frame {} (left by an older, longer render?): frames {}",
            plural(past.len(), "file"),
            job.pattern.as_str(),
            if past.len() == 1 { "is" } else { "are" },
            job.sheet.film.frames - 1,
            describe_frames(&past)
        );
    }
    if shard_text.is_some() && stats.frames + stats.skipped == 0 && !quiet {
        stderr!("shard {} has no frames to render", shard_text.as_deref().unwrap_or(""));
    }
    if !quiet && !json && !writes_stdout(args) {
        stderr!("{}", summary_text(stats, &args.output));
    }
    if args.perf {
        print_perf(stats);
    }
}

/// `rendered 3 frames (2 drawn, the others holding them), unchanged 237, in 0.05 s (60.0 frames/s, 2
/// threads) to out/f_####.png`: each part only when it says something.
fn summary_text(stats: &batch::Stats, output: &str) -> String {
    let mut text = format!("rendered {}", plural(stats.frames as usize, "frame"));
    if stats.drawn < stats.frames {
        text.push_str(&format!(" ({} drawn, the others holding them)", stats.drawn));
    }
    if stats.skipped > 0 {
        text.push_str(&format!(", unchanged {},", stats.skipped));
    }
    text.push_str(&format!(" in {:.2} s (", stats.elapsed.as_secs_f64()));
    if stats.frames > 0 {
        text.push_str(&format!("{:.1} frames/s, ", stats.frames_per_second()));
    }
    text.push_str(&format!("{}) to {output}", plural(stats.threads, "thread")));
    text
}

/// `--perf`: each stage's time per frame on one thread, and the process's peak memory.
fn print_perf(stats: &batch::Stats) {
    let per = |d: std::time::Duration, n: u32| d.as_secs_f64() * 1000.0 / f64::from(n.max(1));
    let s = stats.stages;
    stderr!(
        "keys of {}: {:.2} ms ({:.1} % of the render)",
        plural((stats.frames + stats.skipped) as usize, "frame"),
        s.keys.as_secs_f64() * 1000.0,
        100.0 * s.keys.as_secs_f64() / stats.elapsed.as_secs_f64().max(1e-9)
    );
    if stats.drawn > 0 {
        stderr!(
            "per frame drawn, one thread: evaluate {:.2} ms, raster {:.2} ms, encode {:.2} ms; per file written: write {:.2} ms",
            per(s.evaluate, stats.drawn),
            per(s.raster, stats.drawn),
            per(s.encode, stats.drawn),
            per(s.write, stats.frames)
        );
    }
    if let Some(peak) = batch::peak_memory() {
        stderr!("peak memory {:.1} MiB", peak as f64 / f64::from(1 << 20));
    }
}

/// The JSON log line of a frame written.
fn frame_line(w: &Written<'_>, shard: &Option<String>) {
    let line = serde_json::json!({
        "event": "frame",
        "frame": w.frame,
        "path": w.path.display().to_string(),
        "bytes": w.bytes,
        "key": w.key.to_string(),
        "drawn_as": w.drawn_as,
        "milliseconds": (w.elapsed.as_secs_f64() * 1000.0 * 1000.0).round() / 1000.0,
        "shard": shard,
    });
    LOG.line(format_args!("{line}"));
}

/// SIGINT and SIGTERM set `signal` (to the signal's number) so that no new frame starts (or `serve`
/// stops); a second one ends the process at once.
pub(super) fn watch_signals(signal: &Arc<AtomicUsize>) -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let again = Arc::new(AtomicBool::new(false));
    for sig in [SIGINT, SIGTERM] {
        signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, Arc::clone(&again))?;
        signal_hook::flag::register(sig, Arc::clone(&again))?;
        signal_hook::flag::register_usize(sig, Arc::clone(signal), sig as usize)?;
    }
    Ok(())
}

/// Reports an interrupted render (with its shard) and the command that finishes it; the exit status is
/// 128 + the signal (130 for SIGINT, 143 for SIGTERM), as shells report it.
fn interrupted(stats: &batch::Stats, signal: usize, json: bool, shard: Option<Shard>) -> ExitCode {
    let name = match signal as i32 {
        signal_hook::consts::SIGINT => "SIGINT",
        signal_hook::consts::SIGTERM => "SIGTERM",
        _ => "a signal",
    };
    let argv: Vec<String> = resume_argv(std::env::args().collect(), shard)
        .iter()
        .map(|a| shell_word(a))
        .collect();
    if json {
        summary_line(stats, &shard.map(|s| s.to_string()), "interrupted");
    }
    stderr!(
        "interrupted by {name}: {} written ({} unchanged); finish with:\n  {}",
        plural(stats.frames as usize, "frame"),
        stats.skipped,
        argv.join(" ")
    );
    ExitCode::from((128 + signal.min(127)) as u8)
}

/// The command that finishes an interrupted render: the same words (every render leaves the frames
/// already whole as they are) without `--force`, and `--shard` as it resolved (`--shard auto` reads a
/// scheduler the shell that runs this command may not be in).
fn resume_argv(mut argv: Vec<String>, shard: Option<Shard>) -> Vec<String> {
    if let Some(shard) = shard {
        let mut i = 0;
        while i < argv.len() {
            if argv[i] == "--shard" && i + 1 < argv.len() {
                argv[i + 1] = shard.to_string();
                i += 1;
            } else if argv[i].starts_with("--shard=") {
                argv[i] = format!("--shard={shard}");
            }
            i += 1;
        }
    }
    argv.retain(|a| a != "--force");
    argv
}

/// The final JSON log line.
fn summary_line(stats: &batch::Stats, shard: &Option<String>, event: &str) {
    let line = serde_json::json!({
        "event": event,
        "frames": stats.frames,
        "drawn": stats.drawn,
        "skipped": stats.skipped,
        "seconds": (stats.elapsed.as_secs_f64() * 1000.0).round() / 1000.0,
        "frames_per_second": (stats.frames_per_second() * 10.0).round() / 10.0,
        "threads": stats.threads,
        "shard": shard,
    });
    LOG.line(format_args!("{line}"));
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
