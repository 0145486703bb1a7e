//! `inbetween sheet`: a contact sheet of numbered thumbnails.

use super::args::{Every, Quiet, SceneFrames, parse_scale};
use super::scene::{open, output_failed, plural, usage};
use inbetween::{export, paint};
use std::path::PathBuf;
use std::process::ExitCode;

/// Lay out thumbnails of frames with their numbers on one contact sheet
#[derive(clap::Args)]
#[command(
    after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 the image could not be written.\n\n\
    Example:\n  inbetween sheet scenes/bouncing_ball.dope --frames 0..60 --every 4 --columns 6 -o contact.png"
)]
pub struct Args {
    /// The PNG file to write
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    #[command(flatten)]
    scene: SceneFrames,
    #[command(flatten)]
    every: Every,
    /// Thumbnails per row
    #[arg(long, value_name = "N", default_value_t = 6, value_parser = clap::value_parser!(u32).range(1..=64))]
    columns: u32,
    /// Thumbnail size as a fraction of the frame
    #[arg(long, value_name = "F", default_value_t = 0.25, value_parser = parse_scale)]
    scale: f64,
    #[command(flatten)]
    quiet: Quiet,
}

pub fn run(args: Args) -> ExitCode {
    let (scene, frames) = match open(&args.scene, args.quiet.quiet, "") {
        Ok(opened) => opened,
        Err(code) => return code,
    };
    let list = args.every.of(&scene.sheet, &frames.frames(), None);
    if list.len() > 10_000 {
        return usage(&format!(
            "{} thumbnails are too many for one sheet; use --every",
            list.len()
        ));
    }
    let image = paint::contact_sheet(&scene.sheet, &list, args.columns, args.scale);
    match export::write_image(&args.output, &image) {
        Ok(()) => {
            if !args.quiet.quiet {
                stderr!(
                    "wrote a contact sheet of {} to {}",
                    plural(list.len(), "thumbnail"),
                    args.output.display()
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => output_failed(&e),
    }
}
