//! `inbetween watch`: render, then render again whenever a file of the scene changes.

use super::args::{Frames, Quiet, Scene, Workers, parse_scale};
use super::scene::{Loaded, load, output_failed, plural, usage};
use inbetween::batch;
use inbetween::export::{FramePattern, PngCompression, PreviewFormat};
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Re-render whenever the scene file changes, printing diagnostics instead of stopping on errors
#[derive(clap::Args)]
#[command(
    long_about = "Watch a scene file: render it once, then again each time it changes (checked four times a \
        second). Errors are printed and the last good output stays. An output ending in .gif, .apng, .mp4 or \
        .mov renders a preview; any other is a frame pattern as for render. Stop with Ctrl-C.",
    after_help = "Examples:\n  inbetween watch scenes/bouncing_ball.dope -o out/ball_####.png --frames 0..12\n  \
        inbetween watch scenes/bouncing_ball.dope -o ball.gif --scale 0.5"
)]
pub struct Args {
    #[command(flatten)]
    scene: Scene,
    /// A frame pattern (`out/shot_####.png`) or a preview file (`.gif`, `.apng`, `.mp4`, `.mov`)
    #[arg(short, long, value_name = "PATTERN")]
    output: String,
    #[command(flatten)]
    frames: Frames,
    /// Preview downscale factor
    #[arg(long, value_name = "F", default_value_t = 1.0, value_parser = parse_scale)]
    scale: f64,
    #[command(flatten)]
    workers: Workers,
    /// Stop after this many builds, good or not (for scripts and tests), with the exit status of the
    /// last one; default: watch until interrupted
    #[arg(long, value_name = "N")]
    exit_after: Option<u32>,
    #[command(flatten)]
    quiet: Quiet,
}

/// The contents of the files a scene was read from, to tell when one changes.
pub(super) fn snapshot(files: &[PathBuf]) -> Vec<Option<Vec<u8>>> {
    files.iter().map(|f| std::fs::read(f).ok()).collect()
}

/// The files once they have stopped changing: an editor that saves in place truncates the file and
/// then writes it, and a build of the empty file between the two would report errors that are not
/// there. Waits until two snapshots 50 ms apart agree, for at most a second (a file that never stops
/// changing is built as it is).
fn settled(files: &[PathBuf], mut now: Vec<Option<Vec<u8>>>) -> Vec<Option<Vec<u8>>> {
    for _ in 0..20 {
        std::thread::sleep(std::time::Duration::from_millis(50));
        let again = snapshot(files);
        if again == now {
            break;
        }
        now = again;
    }
    now
}

pub fn run(args: Args) -> ExitCode {
    let scene = &args.scene.scene;
    let output = args.output.as_str();
    // `.png` is a frame pattern here (an animated PNG preview is written as `.apng`).
    let pattern = if PreviewFormat::names_preview(output) {
        None
    } else {
        match FramePattern::parse(output) {
            Ok(p) => Some(p),
            Err(e) => return usage(&e.0),
        }
    };
    // The files the last check read (the scene until it has been read), and what they held.
    let mut files = vec![scene.clone()];
    let mut last: Option<Vec<Option<Vec<u8>>>> = None;
    let mut renders = 0;
    // A scene that is not there to begin with is a mistake in the command, as for every other command.
    if let Err(e) = std::fs::metadata(scene) {
        return usage(&format!("cannot read `{}`: {e}", scene.display()));
    }
    // The exit status of the last build, for `--exit-after`.
    let mut status: ExitCode;
    let quiet = args.quiet.quiet;
    if !quiet {
        stderr!("watching {} (Ctrl-C to stop)", scene.display());
    }
    loop {
        let mut now = snapshot(&files);
        if now[0].is_some() && Some(&now) != last.as_ref() {
            now = settled(&files, now);
            last = Some(now);
            renders += 1;
            let stamp = Instant::now();
            match load(scene, quiet, "") {
                Err(code) => {
                    status = code;
                    if !quiet {
                        stderr!("waiting for the scene to be fixed…");
                    }
                }
                Ok(loaded) => {
                    if loaded.files != files {
                        files = loaded.files.clone();
                        last = Some(snapshot(&files));
                    }
                    status = build(&args, pattern.as_ref(), &loaded, stamp);
                }
            }
            if args.exit_after.is_some_and(|n| renders >= n) {
                return status;
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(250));
    }
}

/// One build of a scene that checked: its frames or its preview written, and said with the time since
/// `stamp`; its exit status.
fn build(args: &Args, pattern: Option<&FramePattern>, scene: &Loaded, stamp: Instant) -> ExitCode {
    let frames = match scene.frames(&args.frames) {
        Ok(frames) => frames,
        Err(code) => return code,
    };
    let (sheet, count, output) = (&scene.sheet, frames.len(), args.output.as_str());
    let outcome = match pattern {
        None => super::preview::write(
            sheet,
            Path::new(output),
            &frames,
            args.scale,
            &args.workers,
            &ProgressBar::hidden(),
        )
        .map(|()| None)
        .map_err(|(_, m)| m),
        Some(pattern) if count > 1 && !pattern.is_sequence() => {
            Err(format!("`{output}` has no frame number placeholder"))
        }
        Some(pattern) => {
            let job = batch::Job {
                sheet,
                frames,
                pattern,
                compression: PngCompression::Fast,
                threads: args.workers.threads(),
                look: batch::Look {
                    raster: args.workers.raster,
                    ..Default::default()
                },
                // The manifest beside the frames keeps each frame's key: a rebuild draws only the
                // frames whose key changed (and any file someone else changed).
                farm: batch::Farm {
                    manifest: true,
                    ..Default::default()
                },
            };
            batch::render(&job, &|_| {})
                .map(|stats| Some(stats.skipped))
                .map_err(|e| e.to_string())
        }
    };
    match outcome {
        Ok(unchanged) => {
            if !args.quiet.quiet {
                let unchanged = unchanged.unwrap_or(0) as usize;
                let kept = match unchanged {
                    0 => String::new(),
                    n => format!(", unchanged {n},"),
                };
                stderr!(
                    "rendered {}{kept} in {:.2} s to {output}",
                    plural(count - unchanged, "frame"),
                    stamp.elapsed().as_secs_f64()
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => output_failed(&e),
    }
}
