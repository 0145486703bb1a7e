//! `inbetween check`: parse and validate a scene without rendering.

use super::args::Scene;
use super::scene::{load, plural};
use std::process::ExitCode;

/// Parse and validate a scene without rendering; prints every diagnostic
#[derive(clap::Args)]
#[command(after_help = "Exit status: 0 the scene is valid (warnings allowed), 1 it has errors, 2 bad usage.")]
pub struct Args {
    #[command(flatten)]
    scene: Scene,
}

pub fn run(args: Args) -> ExitCode {
    let path = &args.scene.scene;
    let checked = match load(path, false, "") {
        Ok(c) => c,
        Err(code) => return code,
    };
    let sheet = checked.sheet.as_ref().expect("no errors means a sheet");
    let f = &sheet.film;
    println!(
        "{}: ok — \"{}\", {} x {} px, {} frames at {} fps, {}",
        path.display(),
        f.title,
        f.width,
        f.height,
        f.frames,
        f.rate,
        plural(sheet.cels.len(), "cel")
    );
    ExitCode::SUCCESS
}
