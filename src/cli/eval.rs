//! `inbetween eval`: one frame's evaluated geometry as JSON, or as an SVG file.

use super::args::Scene;
use super::scene::{EXIT_CLOSED, load, output_failed, usage};
use inbetween::{export, frame};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

/// Print a frame's evaluated geometry as JSON, or write it as SVG
#[derive(clap::Args)]
#[command(
    long_about = "Evaluate one frame and print its geometry as JSON (the default, or --json): every cel in \
        plane order with its fills' and strokes' points in frame pixels after the camera, and the skeleton \
        of skeleton-bound cels, and the frame's key. The schema is in README.md. With --svg FILE the frame is \
        written as SVG; with --key only the key is printed.",
    after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 the SVG could not be written.\n\n\
        Examples:\n  inbetween eval scenes/limb_smooth.dope --frame 7 --json > frame7.json\n  \
        inbetween eval scenes/limb_smooth.dope --frame 7 --svg frame7.svg --show-skeletons"
)]
pub struct Args {
    #[command(flatten)]
    scene: Scene,
    /// The frame to evaluate
    #[arg(long, value_name = "N")]
    frame: u32,
    /// Print the geometry as JSON on standard output: what eval does without --svg; with --svg, print
    /// it as well as writing the SVG
    #[arg(long)]
    json: bool,
    /// Print only the frame's key: the digest of what determines its file's bytes, as `render -o
    /// f_####.png` with the default options keys it (the JSON carries it as `key`)
    #[arg(long, conflicts_with_all = ["json", "svg"])]
    key: bool,
    /// Write the frame as an SVG file
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// Draw skeletons in the SVG (the JSON always lists them)
    #[arg(long, requires = "svg")]
    show_skeletons: bool,
}

pub fn run(args: Args) -> ExitCode {
    let scene = match load(&args.scene.scene, true, "") {
        Ok(scene) => scene,
        Err(code) => return code,
    };
    let sheet = &scene.sheet;
    let frame = args.frame;
    if frame >= sheet.film.frames {
        return usage(&format!(
            "frame {frame} is past the film, which has frames 0..{}",
            sheet.film.frames
        ));
    }
    let key = export::default_key(sheet, frame);
    if args.key {
        return match writeln!(std::io::stdout().lock(), "{key}") {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::from(EXIT_CLOSED),
            Err(e) => output_failed(&format!("cannot write the frame's key: {e}")),
            Ok(()) => ExitCode::SUCCESS,
        };
    }
    if args.json || args.svg.is_none() {
        let options = frame::Options {
            cull: false,
            skeletons: true,
            only: None,
            occlusion: true,
        };
        let geometry = frame::frame_with(sheet, frame, options);
        let mut stdout = std::io::BufWriter::new(std::io::stdout().lock());
        let written = export::write_frame_json(sheet, &geometry, Some(&key), &mut stdout).and_then(|()| stdout.flush());
        match written {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return ExitCode::from(EXIT_CLOSED),
            Err(e) => return output_failed(&format!("cannot write the frame's JSON: {e}")),
            Ok(()) => {}
        }
    }
    if let Some(path) = &args.svg {
        let options = frame::Options {
            cull: true,
            skeletons: args.show_skeletons,
            only: None,
            occlusion: true,
        };
        let geometry = frame::frame_with(sheet, frame, options);
        if let Err(e) = export::write_file_creating(path, export::frame_svg(sheet, &geometry).as_bytes()) {
            return output_failed(&e);
        }
    }
    ExitCode::SUCCESS
}
