//! `inbetween sheet`: a contact sheet of numbered thumbnails, or (`--xsheet`) the exposure sheet.

use super::args::{Every, Quiet, SceneFrames, parse_scale};
use super::scene::{open, output_failed, plural, usage};
use inbetween::{export, paint};
use std::path::PathBuf;
use std::process::ExitCode;

/// Lay out thumbnails of frames with their numbers on one contact sheet
#[derive(clap::Args)]
#[command(
    after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 the image could not be written.\n\n\
    Examples:\n  inbetween sheet scenes/bouncing_ball.dope --frames 0..60 --every 4 --columns 6 -o contact.png\n  \
    inbetween sheet scenes/lipsync.dope --xsheet -o xsheet.png"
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
    /// Draw the exposure sheet instead: a row per frame with the dialogue's waveform, each lip-synced
    /// cel's phoneme and each cel's drawing at its keys
    #[arg(long, conflicts_with_all = ["every", "columns", "scale"])]
    xsheet: bool,
    #[command(flatten)]
    quiet: Quiet,
}

pub fn run(args: Args) -> ExitCode {
    let (scene, frames) = match open(&args.scene, args.quiet.quiet, "") {
        Ok(opened) => opened,
        Err(code) => return code,
    };
    if args.xsheet {
        let list = frames.frames();
        if list.len() > paint::XSHEET_MAX_FRAMES {
            return usage(&format!(
                "{} frames are too many for one exposure sheet (at most {}); pick some with --frames",
                list.len(),
                paint::XSHEET_MAX_FRAMES
            ));
        }
        let image = paint::exposure_sheet(&scene.sheet, &list);
        let written = export::write_image(&args.output, &image);
        return said(
            &args,
            written,
            &format!("an exposure sheet of {}", plural(list.len(), "frame")),
        );
    }
    let list = args.every.of(&scene.sheet, &frames.frames(), None);
    if list.len() > 10_000 {
        return usage(&format!(
            "{} thumbnails are too many for one sheet; use --every",
            list.len()
        ));
    }
    let image = paint::contact_sheet(&scene.sheet, &list, args.columns, args.scale);
    let written = export::write_image(&args.output, &image);
    said(
        &args,
        written,
        &format!("a contact sheet of {}", plural(list.len(), "thumbnail")),
    )
}

/// Says that the image (`what` it is) was written, or why it could not be.
fn said(args: &Args, written: Result<(), export::ExportError>, what: &str) -> ExitCode {
    match written {
        Ok(()) => {
            if !args.quiet.quiet {
                stderr!("wrote {what} to {}", args.output.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => output_failed(&e),
    }
}
