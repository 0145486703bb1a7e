//! `inbetween onion`: the paper's INBETWEEN display, frames superimposed on one image.

use super::args::{Cels, Every, Quiet, SceneFrames, parse_offset};
use super::scene::{open, output_failed, plural, usage};
use inbetween::{export, paint};
use std::path::PathBuf;
use std::process::ExitCode;

/// Superimpose many frames on one image, key and control frames strong and labelled (INBETWEEN)
#[derive(clap::Args)]
#[command(
    long_about = "The paper's INBETWEEN display as an image: the chosen frames superimposed, in-betweens in a \
        light tone, key frames and control frames drawn strong and labelled with their frame number. Skeleton \
        boundaries are hidden unless --boundaries.",
    after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 the image could not be written.\n\n\
        Example:\n  inbetween onion scenes/limb_smooth.dope --frames 0..33 --skeletons-only --trails -o onion.png"
)]
pub struct Args {
    /// The PNG file to write
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    #[command(flatten)]
    scene: SceneFrames,
    #[command(flatten)]
    cels: Cels,
    /// Draw only the skeletons (stick figures) of bound cels
    #[arg(long)]
    skeletons_only: bool,
    /// Also draw skeleton boundaries
    #[arg(long)]
    boundaries: bool,
    #[command(flatten)]
    every: Every,
    /// Shift each successive frame by DX,DY pixels, to untangle motion on the spot
    #[arg(long, value_name = "DX,DY", value_parser = parse_offset, allow_hyphen_values = true)]
    offset: Option<(f64, f64)>,
    /// Join successive positions of skeleton nodes (and stroke ends) with smooth paths
    #[arg(long)]
    trails: bool,
    /// Apply the film's camera (by default the display shows the cels' own motion, as the paper's
    /// INBETWEEN display does: a camera move would smear still artwork across the sheet)
    #[arg(long)]
    camera: bool,
    #[command(flatten)]
    quiet: Quiet,
}

pub fn run(args: Args) -> ExitCode {
    let quiet = args.quiet.quiet;
    let (mut scene, frames) = match open(&args.scene, quiet, "") {
        Ok(opened) => opened,
        Err(code) => return code,
    };
    if !args.camera {
        scene.sheet.camera = inbetween::model::Camera::default();
    }
    let (sheet, frames) = (&scene.sheet, frames.frames());
    let chosen = match args.cels.of(sheet) {
        Ok(c) => c,
        Err(e) => return usage(&e),
    };
    // Every Nth frame, and always the key and control frames of the cels shown.
    let list = args.every.of(sheet, &frames, chosen.as_deref());
    let options = paint::OnionOptions {
        frames: list,
        cels: chosen,
        skeletons_only: args.skeletons_only,
        boundaries: args.boundaries,
        offset: args.offset.map_or(glam::DVec2::ZERO, |(x, y)| glam::DVec2::new(x, y)),
        trails: args.trails,
    };
    let count = options.frames.len();
    match export::write_image(&args.output, &paint::onion(sheet, &options)) {
        Ok(()) => {
            if !quiet {
                stderr!(
                    "wrote an onion sheet of {} to {}",
                    plural(count, "frame"),
                    args.output.display()
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => output_failed(&e),
    }
}
