//! `inbetween verify`: chosen frames against golden references, with HTML and JUnit reports.

use super::args::{Deny, Quiet, Scenes, Workers, parse_unit};
use super::scene::{EXIT_SCENE, EXIT_USAGE, Log, load, output_failed, usage};
use inbetween::batch::{self, FrameSet, FrameSpec, Shard, ShardSpec, VerifyJob};
use inbetween::model::Sheet;
use inbetween::verify::FrameResult;
use inbetween::{export, verify};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Render chosen frames and compare them with golden reference images
#[derive(clap::Args)]
#[command(
    long_about = "Render chosen frames of each scene and compare them with golden references \
        `GOLDEN/<scene>/<frame>.png` (4-digit frame numbers). Frames come from `--frames`, or from the \
        scene's own `verify` list, in which case any other golden of the scene is reported as stale. \
        Pixels are compared after un-premultiplying alpha; a failing frame writes expected | diff | actual \
        to `--diff-dir`. `--update` also records each golden's frame key in `GOLDEN/<scene>/keys.json`, \
        so that a failing frame is reported as a scene change (its key differs: re-bless if intended) or a \
        renderer change (the same key, other pixels: a regression).",
    after_help = "Exit status: 0 every frame passes, 1 a frame differs or a golden is missing or stale (or a \
        scene has warnings, with --deny-warnings), \
        2 bad usage, a scene with errors or a glob that matches none.\n\nExamples:\n  inbetween verify scenes/*.dope --golden golden\n  \
        inbetween verify scenes/ball.dope --golden golden --frames 0,12..16 --report report.html --junit junit.xml\n  \
        inbetween verify scenes/*.dope --golden golden --update     # bless: write the references anew\n  \
        inbetween verify scenes/*.dope --golden golden --list-changed  # frames whose inputs changed"
)]
pub struct Args {
    #[command(flatten)]
    scenes: Scenes,
    /// The folder of golden references: `DIR/<scene>/<frame>.png`
    #[arg(long, value_name = "DIR")]
    golden: PathBuf,
    /// Frames to verify, e.g. `0,12,24` or `0..4,12`, as for render (default: the scene's `verify` frames)
    #[arg(long, value_name = "FRAMES")]
    frames: Option<FrameSpec>,
    /// Verify only shard I of N of the frames (`I/N`, 0-based), or `auto` from a Slurm job array or
    /// Kubernetes Indexed Job (see docs/farm.md)
    #[arg(long, value_name = "I/N|auto")]
    shard: Option<ShardSpec>,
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
    /// Print the frames whose inputs changed since the goldens were blessed (their key is not the one
    /// recorded in `GOLDEN/<scene>/keys.json`, or none is), one line per scene: the scene and its
    /// frames as `--frames` takes them; nothing is rendered or judged
    #[arg(long, conflicts_with_all = ["update", "report", "junit"])]
    list_changed: bool,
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
    #[command(flatten)]
    workers: Workers,
    #[command(flatten)]
    quiet: Quiet,
    #[command(flatten)]
    deny: Deny,
}

/// The results and the summary, on standard output; a reader that closes it ends them, not the run.
static LOG: Log = Log::new();

pub fn run(args: Args) -> ExitCode {
    let shard = match args.shard.map(ShardSpec::resolve_from_env).transpose() {
        Ok(s) => s,
        Err(e) => return usage(&e),
    };
    super::scene::deny_warnings(&args.deny);
    let mut scene_errors = 0;
    let mut scenes = Vec::new();
    for file in args.scenes.files() {
        match file {
            Ok(path) => scenes.push(path),
            Err(no_match) => {
                stderr!("error: {}", no_match.message);
                scene_errors += 1;
            }
        }
    }
    let clashes = clashes(&scenes, &args.golden);
    let mut results = Vec::new();
    for scene in &scenes {
        match verify_scene(&args, scene, shard, &clashes) {
            Ok(scene_results) => results.extend(scene_results),
            Err(Failed::Scene) => scene_errors += 1,
            Err(Failed::Output(code)) => return code,
        }
    }
    for (path, text) in [
        (args.report.as_ref(), verify::html_report(&results)),
        (args.junit.as_ref(), verify::junit(&results)),
    ] {
        if let Some(path) = path
            && let Err(e) = export::write_file_creating(path, text.as_bytes())
        {
            return output_failed(&e);
        }
    }
    if !args.quiet.quiet && !args.list_changed {
        LOG.line(format_args!("verify: {}", verify::summary(&results)));
    }
    // A scene refused only for its warnings (--deny-warnings) fails the run as a differing frame does.
    let denied = super::scene::denied();
    if scene_errors > denied {
        ExitCode::from(EXIT_USAGE)
    } else if denied == 0 && results.iter().all(|r| r.verdict.passed()) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_SCENE)
    }
}

/// The name goldens are kept under: the scene's file name without its extension.
fn name_of(scene: &Path) -> String {
    scene
        .file_stem()
        .map_or_else(|| "scene".into(), |s| s.to_string_lossy().into_owned())
}

/// The names of scenes that share their name with another scene (said): goldens are keyed by the
/// scene's file name, so two of one name would share a folder, and `--update` would write one's
/// references over the other's.
fn clashes(scenes: &[PathBuf], golden: &Path) -> BTreeSet<String> {
    let mut clashes = BTreeSet::new();
    for (i, a) in scenes.iter().enumerate() {
        if let Some(b) = scenes[..i].iter().find(|b| name_of(b) == name_of(a) && *b != a) {
            stderr!(
                "error: `{}` and `{}` both verify against `{}`; verify them in separate runs with separate \
                 --golden folders, or rename one",
                b.display(),
                a.display(),
                golden.join(name_of(a)).display()
            );
            clashes.insert(name_of(a));
        }
    }
    clashes
}

/// Why a scene gave no results.
enum Failed {
    /// The scene could not be verified (said): the run fails as bad usage, after the other scenes.
    Scene,
    /// A file could not be written (said): the run stops.
    Output(ExitCode),
}

/// One scene's frames verified, each result printed as it is judged (only failures when quiet); none
/// for a shard with none of its frames.
fn verify_scene(
    args: &Args,
    scene: &Path,
    shard: Option<Shard>,
    clashes: &BTreeSet<String>,
) -> Result<Vec<FrameResult>, Failed> {
    let name = name_of(scene);
    if clashes.contains(&name) {
        return Err(Failed::Scene);
    }
    let Ok(loaded) = load(scene, true, "; not verified") else {
        return Err(Failed::Scene);
    };
    let sheet = &loaded.sheet;
    let Some((list, from_scene)) = frames(args, scene, sheet, shard)? else {
        return Ok(Vec::new());
    };
    if !args.golden.join(&name).exists()
        && !args.update
        && let Some(similar) = verify::similar_folder(&args.golden, &name)
    {
        stderr!(
            "note: {} has no folder `{name}`; was the scene called `{similar}`?",
            args.golden.display()
        );
    }
    let job = VerifyJob {
        sheet,
        scene: &name,
        frames: list,
        frames_from_scene: from_scene && shard.is_none(),
        golden: &args.golden,
        diff_dir: &args.diff_dir,
        tolerance: verify::Tolerance {
            epsilon: args.epsilon,
            channel: args.tolerance,
            max_diff_pixels: args.max_diff_pixels,
            min_ssim: args.ssim,
        },
        update: args.update,
        exr: args.exr,
        threads: args.workers.threads(),
        raster: args.workers.raster,
    };
    if args.list_changed {
        let changed = batch::changed_since_goldens(&job).map_err(|e| Failed::Output(output_failed(&e)))?;
        if !changed.is_empty() {
            let frames: Vec<String> = changed.iter().map(u32::to_string).collect();
            LOG.line(format_args!("{} {}", scene.display(), frames.join(",")));
        }
        return Ok(Vec::new());
    }
    let results = batch::verify(&job).map_err(|e| Failed::Output(output_failed(&e)))?;
    for r in &results {
        if !args.quiet.quiet || !r.verdict.passed() {
            LOG.line(format_args!("{}", verify::describe(r)));
        }
    }
    Ok(results)
}

/// The frames of a scene to verify, and whether they are the scene's own `verify` list; `None` for a
/// shard with none of them.
fn frames(args: &Args, scene: &Path, sheet: &Sheet, shard: Option<Shard>) -> Result<Option<(Vec<u32>, bool)>, Failed> {
    let (set, from_scene) = match &args.frames {
        Some(spec) => match spec.resolve(sheet.film.frames) {
            Ok(set) => (set, false),
            Err(e) => {
                stderr!("error: {}: {e}", scene.display());
                return Err(Failed::Scene);
            }
        },
        None => (FrameSet::List(sheet.film.verify.clone()), true),
    };
    let set = match shard {
        Some(s) => set.shard(s),
        None => set,
    };
    let list = set.frames();
    if list.is_empty() && shard.is_some() {
        return Ok(None);
    }
    if list.is_empty() {
        stderr!(
            "error: {} has no `verify` frames; add `verify 0 12` to its film header or pass --frames",
            scene.display()
        );
        return Err(Failed::Scene);
    }
    if let Some(bad) = set.past(sheet.film.frames) {
        stderr!(
            "error: frame {bad} is past the end of {}, which has frames 0..{}",
            scene.display(),
            sheet.film.frames
        );
        return Err(Failed::Scene);
    }
    Ok(Some((list, from_scene)))
}
