//! `inbetween preview`: the paper's ANIMATE display, the film looping in a GIF, APNG or video file.

use super::args::{Quiet, SceneFrames, Workers, parse_scale};
use super::scene::{EXIT_OUTPUT, EXIT_USAGE, open, plural, progress};
use inbetween::batch::{self, FrameSet};
use inbetween::export::{Preview, PreviewFormat};
use inbetween::model::Sheet;
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Loop the film at its frame rate in an animated GIF or APNG, or an MP4/MOV through ffmpeg (ANIMATE)
#[derive(clap::Args)]
#[command(
    after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 the preview could not be written.\n\n\
    Examples:\n  inbetween preview scenes/bouncing_ball.dope -o ball.gif --scale 0.5\n  \
    inbetween preview scenes/bouncing_ball.dope -o ball.apng\n  inbetween preview scenes/bouncing_ball.dope -o ball.mp4   # needs ffmpeg"
)]
pub struct Args {
    /// The preview file: `.gif`, `.apng` or `.png` (animated PNG), `.mp4` or `.mov` (through ffmpeg)
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    #[command(flatten)]
    scene: SceneFrames,
    /// Downscale by this factor, e.g. 0.5
    #[arg(long, value_name = "F", default_value_t = 1.0, value_parser = parse_scale)]
    scale: f64,
    #[command(flatten)]
    workers: Workers,
    #[command(flatten)]
    quiet: Quiet,
}

pub fn run(args: Args) -> ExitCode {
    let quiet = args.quiet.quiet;
    let (scene, frames) = match open(&args.scene, quiet, "") {
        Ok(opened) => opened,
        Err(code) => return code,
    };
    let count = frames.len();
    let bar = progress(count as u64, quiet);
    let start = std::time::Instant::now();
    let result = write(&scene.sheet, &args.output, &frames, args.scale, &args.workers, &bar);
    bar.finish_and_clear();
    match result {
        Ok(()) => {
            if !quiet {
                stderr!(
                    "wrote a preview of {} in {:.2} s to {}",
                    plural(count, "frame"),
                    start.elapsed().as_secs_f64(),
                    args.output.display()
                );
            }
            ExitCode::SUCCESS
        }
        Err((code, message)) => {
            stderr!("error: {message}");
            ExitCode::from(code)
        }
    }
}

/// Renders a preview file, downscaled by `scale`; errors as (exit code, message).
pub fn write(
    sheet: &Sheet,
    output: &Path,
    frames: &FrameSet,
    scale: f64,
    workers: &Workers,
    bar: &ProgressBar,
) -> Result<(), (u8, String)> {
    let format = PreviewFormat::from_path(output).map_err(|e| (EXIT_USAGE, e))?;
    let (w, h) = (
        ((f64::from(sheet.film.width) * scale).round() as u32).max(1),
        ((f64::from(sheet.film.height) * scale).round() as u32).max(1),
    );
    let first = frames.frames().first().copied().unwrap_or(0);
    let mut preview =
        Preview::create(format, output, (w, h), sheet, (first, frames.len() as u32)).map_err(|e| (EXIT_OUTPUT, e))?;
    for warning in preview.warnings() {
        stderr!("warning: {warning}");
    }
    let (threads, raster) = (workers.threads(), workers.raster);
    batch::preview(sheet, frames, scale, threads, raster, &mut preview, &|_| bar.inc(1))
        .map_err(|e| (EXIT_OUTPUT, e))?;
    preview.finish().map_err(|e| (EXIT_OUTPUT, e))
}
