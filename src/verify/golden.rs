//! Golden references on disk: where they are, which are stale, and the one flow that reads a frame's
//! golden (PNG, compared as 8-bit straight RGBA, or EXR, compared as linear-light floats), judges the
//! rendered frame against it, and writes diff images or, with `update`, the golden anew.

use super::judge::{Linear, Tolerance, Verdict, diff_image, judge, judge_linear, straight};
use super::{Change, FrameResult, png_bytes};
use crate::diag::edit_distance;
use crate::export::manifest::GoldenKeys;
use crate::export::{self, ExportError, ExrLayer, FrameKey, OUTPUT_VERSION};
use crate::model::Sheet;
use image::RgbaImage;
use std::path::{Path, PathBuf};
use tiny_skia::Pixmap;

/// What `verify` checks: frames of one scene against a golden folder.
#[derive(Debug, Clone)]
pub struct VerifyJob<'a> {
    pub sheet: &'a Sheet,
    /// The scene's name: its goldens are `golden/<scene>/<frame>.png`.
    pub scene: &'a str,
    pub frames: Vec<u32>,
    /// The frames are the scene's own `verify` list, so any other golden of the scene is stale.
    pub frames_from_scene: bool,
    pub golden: &'a Path,
    /// Where diff images of failing frames go (`<diff_dir>/<scene>/<frame>.png`).
    pub diff_dir: &'a Path,
    pub tolerance: Tolerance,
    /// Write missing and differing goldens (and remove stale ones) instead of failing.
    pub update: bool,
    /// New references are EXR files (compared as floats) instead of PNG.
    pub exr: bool,
    pub threads: Option<usize>,
    /// Which rasteriser draws the frames (the goldens are vello's, the default).
    pub raster: crate::paint::Raster,
}

/// A frame in the form its golden is compared in.
enum Picture {
    Straight(RgbaImage),
    Linear(Linear),
}

impl Picture {
    fn image(&self) -> RgbaImage {
        match self {
            Picture::Straight(img) => img.clone(),
            Picture::Linear(l) => l.to_image(),
        }
    }
}

/// Why frame `frame`, whose key is `key` now, may differ from its golden, from the keys the goldens
/// were blessed with: `None` without keys, without this frame's, or with keys of another rasteriser
/// (`raster`, by its word).
pub fn change_of(recorded: Option<&GoldenKeys>, raster: &str, frame: u32, key: FrameKey) -> Option<Change> {
    let recorded = recorded.filter(|r| r.raster == raster)?;
    if recorded.output != OUTPUT_VERSION {
        return Some(Change::Output { was: recorded.output });
    }
    let was = recorded.frames.get(&frame)?;
    Some(if *was == key { Change::Renderer } else { Change::Scene })
}

/// Judges one rendered frame against its golden; `change` says why it would differ (see
/// [`change_of`]). An existing PNG golden wins, then an EXR one; a new reference takes the job's
/// format.
pub fn check_frame(
    job: &VerifyJob<'_>,
    frame: u32,
    change: Option<Change>,
    pixmap: &Pixmap,
) -> Result<FrameResult, ExportError> {
    let png_golden = golden_path(job.golden, job.scene, frame);
    let exr_golden = golden_exr_path(job.golden, job.scene, frame);
    let exr = !png_golden.exists() && (exr_golden.exists() || job.exr);
    let golden = if exr { exr_golden } else { png_golden };
    let actual = if exr {
        Picture::Linear(Linear::from_pixmap(pixmap))
    } else {
        Picture::Straight(straight(pixmap))
    };
    let result = |verdict: Verdict, images| FrameResult {
        scene: job.scene.to_string(),
        frame: Some(frame),
        golden: golden.clone(),
        change: match verdict {
            Verdict::Fail { .. } | Verdict::SizeChanged { .. } | Verdict::Updated { was: Some(_) } => change,
            _ => None,
        },
        verdict,
        images,
    };
    let write = || -> Result<(), ExportError> {
        let bytes = match &actual {
            Picture::Straight(img) => png_bytes(img),
            Picture::Linear(_) => {
                let layers = [ExrLayer::of("", pixmap)];
                export::encode_exr(&layers, job.sheet.film.rate, frame, false)
                    .map_err(|message| ExportError::new(&golden, message))?
            }
        };
        export::write_file_creating(&golden, &bytes)
    };
    let expected = match read(&golden, exr) {
        Ok(Some(expected)) => expected,
        Ok(None) if !job.update => return Ok(result(Verdict::Missing, None)),
        Err(e) if !job.update => return Ok(result(Verdict::Unreadable(e), None)),
        Ok(None) | Err(_) => {
            write()?;
            return Ok(result(Verdict::Updated { was: None }, None));
        }
    };
    let verdict = match (&expected, &actual) {
        (Picture::Straight(e), Picture::Straight(a)) => judge(e, a, &job.tolerance),
        (Picture::Linear(e), Picture::Linear(a)) => judge_linear(e, a, &job.tolerance),
        _ => unreachable!("a golden is read in the form the frame is compared in"),
    };
    // A diff image left by an earlier failure of a frame that now passes would only mislead.
    let clear_diff = || -> Result<(), ExportError> {
        let diff = job.diff_dir.join(job.scene).join(format!("{frame:04}.png"));
        if diff.is_file() {
            export::remove_file(&diff)?;
        }
        Ok(())
    };
    if job.update && !verdict.passed() {
        clear_diff()?;
        let was = match verdict {
            Verdict::Fail { difference, .. } => Some(difference),
            _ => None,
        };
        write()?;
        return Ok(result(Verdict::Updated { was }, None));
    }
    match verdict {
        Verdict::Fail { difference, ssim, .. } => {
            let (e, a) = (expected.image(), actual.image());
            // EXR goldens are judged in floats; their diff marks every 8-bit change.
            let channel = if exr { 0 } else { job.tolerance.channel };
            let diff = job.diff_dir.join(job.scene).join(format!("{frame:04}.png"));
            let diff_png = png_bytes(&diff_image(&e, &a, channel));
            export::write_file_creating(&diff, &diff_png)?;
            let images = [png_bytes(&e), diff_png, png_bytes(&a)];
            Ok(result(Verdict::Fail { difference, ssim, diff }, Some(images)))
        }
        other => {
            clear_diff()?;
            Ok(result(other, None))
        }
    }
}

/// A golden as a picture; `None` when there is none.
fn read(golden: &Path, exr: bool) -> Result<Option<Picture>, String> {
    if exr {
        if !golden.exists() {
            return Ok(None);
        }
        return read_exr(golden).map(|l| Some(Picture::Linear(l)));
    }
    match std::fs::read(golden) {
        Ok(bytes) => image::load_from_memory(&bytes)
            .map(|i| Some(Picture::Straight(i.to_rgba8())))
            .map_err(|e| e.to_string()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e.to_string()),
    }
}

/// The golden of a frame: `DIR/<scene>/<frame, 4 digits>.png`.
pub fn golden_path(dir: &Path, scene: &str, frame: u32) -> PathBuf {
    dir.join(scene).join(format!("{frame:04}.png"))
}

/// The EXR golden of a frame: `DIR/<scene>/<frame, 4 digits>.exr`, compared as floats.
pub fn golden_exr_path(dir: &Path, scene: &str, frame: u32) -> PathBuf {
    dir.join(scene).join(format!("{frame:04}.exr"))
}

/// Reads the `R G B A` channels of an EXR golden (its first layer) as floats.
pub fn read_exr(path: &Path) -> std::result::Result<Linear, String> {
    use exr::prelude::read_all_flat_layers_from_file;
    let image = read_all_flat_layers_from_file(path).map_err(|e| e.to_string())?;
    let layer = image.layer_data.first().ok_or("the file has no layer")?;
    let plane = |name: &str| -> std::result::Result<Vec<f32>, String> {
        layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name == *name)
            .map(|c| c.sample_data.values_as_f32().collect())
            .ok_or_else(|| format!("the file has no `{name}` channel"))
    };
    let size = layer.size;
    Ok(Linear {
        width: size.0 as u32,
        height: size.1 as u32,
        planes: [plane("R")?, plane("G")?, plane("B")?, plane("A")?],
    })
}

/// Files in a scene's golden folder that no frame in `frames` uses.
pub fn stale_goldens(dir: &Path, scene: &str, frames: &[u32]) -> Vec<PathBuf> {
    let mut stale: Vec<PathBuf> = std::fs::read_dir(dir.join(scene))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name().is_none_or(|n| n != GoldenKeys::FILE)
                && !frames
                    .iter()
                    .any(|&f| golden_path(dir, scene, f) == *p || golden_exr_path(dir, scene, f) == *p)
        })
        .collect();
    stale.sort();
    stale
}

/// "Did you mean" for a scene folder name (a renamed scene leaves its goldens under the old name).
pub fn similar_folder(dir: &Path, scene: &str) -> Option<String> {
    std::fs::read_dir(dir)
        .ok()?
        .flatten()
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| n != scene && edit_distance(n, scene) <= 2)
        .min()
}
