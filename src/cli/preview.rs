//! `inbetween preview`: the paper's ANIMATE display, the film looping in a GIF, APNG or video file.

use super::args::{Frames, Jobs, Quiet, Raster, Scene, parse_scale};
use super::scene::{EXIT_OUTPUT, EXIT_USAGE, load, plural, progress};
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
    #[command(flatten)]
    scene: Scene,
    /// The preview file: `.gif`, `.apng` or `.png` (animated PNG), `.mp4` or `.mov` (through ffmpeg)
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    #[command(flatten)]
    frames: Frames,
    /// Downscale by this factor, e.g. 0.5
    #[arg(long, value_name = "F", default_value_t = 1.0, value_parser = parse_scale)]
    scale: f64,
    #[command(flatten)]
    jobs: Jobs,
    #[command(flatten)]
    raster: Raster,
    #[command(flatten)]
    quiet: Quiet,
}

pub fn run(args: Args) -> ExitCode {
    let quiet = args.quiet.quiet;
    let checked = match load(&args.scene.scene, quiet, "") {
        Ok(c) => c,
        Err(code) => return code,
    };
    let sheet = checked.sheet.as_ref().expect("checked");
    let frames = match args.frames.of(sheet.film.frames) {
        Ok(f) => f,
        Err(e) => return super::scene::usage(&e),
    };
    let count = frames.len();
    let bar = progress(count as u64, quiet);
    let start = std::time::Instant::now();
    let result = write(
        sheet,
        &args.output,
        &frames,
        (args.scale, args.raster.backend()),
        args.jobs.threads(),
        &bar,
    );
    bar.finish_and_clear();
    match result {
        Ok(()) => {
            if !quiet {
                eprintln!(
                    "wrote a preview of {} in {:.2} s to {}",
                    plural(count, "frame"),
                    start.elapsed().as_secs_f64(),
                    args.output.display()
                );
            }
            ExitCode::SUCCESS
        }
        Err((code, message)) => {
            eprintln!("error: {message}");
            ExitCode::from(code)
        }
    }
}

/// Renders a preview file; errors as (exit code, message).
pub fn write(
    sheet: &Sheet,
    output: &Path,
    frames: &FrameSet,
    (scale, raster): (f64, inbetween::paint::Raster),
    threads: Option<usize>,
    bar: &ProgressBar,
) -> Result<(), (u8, String)> {
    let format = PreviewFormat::from_path(output).map_err(|e| (EXIT_USAGE, e))?;
    let (w, h) = (
        ((f64::from(sheet.film.width) * scale).round() as u32).max(1),
        ((f64::from(sheet.film.height) * scale).round() as u32).max(1),
    );
    let mut preview =
        Preview::create(format, output, w, h, sheet.film.rate, frames.len() as u32).map_err(|e| (EXIT_OUTPUT, e))?;
    batch::preview(sheet, frames, scale, threads, raster, &mut preview, &|_| bar.inc(1))
        .map_err(|e| (EXIT_OUTPUT, e))?;
    preview.finish().map_err(|e| (EXIT_OUTPUT, e))
}
