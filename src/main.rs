//! The `inbetween` command line: argument parsing, printing and exit codes only.

use clap::{Parser, Subcommand, ValueEnum};
use codespan_reporting::term::termcolor::{ColorChoice, StandardStream};
use inbetween::export::{FramePattern, PngCompression};
use inbetween::raster::Pass;
use inbetween::{animate, batch, compose, diag, export, overview, verify};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit status for a scene with errors.
const EXIT_SCENE: u8 = 1;
/// Exit status for bad usage: arguments, unreadable scene file, unusable output pattern.
const EXIT_USAGE: u8 = 2;
/// Exit status when frames could not be written.
const EXIT_OUTPUT: u8 = 3;

#[derive(Parser)]
#[command(
    name = "inbetween",
    version,
    about = "Headless key-frame film renderer: dope sheet in, PNG sequence out",
    long_about = "Headless key-frame film renderer after Burtnyk & Wein (1976).\n\n\
        Write a dope sheet (a `.dope` text file: film header, drawings, cels of key frames, camera), then \
        `inbetween check` it and `inbetween render` it to a PNG sequence. The language is described in README.md.",
    after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 frames could not be written.\n\n\
        Examples:\n  inbetween check scenes/bouncing_ball.dope\n  \
        inbetween render scenes/bouncing_ball.dope -o out/ball_####.png\n  \
        inbetween render scenes/bouncing_ball.dope -o out/ball_%04d.png --frames 10..20 -j 2"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render frames of a scene to numbered image files
    #[command(
        after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 frames could not be written."
    )]
    Render {
        /// The scene file (.dope)
        scene: PathBuf,
        /// Output file pattern: `####` (one `#` per digit) or `%04d` is replaced by the zero-padded frame
        /// number, e.g. `out/shot_####.png`; `.png`, `.exr` (OpenEXR, linear, half floats, ZIP) or `.svg`
        /// (vector; the lines pass has hidden lines removed geometrically); folders are created
        #[arg(short, long, value_name = "PATTERN")]
        output: String,
        /// Frames to render: `10..20` (half-open, 10 to 19), `10..=20`, `10..`, `..20` or one frame `12`;
        /// default all
        #[arg(long, value_name = "RANGE", value_parser = parse_range)]
        frames: Option<FrameRange>,
        /// Worker threads (default: all cores); output is byte-identical for any count
        #[arg(short = 'j', long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
        jobs: Option<u16>,
        /// Print nothing but errors: no warnings, progress bar or summary
        #[arg(short, long)]
        quiet: bool,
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
        /// Render only these cels, e.g. `--cels arm,body`; the cels above them still hide them
        #[arg(long, value_name = "NAMES")]
        cels: Option<String>,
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
    },
    /// Render chosen frames and compare them with golden reference images
    #[command(
        long_about = "Render chosen frames of each scene and compare them with golden references \
            `GOLDEN/<scene>/<frame>.png` (4-digit frame numbers). Frames come from `--frames`, or from the \
            scene's own `verify` list, in which case any other golden of the scene is reported as stale. \
            Pixels are compared after un-premultiplying alpha; a failing frame writes expected | diff | actual \
            to `--diff-dir`.",
        after_help = "Exit status: 0 every frame passes, 1 a frame differs or a golden is missing or stale, \
            2 bad usage or a scene with errors.\n\nExamples:\n  inbetween verify scenes/*.dope --golden golden\n  \
            inbetween verify scenes/ball.dope --golden golden --frames 0,12..16 --report report.html --junit junit.xml\n  \
            inbetween verify scenes/*.dope --golden golden --update     # bless: write the references anew"
    )]
    Verify {
        /// The scene files (.dope)
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        /// The folder of golden references: `DIR/<scene>/<frame>.png`
        #[arg(long, value_name = "DIR")]
        golden: PathBuf,
        /// Frames to verify, e.g. `0,12,24` or `0..4,12` (default: the scene's `verify` frames)
        #[arg(long, value_name = "LIST", value_parser = parse_frame_list)]
        frames: Option<FrameList>,
        /// The largest per-channel difference (0-255) that still counts a pixel as equal
        #[arg(long, value_name = "N", default_value_t = 1)]
        tolerance: u8,
        /// How many pixels may differ beyond the tolerance: a count, or a percentage like `0.1%`
        #[arg(long, value_name = "N|P%", value_parser = verify::Allowance::parse, default_value = "0")]
        max_diff_pixels: verify::Allowance,
        /// Also pass frames whose structural similarity (SSIM, 1 = identical) is at least this
        #[arg(long, value_name = "MIN", value_parser = parse_unit)]
        ssim: Option<f64>,
        /// With --update, write new references as EXR (`FFFF.exr`, compared as linear-light floats);
        /// existing EXR goldens are always compared so
        #[arg(long)]
        exr: bool,
        /// For EXR goldens: the largest difference of a linear-light sample that still counts as equal
        #[arg(long, value_name = "E", default_value_t = 0.002, value_parser = parse_unit)]
        epsilon: f64,
        /// Write missing and differing references (and remove stale ones) instead of failing
        #[arg(long, env = "INBETWEEN_BLESS", value_parser = clap::builder::FalseyValueParser::new())]
        update: bool,
        /// Write a self-contained HTML report (expected | diff | actual for each failing frame)
        #[arg(long, value_name = "FILE")]
        report: Option<PathBuf>,
        /// Write a JUnit XML report, for CI systems that read it
        #[arg(long, value_name = "FILE")]
        junit: Option<PathBuf>,
        /// Where diff images of failing frames are written (`DIR/<scene>/<frame>.png`)
        #[arg(long, value_name = "DIR", default_value = "verify-diff")]
        diff_dir: PathBuf,
        /// Worker threads (default: all cores)
        #[arg(short = 'j', long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
        jobs: Option<u16>,
        /// Print only failures and the summary
        #[arg(short, long)]
        quiet: bool,
    },
    /// Print a frame's evaluated geometry as JSON, or write it as SVG
    #[command(
        long_about = "Evaluate one frame and print its geometry as JSON (the default, or --json): every cel in \
            plane order with its fills' and strokes' points in frame pixels after the camera, and the skeleton \
            of skeleton-bound cels. The schema is in README.md. With --svg FILE the frame is written as SVG.",
        after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 the SVG could not be written.\n\n\
            Examples:\n  inbetween eval scenes/limb_smooth.dope --frame 7 --json > frame7.json\n  \
            inbetween eval scenes/limb_smooth.dope --frame 7 --svg frame7.svg --show-skeletons"
    )]
    Eval {
        /// The scene file (.dope)
        scene: PathBuf,
        /// The frame to evaluate
        #[arg(long, value_name = "N")]
        frame: u32,
        /// Print the geometry as JSON on standard output (the default)
        #[arg(long)]
        json: bool,
        /// Write the frame as an SVG file
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// Draw skeletons in the SVG (the JSON always lists them)
        #[arg(long, requires = "svg")]
        show_skeletons: bool,
    },
    /// Superimpose many frames on one image, key and control frames strong and labelled (INBETWEEN)
    #[command(
        long_about = "The paper's INBETWEEN display as an image: the chosen frames superimposed, in-betweens in a \
            light tone, key frames and control frames drawn strong and labelled with their frame number. Skeleton \
            boundaries are hidden unless --boundaries.",
        after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 the image could not be written.\n\n\
            Example:\n  inbetween onion scenes/limb_smooth.dope --frames 0..33 --skeletons-only --trails -o onion.png"
    )]
    Onion {
        /// The scene file (.dope)
        scene: PathBuf,
        /// The PNG file to write
        #[arg(short, long, value_name = "FILE")]
        output: PathBuf,
        /// Frames to superimpose (default all), as for render
        #[arg(long, value_name = "RANGE", value_parser = parse_range)]
        frames: Option<FrameRange>,
        /// Only these cels, e.g. `arm,body`
        #[arg(long, value_name = "NAMES")]
        cels: Option<String>,
        /// Draw only the skeletons (stick figures) of bound cels
        #[arg(long)]
        skeletons_only: bool,
        /// Also draw skeleton boundaries
        #[arg(long)]
        boundaries: bool,
        /// Draw every Nth frame (key and control frames always)
        #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
        skip: u32,
        /// Shift each successive frame by DX,DY pixels, to untangle motion on the spot
        #[arg(long, value_name = "DX,DY", value_parser = parse_offset, allow_hyphen_values = true)]
        offset: Option<(f64, f64)>,
        /// Join successive positions of skeleton nodes (and stroke ends) with smooth paths
        #[arg(long)]
        trails: bool,
    },
    /// Loop the film at its frame rate in an animated GIF or APNG, or an MP4/MOV through ffmpeg (ANIMATE)
    #[command(
        after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 the preview could not be written.\n\n\
        Examples:\n  inbetween preview scenes/bouncing_ball.dope -o ball.gif --scale 0.5\n  \
        inbetween preview scenes/bouncing_ball.dope -o ball.apng\n  inbetween preview scenes/bouncing_ball.dope -o ball.mp4   # needs ffmpeg"
    )]
    Preview {
        /// The scene file (.dope)
        scene: PathBuf,
        /// The preview file: `.gif`, `.apng` or `.png` (animated PNG), `.mp4` or `.mov` (through ffmpeg)
        #[arg(short, long, value_name = "FILE")]
        output: PathBuf,
        /// Frames to play (default all), as for render
        #[arg(long, value_name = "RANGE", value_parser = parse_range)]
        frames: Option<FrameRange>,
        /// Downscale by this factor, e.g. 0.5
        #[arg(long, value_name = "F", default_value_t = 1.0, value_parser = parse_scale)]
        scale: f64,
        /// Worker threads (default: all cores)
        #[arg(short = 'j', long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
        jobs: Option<u16>,
        /// Print nothing but errors
        #[arg(short, long)]
        quiet: bool,
    },
    /// Lay out thumbnails of frames with their numbers on one contact sheet
    #[command(
        after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 the image could not be written.\n\n\
        Example:\n  inbetween sheet scenes/bouncing_ball.dope --frames 0..60 --every 4 --columns 6 -o contact.png"
    )]
    Sheet {
        /// The scene file (.dope)
        scene: PathBuf,
        /// The PNG file to write
        #[arg(short, long, value_name = "FILE")]
        output: PathBuf,
        /// Frames to show (default all), as for render
        #[arg(long, value_name = "RANGE", value_parser = parse_range)]
        frames: Option<FrameRange>,
        /// Show every Nth frame of the range
        #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
        every: u32,
        /// Thumbnails per row
        #[arg(long, value_name = "N", default_value_t = 6, value_parser = clap::value_parser!(u32).range(1..=64))]
        columns: u32,
        /// Thumbnail size as a fraction of the frame
        #[arg(long, value_name = "F", default_value_t = 0.25, value_parser = parse_scale)]
        scale: f64,
    },
    /// Re-render whenever the scene file changes, printing diagnostics instead of stopping on errors
    #[command(
        long_about = "Watch a scene file: render it once, then again each time it changes (checked four times a \
            second). Errors are printed and the last good output stays. An output ending in .gif, .apng, .mp4 or \
            .mov renders a preview; any other is a frame pattern as for render. Stop with Ctrl-C.",
        after_help = "Examples:\n  inbetween watch scenes/bouncing_ball.dope -o out/ball_####.png --frames 0..12\n  \
            inbetween watch scenes/bouncing_ball.dope -o ball.gif --scale 0.5"
    )]
    Watch {
        /// The scene file (.dope)
        scene: PathBuf,
        /// A frame pattern (`out/shot_####.png`) or a preview file (`.gif`, `.apng`, `.mp4`, `.mov`)
        #[arg(short, long, value_name = "PATTERN")]
        output: String,
        /// Frames to render (default all), as for render
        #[arg(long, value_name = "RANGE", value_parser = parse_range)]
        frames: Option<FrameRange>,
        /// Preview downscale factor
        #[arg(long, value_name = "F", default_value_t = 1.0, value_parser = parse_scale)]
        scale: f64,
        /// Worker threads (default: all cores)
        #[arg(short = 'j', long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
        jobs: Option<u16>,
        /// Stop after this many renders (for scripts and tests); default: watch until interrupted
        #[arg(long, value_name = "N")]
        exit_after: Option<u32>,
    },
    /// Parse and validate a scene without rendering; prints every diagnostic
    #[command(after_help = "Exit status: 0 the scene is valid (warnings allowed), 1 it has errors, 2 bad usage.")]
    Check {
        /// The scene file (.dope)
        scene: PathBuf,
    },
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

/// A frame range as written on the command line; open ends are filled from the film.
#[derive(Clone, Copy, Debug)]
struct FrameRange {
    start: Option<u32>,
    end: Option<u32>,
}

/// Frames listed on the command line, sorted, without repeats.
#[derive(Clone, Debug)]
struct FrameList(Vec<u32>);

fn parse_frame_list(text: &str) -> Result<FrameList, String> {
    let mut frames = Vec::new();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let r = parse_range(part)?;
        match (r.start, r.end) {
            (Some(a), Some(b)) if b > a && b - a <= 1_000_000 => frames.extend(a..b),
            (Some(_), Some(_)) => return Err(format!("`{part}` is an empty or too long range")),
            _ => return Err(format!("`{part}` needs both ends, like `0..12`")),
        }
    }
    if frames.is_empty() {
        return Err("no frames listed".into());
    }
    frames.sort_unstable();
    frames.dedup();
    Ok(FrameList(frames))
}

/// Cel names → indices into `Sheet::cels`, or a message naming the unknown one and the cels there are.
fn choose_cels(sheet: &inbetween::sheet::Sheet, names: &str) -> Result<Vec<usize>, String> {
    let mut chosen = Vec::new();
    for name in names.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        match sheet.cels.iter().position(|c| c.name == name) {
            Some(i) => chosen.push(i),
            None => {
                let known: Vec<String> = sheet.cels.iter().map(|c| format!("`{}`", c.name)).collect();
                return Err(format!(
                    "there is no cel named `{name}`; the cels are {}",
                    known.join(", ")
                ));
            }
        }
    }
    if chosen.is_empty() {
        return Err("--cels names no cel".into());
    }
    Ok(chosen)
}

fn parse_offset(text: &str) -> Result<(f64, f64), String> {
    let (a, b) = text
        .split_once(',')
        .ok_or_else(|| format!("`{text}` is not DX,DY like `6,0`"))?;
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && v.abs() <= 100_000.0)
    };
    match (num(a), num(b)) {
        (Some(x), Some(y)) => Ok((x, y)),
        _ => Err(format!("`{text}` is not DX,DY like `6,0`")),
    }
}

fn parse_scale(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v > 0.0 && v <= 4.0 => Ok(v),
        _ => Err(format!("`{text}` is not a scale factor more than 0 and at most 4")),
    }
}

/// A checked scene, or the exit code already decided (diagnostics printed).
fn sheet_of(scene: &PathBuf, quiet: bool) -> Result<inbetween::Checked, ExitCode> {
    let Some(checked) = load(scene) else {
        return Err(ExitCode::from(EXIT_USAGE));
    };
    print_diagnostics(&checked, quiet);
    if checked.sheet.is_none() {
        let errors = diag::error_count(&checked.diagnostics);
        eprintln!("{}: {}", scene.display(), plural(errors, "error"));
        return Err(ExitCode::from(EXIT_SCENE));
    }
    Ok(checked)
}

/// A command-line frame range resolved against the film.
fn resolve_range(range: Option<FrameRange>, total: u32) -> Result<std::ops::Range<u32>, String> {
    let range = range.unwrap_or(FrameRange { start: None, end: None });
    let (start, end) = (range.start.unwrap_or(0), range.end.unwrap_or(total));
    if start >= end {
        return Err(format!("the frame range {start}..{end} is empty"));
    }
    if end > total {
        return Err(format!(
            "the frame range {start}..{end} reaches past the film, which has frames 0..{total}"
        ));
    }
    Ok(start..end)
}

/// Writes one image (a sheet) as PNG, reporting a failure.
fn write_png(path: &std::path::Path, pixmap: &batch::Pixmap) -> ExitCode {
    match export::write_image(path, pixmap) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_OUTPUT)
        }
    }
}

/// Renders a preview file; errors as messages.
fn run_preview(
    sheet: &inbetween::sheet::Sheet,
    output: &std::path::Path,
    frames: std::ops::Range<u32>,
    scale: f64,
    jobs: Option<u16>,
    bar: &ProgressBar,
) -> Result<(), (u8, String)> {
    let format = animate::PreviewFormat::from_path(output).map_err(|e| (EXIT_USAGE, e))?;
    let out = export::create_stream(output).map_err(|e| (EXIT_OUTPUT, e.to_string()))?;
    let (w, h) = (
        ((f64::from(sheet.film.width) * scale).round() as u32).max(1),
        ((f64::from(sheet.film.height) * scale).round() as u32).max(1),
    );
    let mut preview = animate::Preview::start(format, out, output, w, h, sheet.film.rate, frames.len() as u32)
        .map_err(|e| (EXIT_OUTPUT, e))?;
    batch::preview(sheet, frames, scale, jobs.map(usize::from), &mut preview, &|_| {
        bar.inc(1)
    })
    .map_err(|e| (EXIT_OUTPUT, e))?;
    preview.finish().map_err(|e| (EXIT_OUTPUT, e))
}

fn parse_unit(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if (0.0..=1.0).contains(&v) => Ok(v),
        _ => Err(format!("`{text}` is not a number from 0 to 1")),
    }
}

fn parse_range(text: &str) -> Result<FrameRange, String> {
    let num = |s: &str| {
        s.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{s}` is not a frame number"))
    };
    let opt = |s: &str| {
        if s.trim().is_empty() {
            Ok(None)
        } else {
            num(s).map(Some)
        }
    };
    if let Some((a, b)) = text.split_once("..=") {
        let end = num(b)?.checked_add(1).ok_or("frame number too large")?;
        return Ok(FrameRange {
            start: opt(a)?,
            end: Some(end),
        });
    }
    if let Some((a, b)) = text.split_once("..") {
        return Ok(FrameRange {
            start: opt(a)?,
            end: opt(b)?,
        });
    }
    let n = num(text)?;
    Ok(FrameRange {
        start: Some(n),
        end: Some(n.checked_add(1).ok_or("frame number too large")?),
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Onion {
            scene,
            output,
            frames,
            cels,
            skeletons_only,
            boundaries,
            skip,
            offset,
            trails,
        } => {
            let checked = match sheet_of(&scene, false) {
                Ok(c) => c,
                Err(code) => return code,
            };
            let sheet = checked.sheet.as_ref().expect("checked");
            let range = match resolve_range(frames, sheet.film.frames) {
                Ok(r) => r,
                Err(e) => return usage(&e),
            };
            let chosen = match cels.as_deref().map(|names| choose_cels(sheet, names)).transpose() {
                Ok(c) => c,
                Err(e) => return usage(&e),
            };
            // Every Nth frame, and always the key and control frames of the cels shown.
            let keys: Vec<u32> = sheet
                .cels
                .iter()
                .enumerate()
                .filter(|(i, _)| chosen.as_ref().is_none_or(|c| c.contains(i)))
                .flat_map(|(_, c)| {
                    c.keys
                        .iter()
                        .map(|k| k.frame)
                        .chain(c.control.iter().flat_map(|ctl| ctl.keys.iter().map(|k| k.frame)))
                })
                .collect();
            let list: Vec<u32> = range
                .clone()
                .filter(|f| (f - range.start) % skip == 0 || keys.contains(f) || *f == range.end - 1)
                .collect();
            let options = overview::OnionOptions {
                frames: list,
                cels: chosen,
                skeletons_only,
                boundaries,
                offset: offset.map_or(glam::DVec2::ZERO, |(x, y)| glam::DVec2::new(x, y)),
                trails,
            };
            write_png(&output, &overview::onion(sheet, &options))
        }
        Command::Sheet {
            scene,
            output,
            frames,
            every,
            columns,
            scale,
        } => {
            let checked = match sheet_of(&scene, false) {
                Ok(c) => c,
                Err(code) => return code,
            };
            let sheet = checked.sheet.as_ref().expect("checked");
            let range = match resolve_range(frames, sheet.film.frames) {
                Ok(r) => r,
                Err(e) => return usage(&e),
            };
            let list: Vec<u32> = range.step_by(every as usize).collect();
            if list.len() > 10_000 {
                return usage(&format!(
                    "{} thumbnails are too many for one sheet; use --every",
                    list.len()
                ));
            }
            write_png(&output, &overview::contact_sheet(sheet, &list, columns, scale))
        }
        Command::Preview {
            scene,
            output,
            frames,
            scale,
            jobs,
            quiet,
        } => {
            let checked = match sheet_of(&scene, quiet) {
                Ok(c) => c,
                Err(code) => return code,
            };
            let sheet = checked.sheet.as_ref().expect("checked");
            let range = match resolve_range(frames, sheet.film.frames) {
                Ok(r) => r,
                Err(e) => return usage(&e),
            };
            let count = range.len();
            let bar = progress(count as u64, quiet);
            let start = std::time::Instant::now();
            let result = run_preview(sheet, &output, range, scale, jobs, &bar);
            bar.finish_and_clear();
            match result {
                Ok(()) => {
                    if !quiet {
                        eprintln!(
                            "wrote a preview of {} in {:.2} s to {}",
                            plural(count, "frame"),
                            start.elapsed().as_secs_f64(),
                            output.display()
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
        Command::Watch {
            scene,
            output,
            frames,
            scale,
            jobs,
            exit_after,
        } => watch(&scene, &output, frames, scale, jobs, exit_after),
        Command::Check { scene } => {
            let Some(checked) = load(&scene) else {
                return ExitCode::from(EXIT_USAGE);
            };
            print_diagnostics(&checked, false);
            let errors = diag::error_count(&checked.diagnostics);
            if errors > 0 {
                eprintln!("{}: {}", scene.display(), plural(errors, "error"));
                ExitCode::from(EXIT_SCENE)
            } else {
                let sheet = checked.sheet.as_ref().expect("no errors means a sheet");
                let f = &sheet.film;
                println!(
                    "{}: ok — \"{}\", {} x {} px, {} frames at {} fps, {}",
                    scene.display(),
                    f.title,
                    f.width,
                    f.height,
                    f.frames,
                    f.rate,
                    plural(sheet.cels.len(), "cel")
                );
                ExitCode::SUCCESS
            }
        }
        Command::Eval {
            scene,
            frame,
            json,
            svg,
            show_skeletons,
        } => {
            let Some(checked) = load(&scene) else {
                return ExitCode::from(EXIT_USAGE);
            };
            print_diagnostics(&checked, true);
            let Some(sheet) = checked.sheet.as_ref() else {
                let errors = diag::error_count(&checked.diagnostics);
                eprintln!("{}: {}", scene.display(), plural(errors, "error"));
                return ExitCode::from(EXIT_SCENE);
            };
            if frame >= sheet.film.frames {
                return usage(&format!(
                    "frame {frame} is past the film, which has frames 0..{}",
                    sheet.film.frames
                ));
            }
            if json || svg.is_none() {
                let geometry = compose::frame_with(
                    sheet,
                    frame,
                    compose::Options {
                        cull: false,
                        skeletons: true,
                        only: None,
                        occlusion: true,
                    },
                );
                print!("{}", export::frame_json(sheet, &geometry));
            }
            if let Some(path) = svg {
                let options = compose::Options {
                    cull: true,
                    skeletons: show_skeletons,
                    only: None,
                    occlusion: true,
                };
                let geometry = compose::frame_with(sheet, frame, options);
                if let Err(e) = export::write_file_creating(&path, export::frame_svg(sheet, &geometry).as_bytes()) {
                    eprintln!("error: {e}");
                    return ExitCode::from(EXIT_OUTPUT);
                }
            }
            ExitCode::SUCCESS
        }
        Command::Verify {
            scenes,
            golden,
            frames,
            tolerance,
            max_diff_pixels,
            ssim,
            update,
            report,
            junit,
            diff_dir,
            jobs,
            quiet,
            exr,
            epsilon,
        } => {
            let tolerance = verify::Tolerance {
                epsilon,
                channel: tolerance,
                max_diff_pixels,
                min_ssim: ssim,
            };
            let mut results = Vec::new();
            let mut scene_errors = 0;
            for scene in &scenes {
                let Some(checked) = load(scene) else {
                    scene_errors += 1;
                    continue;
                };
                print_diagnostics(&checked, true);
                let Some(sheet) = checked.sheet.as_ref() else {
                    let errors = diag::error_count(&checked.diagnostics);
                    eprintln!("{}: {}; not verified", scene.display(), plural(errors, "error"));
                    scene_errors += 1;
                    continue;
                };
                let name = scene
                    .file_stem()
                    .map_or_else(|| "scene".into(), |s| s.to_string_lossy().into_owned());
                let (list, from_scene) = match &frames {
                    Some(FrameList(list)) => (list.clone(), false),
                    None => (sheet.film.verify.clone(), true),
                };
                if list.is_empty() {
                    eprintln!(
                        "error: {} has no `verify` frames; add `verify 0 12` to its film header or pass --frames",
                        scene.display()
                    );
                    scene_errors += 1;
                    continue;
                }
                if let Some(bad) = list.iter().find(|&&f| f >= sheet.film.frames) {
                    eprintln!(
                        "error: frame {bad} is past the end of {}, which has frames 0..{}",
                        scene.display(),
                        sheet.film.frames
                    );
                    scene_errors += 1;
                    continue;
                }
                if !golden.join(&name).exists() && !update {
                    if let Some(similar) = verify::similar_folder(&golden, &name) {
                        eprintln!(
                            "note: {} has no folder `{name}`; was the scene called `{similar}`?",
                            golden.display()
                        );
                    }
                }
                let job = batch::VerifyJob {
                    sheet,
                    scene: &name,
                    frames: list,
                    frames_from_scene: from_scene,
                    golden: &golden,
                    diff_dir: &diff_dir,
                    tolerance,
                    update,
                    exr,
                    threads: jobs.map(usize::from),
                };
                match batch::verify(&job) {
                    Ok(scene_results) => {
                        for r in &scene_results {
                            if !quiet || !r.verdict.passed() {
                                println!("{}", verify::describe(r));
                            }
                        }
                        results.extend(scene_results);
                    }
                    Err(e) => {
                        eprintln!("error: {e}");
                        return ExitCode::from(EXIT_OUTPUT);
                    }
                }
            }
            for (path, text) in [
                (report.as_ref(), verify::html_report(&results)),
                (junit.as_ref(), verify::junit(&results)),
            ] {
                if let Some(path) = path {
                    if let Err(e) = export::write_file_creating(path, text.as_bytes()) {
                        eprintln!("error: {e}");
                        return ExitCode::from(EXIT_OUTPUT);
                    }
                }
            }
            println!("verify: {}", verify::summary(&results));
            if scene_errors > 0 {
                ExitCode::from(EXIT_USAGE)
            } else if results.iter().all(|r| r.verdict.passed()) {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(EXIT_SCENE)
            }
        }
        Command::Render {
            scene,
            output,
            frames,
            jobs,
            quiet,
            png_compression,
            perf,
            show_skeletons,
            pass,
            cels,
            no_occlusion,
            transparent,
            layers,
            float,
        } => {
            let pattern = match FramePattern::parse(&output) {
                Ok(p) => p,
                Err(e) => return usage(&e.0),
            };
            if (layers || float) && pattern.format != export::Format::Exr {
                let flag = if layers { "--layers" } else { "--float" };
                return usage(&format!(
                    "{flag} is for EXR output; name the output like `out/shot_####.exr`"
                ));
            }
            let Some(checked) = load(&scene) else {
                return ExitCode::from(EXIT_USAGE);
            };
            print_diagnostics(&checked, quiet);
            let Some(sheet) = checked.sheet.as_ref() else {
                let errors = diag::error_count(&checked.diagnostics);
                eprintln!("{}: {}; no frames written", scene.display(), plural(errors, "error"));
                return ExitCode::from(EXIT_SCENE);
            };
            let (start, end) = match resolve_range(frames, sheet.film.frames) {
                Ok(r) => (r.start, r.end),
                Err(e) => return usage(&e),
            };
            if end - start > 1 && !pattern.is_sequence() {
                return usage(&format!(
                    "`{output}` has no frame number placeholder, so {} frames would overwrite one file; \
                     use `####` or `%04d`, e.g. `out/shot_####.png`",
                    end - start
                ));
            }
            let chosen = match cels.as_deref().map(|names| choose_cels(sheet, names)).transpose() {
                Ok(c) => c,
                Err(message) => return usage(&message),
            };
            let bar = progress(u64::from(end - start), quiet);
            let job = batch::Job {
                sheet,
                frames: start..end,
                pattern: &pattern,
                compression: match png_compression {
                    Compression::Fast => PngCompression::Fast,
                    Compression::Default => PngCompression::Default,
                    Compression::Best => PngCompression::Best,
                },
                threads: jobs.map(usize::from),
                look: batch::Look {
                    pass: match pass {
                        PassArg::Composite => Pass::Composite,
                        PassArg::Lines => Pass::Lines,
                        PassArg::Surfaces => Pass::Surfaces,
                    },
                    cels: chosen,
                    no_occlusion,
                    transparent,
                    show_skeletons,
                    layers,
                    float,
                },
            };
            let result = batch::render(&job, &|_| bar.inc(1));
            bar.finish_and_clear();
            match result {
                Ok(stats) => {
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
                    if perf {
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
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(EXIT_OUTPUT)
                }
            }
        }
    }
}

/// The watch loop: render, then poll the scene file and render again on each change.
fn watch(
    scene: &PathBuf,
    output: &str,
    frames: Option<FrameRange>,
    scale: f64,
    jobs: Option<u16>,
    exit_after: Option<u32>,
) -> ExitCode {
    // `.png` is a frame pattern here (an animated PNG preview is written as `.apng`).
    let extension = std::path::Path::new(output)
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let is_preview = matches!(extension.as_deref(), Some("gif" | "apng" | "mp4" | "mov"));
    let pattern = if is_preview {
        None
    } else {
        match FramePattern::parse(output) {
            Ok(p) => Some(p),
            Err(e) => return usage(&e.0),
        }
    };
    let mut last: Option<Vec<u8>> = None;
    let mut renders = 0;
    eprintln!("watching {} (Ctrl-C to stop)", scene.display());
    loop {
        let text = std::fs::read(scene).ok();
        if text.is_some() && text != last {
            last = text;
            renders += 1;
            let stamp = std::time::Instant::now();
            match sheet_of(scene, false) {
                Err(_) => eprintln!("waiting for the scene to be fixed…"),
                Ok(checked) => {
                    let sheet = checked.sheet.as_ref().expect("checked");
                    match resolve_range(frames, sheet.film.frames) {
                        Err(e) => eprintln!("error: {e}"),
                        Ok(range) => {
                            let count = range.len();
                            let hidden = ProgressBar::hidden();
                            let outcome = match &pattern {
                                None => run_preview(sheet, std::path::Path::new(output), range, scale, jobs, &hidden)
                                    .map_err(|(_, m)| m),
                                Some(pattern) if count > 1 && !pattern.is_sequence() => {
                                    Err(format!("`{output}` has no frame number placeholder"))
                                }
                                Some(pattern) => {
                                    let job = batch::Job {
                                        sheet,
                                        frames: range,
                                        pattern,
                                        compression: PngCompression::Fast,
                                        threads: jobs.map(usize::from),
                                        look: batch::Look::default(),
                                    };
                                    batch::render(&job, &|_| {}).map(|_| ()).map_err(|e| e.to_string())
                                }
                            };
                            match outcome {
                                Ok(()) => eprintln!(
                                    "rendered {} in {:.2} s to {output}",
                                    plural(count, "frame"),
                                    stamp.elapsed().as_secs_f64()
                                ),
                                Err(e) => eprintln!("error: {e}"),
                            }
                        }
                    }
                }
            }
            if exit_after.is_some_and(|n| renders >= n) {
                return ExitCode::SUCCESS;
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(250));
    }
}

fn load(path: &PathBuf) -> Option<inbetween::Checked> {
    match std::fs::read_to_string(path) {
        Ok(text) => Some(inbetween::check(&path.display().to_string(), &text)),
        Err(e) => {
            eprintln!("error: cannot read `{}`: {e}", path.display());
            None
        }
    }
}

fn print_diagnostics(checked: &inbetween::Checked, quiet: bool) {
    let shown: Vec<diag::Diagnostic> = checked
        .diagnostics
        .iter()
        .filter(|d| !quiet || d.is_error())
        .cloned()
        .collect();
    if shown.is_empty() {
        return;
    }
    let choice = if std::io::stderr().is_terminal() {
        ColorChoice::Auto
    } else {
        ColorChoice::Never
    };
    let mut stderr = StandardStream::stderr(choice);
    checked.sources.emit(&mut stderr, &shown);
}

fn usage(message: &str) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(EXIT_USAGE)
}

fn progress(len: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} frames  {per_sec}  eta {eta}") {
        bar.set_style(style);
    }
    bar
}

fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}
