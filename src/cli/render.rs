//! `inbetween render`: frames of a scene to numbered PNG, EXR or SVG files.

use super::args::{Cels, Frames, Jobs, Quiet, Scene};
use super::scene::{load, output_failed, plural, progress, usage};
use clap::ValueEnum;
use inbetween::batch;
use inbetween::export::{self, FramePattern, PngCompression};
use inbetween::paint::Pass;
use std::process::ExitCode;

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
    quiet: Quiet,
    /// PNG encoder effort
    #[arg(long, value_enum, default_value_t = Compression::Fast)]
    png_compression: Compression,
    /// Print the time spent in each stage (evaluate, raster, encode, write)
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
    /// fdeflate, fastest (default)
    Fast,
    /// zlib level 6, adaptive filters
    Default,
    /// zlib level 9, smallest files
    Best,
}

pub fn run(args: Args) -> ExitCode {
    let output = &args.output;
    let pattern = match FramePattern::parse(output) {
        Ok(p) => p,
        Err(e) => return usage(&e.0),
    };
    if (args.layers || args.float) && pattern.format != export::Format::Exr {
        let flag = if args.layers { "--layers" } else { "--float" };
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
    let bar = progress(frames.len() as u64, quiet);
    let job = batch::Job {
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
        },
    };
    let result = batch::render(&job, &|_| bar.inc(1));
    bar.finish_and_clear();
    let stats = match result {
        Ok(stats) => stats,
        Err(e) => return output_failed(&e),
    };
    if !quiet {
        eprintln!(
            "wrote {} in {:.2} s ({:.1} frames/s, {} threads) to {}",
            plural(stats.frames as usize, "frame"),
            stats.elapsed.as_secs_f64(),
            stats.frames_per_second(),
            stats.threads,
            output
        );
    }
    if args.perf {
        let per = |d: std::time::Duration| d.as_secs_f64() * 1000.0 / f64::from(stats.frames);
        let s = stats.stages;
        eprintln!(
            "per frame, one thread: evaluate {:.2} ms, raster {:.2} ms, encode {:.2} ms, write {:.2} ms",
            per(s.evaluate),
            per(s.raster),
            per(s.encode),
            per(s.write)
        );
    }
    ExitCode::SUCCESS
}
