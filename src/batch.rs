//! The sheet and a frame range → files, rendered in parallel. The only module that knows rayon.
//!
//! Each frame is a pure function of `(sheet, frame number)`: compose, rasterise, encode, write, then
//! dropped, so memory holds one frame per worker whatever the film's length, and the bytes of every file
//! are the same for any number of threads.

use crate::compose;
use crate::export::{self, ExportError, ExrLayer, Format, FramePattern, PngCompression};
use crate::raster::{self, Pass};
use crate::sheet::Sheet;
use crate::verify::{self, FrameResult, Tolerance, Verdict};
use rayon::prelude::*;
use std::ops::Range;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};
pub use tiny_skia::Pixmap;

/// What to render and how.
#[derive(Debug, Clone)]
pub struct Job<'a> {
    pub sheet: &'a Sheet,
    pub frames: Range<u32>,
    pub pattern: &'a FramePattern,
    pub compression: PngCompression,
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// Which pass, which cels, what background, overlays.
    pub look: Look,
}

/// How frames look beyond the scene itself: the render options of the command line.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Look {
    pub pass: Pass,
    /// Only these cels (indices into `Sheet::cels`); `None` is every cel.
    pub cels: Option<Vec<usize>>,
    /// Cels outside `cels` still hide those below them (`--no-occlusion` turns this off).
    pub no_occlusion: bool,
    /// Render on a transparent background instead of the film's.
    pub transparent: bool,
    /// Draw skeleton-bound cels' skeletons over the frames.
    pub show_skeletons: bool,
    /// EXR: also write the lines and surfaces passes and one layer per cel.
    pub layers: bool,
    /// EXR: 32-bit floats instead of half floats.
    pub float: bool,
}

impl Look {
    /// The compose options and raster pass of this look.
    fn options(&self) -> (compose::Options<'_>, Pass) {
        let options = compose::Options {
            cull: true,
            skeletons: self.show_skeletons,
            only: self.cels.as_deref(),
            occlusion: !self.no_occlusion,
        };
        (options, self.pass)
    }
}

/// The images of one EXR file: the look's pass, and with `--layers` the lines and surfaces passes and
/// each cel alone (unoccluded, on transparency, so a compositor can re-stack them).
fn exr_images(job: &Job<'_>, frame: &compose::Frame, number: u32, pass: Pass) -> Vec<(String, Pixmap)> {
    let mut images = vec![(String::new(), raster::raster_pass(frame, pass))];
    if job.look.layers {
        images.push(("lines".into(), raster::raster_pass(frame, Pass::Lines)));
        images.push(("surfaces".into(), raster::raster_pass(frame, Pass::Surfaces)));
        for (index, cel) in job.sheet.cels.iter().enumerate() {
            let only = [index];
            let options = compose::Options {
                cull: true,
                skeletons: false,
                only: Some(&only),
                occlusion: false,
            };
            let mut alone = compose::frame_with(job.sheet, number, options);
            alone.background = None;
            images.push((format!("cel_{}", cel.name), raster::raster(&alone)));
        }
    }
    images
}

/// One frame's pixels with a look applied.
pub fn frame_pixmap_with(sheet: &Sheet, number: u32, look: &Look) -> Pixmap {
    let (options, pass) = look.options();
    let mut frame = compose::frame_with(sheet, number, options);
    if look.transparent {
        frame.background = None;
    }
    raster::raster_pass(&frame, pass)
}

/// Time spent in each stage, summed over all workers.
#[derive(Debug, Clone, Copy, Default)]
pub struct StageTimes {
    /// tween, camera and compose.
    pub evaluate: Duration,
    pub raster: Duration,
    pub encode: Duration,
    pub write: Duration,
}

/// What a render did.
#[derive(Debug, Clone, Copy)]
pub struct Stats {
    pub frames: u32,
    pub elapsed: Duration,
    pub stages: StageTimes,
    pub threads: usize,
}

impl Stats {
    pub fn frames_per_second(&self) -> f64 {
        f64::from(self.frames) / self.elapsed.as_secs_f64().max(1e-9)
    }
}

/// Renders one frame to pixels, without writing anything.
pub fn frame_pixmap(sheet: &Sheet, number: u32) -> Pixmap {
    raster::raster(&compose::frame(sheet, number))
}

#[derive(Default)]
struct Timers([AtomicU64; 4]);

impl Timers {
    fn add(&self, stage: usize, since: Instant) -> Instant {
        let now = Instant::now();
        self.0[stage].fetch_add((now - since).as_nanos() as u64, Ordering::Relaxed);
        now
    }

    fn get(&self, stage: usize) -> Duration {
        Duration::from_nanos(self.0[stage].load(Ordering::Relaxed))
    }
}

/// Renders and writes every frame of the job; `on_frame` is called (from any worker) as each file lands.
/// Stops at the first write error.
pub fn render(job: &Job<'_>, on_frame: &(dyn Fn(u32) + Sync)) -> Result<Stats, ExportError> {
    let start = Instant::now();
    export::prepare(job.pattern)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(job.threads.unwrap_or(0))
        .build()
        .map_err(|e| ExportError {
            path: job.pattern.path(job.frames.start),
            message: e.to_string(),
        })?;
    let timers = Timers::default();
    pool.install(|| {
        job.frames
            .clone()
            .into_par_iter()
            .try_for_each_init(Vec::new, |bytes, number| {
                let t = Instant::now();
                let (options, pass) = job.look.options();
                let mut frame = compose::frame_with(job.sheet, number, options);
                if job.look.transparent {
                    frame.background = None;
                }
                let t = timers.add(0, t);
                let path = job.pattern.path(number);
                let failed = |message: String| ExportError {
                    path: path.clone(),
                    message,
                };
                bytes.clear();
                let t = match job.pattern.format {
                    Format::Png => {
                        let pixmap = raster::raster_pass(&frame, pass);
                        let t = timers.add(1, t);
                        export::encode_png(&pixmap, job.compression, bytes).map_err(|e| failed(e.to_string()))?;
                        t
                    }
                    Format::Exr => {
                        let pixmaps = exr_images(job, &frame, number, pass);
                        let t = timers.add(1, t);
                        let layers: Vec<ExrLayer<'_>> = pixmaps
                            .iter()
                            .map(|(prefix, pixmap)| ExrLayer {
                                prefix: prefix.clone(),
                                pixmap,
                            })
                            .collect();
                        *bytes =
                            export::encode_exr(&layers, job.sheet.film.rate, number, job.look.float).map_err(failed)?;
                        t
                    }
                    Format::Svg => {
                        *bytes = export::frame_svg_pass(job.sheet, &frame, pass).into_bytes();
                        t
                    }
                };
                let t = timers.add(2, t);
                // A placeholder may be in a folder name (`shot_##/frame.png`): each frame makes its own.
                export::write_file_creating(&path, bytes)?;
                timers.add(3, t);
                on_frame(number);
                Ok(())
            })
    })?;
    Ok(Stats {
        frames: job.frames.len() as u32,
        elapsed: start.elapsed(),
        stages: StageTimes {
            evaluate: timers.get(0),
            raster: timers.get(1),
            encode: timers.get(2),
            write: timers.get(3),
        },
        threads: pool.current_num_threads(),
    })
}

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
}

/// Renders the job's frames in parallel and judges each against its golden, writing diff images of
/// failing frames (and goldens, with `update`). Results come in frame order, stale goldens last.
pub fn verify(job: &VerifyJob<'_>) -> Result<Vec<FrameResult>, ExportError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(job.threads.unwrap_or(0))
        .build()
        .map_err(|e| ExportError {
            path: job.golden.to_path_buf(),
            message: e.to_string(),
        })?;
    let mut results: Vec<FrameResult> = pool.install(|| {
        job.frames
            .par_iter()
            .map(|&frame| verify_frame(job, frame))
            .collect::<Result<Vec<_>, ExportError>>()
    })?;
    if job.frames_from_scene {
        for path in verify::stale_goldens(job.golden, job.scene, &job.frames) {
            let verdict = if job.update {
                export::remove_file(&path)?;
                Verdict::Removed
            } else {
                Verdict::Stale
            };
            results.push(FrameResult {
                scene: job.scene.to_string(),
                frame: None,
                golden: path,
                verdict,
                images: None,
            });
        }
    }
    Ok(results)
}

fn verify_frame(job: &VerifyJob<'_>, frame: u32) -> Result<FrameResult, ExportError> {
    let png_golden = verify::golden_path(job.golden, job.scene, frame);
    let exr_golden = verify::golden_exr_path(job.golden, job.scene, frame);
    // An existing PNG golden wins, then an EXR one; a new reference takes the job's format.
    let use_exr = if png_golden.exists() {
        false
    } else {
        exr_golden.exists() || job.exr
    };
    if use_exr {
        return verify_frame_exr(job, frame, exr_golden);
    }
    let actual = verify::straight(&frame_pixmap(job.sheet, frame));
    let golden = png_golden;
    let result = |verdict, images| FrameResult {
        scene: job.scene.to_string(),
        frame: Some(frame),
        golden: golden.clone(),
        verdict,
        images,
    };
    let expected = match std::fs::read(&golden) {
        Ok(bytes) => image::load_from_memory(&bytes)
            .map(|i| i.to_rgba8())
            .map_err(|e| e.to_string()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if job.update {
                export::write_file_creating(&golden, &verify::png_bytes(&actual))?;
                return Ok(result(Verdict::Updated { was: None }, None));
            }
            return Ok(result(Verdict::Missing, None));
        }
        Err(e) => Err(e.to_string()),
    };
    let expected = match expected {
        Ok(img) => img,
        Err(e) if job.update => {
            let _ = e;
            export::write_file_creating(&golden, &verify::png_bytes(&actual))?;
            return Ok(result(Verdict::Updated { was: None }, None));
        }
        Err(e) => return Ok(result(Verdict::Unreadable(e), None)),
    };
    let verdict = verify::judge(&expected, &actual, &job.tolerance);
    if job.update && !verdict.passed() {
        let was = match verdict {
            Verdict::Fail { difference, .. } => Some(difference),
            _ => None,
        };
        export::write_file_creating(&golden, &verify::png_bytes(&actual))?;
        return Ok(result(Verdict::Updated { was }, None));
    }
    match verdict {
        Verdict::Fail { difference, ssim, .. } => {
            let diff = job.diff_dir.join(job.scene).join(format!("{frame:04}.png"));
            let sheet = verify::diff_image(&expected, &actual, job.tolerance.channel);
            let diff_png = verify::png_bytes(&sheet);
            export::write_file_creating(&diff, &diff_png)?;
            let images = [verify::png_bytes(&expected), diff_png, verify::png_bytes(&actual)];
            Ok(result(Verdict::Fail { difference, ssim, diff }, Some(images)))
        }
        other => Ok(result(other, None)),
    }
}

/// Like [`verify_frame`], against an EXR golden compared as linear-light floats.
fn verify_frame_exr(job: &VerifyJob<'_>, frame: u32, golden: std::path::PathBuf) -> Result<FrameResult, ExportError> {
    let pixmap = frame_pixmap(job.sheet, frame);
    let actual = verify::Linear::from_pixmap(&pixmap);
    let result = |verdict, images| FrameResult {
        scene: job.scene.to_string(),
        frame: Some(frame),
        golden: golden.clone(),
        verdict,
        images,
    };
    let write = || -> Result<(), ExportError> {
        let layers = [ExrLayer {
            prefix: String::new(),
            pixmap: &pixmap,
        }];
        let bytes = export::encode_exr(&layers, job.sheet.film.rate, frame, false).map_err(|message| ExportError {
            path: golden.clone(),
            message,
        })?;
        export::write_file_creating(&golden, &bytes)
    };
    if !golden.exists() {
        if job.update {
            write()?;
            return Ok(result(Verdict::Updated { was: None }, None));
        }
        return Ok(result(Verdict::Missing, None));
    }
    let expected = match verify::read_exr(&golden) {
        Ok(e) => e,
        Err(_) if job.update => {
            write()?;
            return Ok(result(Verdict::Updated { was: None }, None));
        }
        Err(e) => return Ok(result(Verdict::Unreadable(e), None)),
    };
    let verdict = verify::judge_linear(&expected, &actual, &job.tolerance);
    if job.update && !verdict.passed() {
        let was = match verdict {
            Verdict::Fail { difference, .. } => Some(difference),
            _ => None,
        };
        write()?;
        return Ok(result(Verdict::Updated { was }, None));
    }
    match verdict {
        Verdict::Fail { difference, ssim, .. } => {
            let (e, a) = (expected.to_image(), actual.to_image());
            let diff = job.diff_dir.join(job.scene).join(format!("{frame:04}.png"));
            let diff_png = verify::png_bytes(&verify::diff_image(&e, &a, 0));
            export::write_file_creating(&diff, &diff_png)?;
            let images = [verify::png_bytes(&e), diff_png, verify::png_bytes(&a)];
            Ok(result(Verdict::Fail { difference, ssim, diff }, Some(images)))
        }
        other => Ok(result(other, None)),
    }
}

/// Renders frames in order into an animated preview: frames are rendered in parallel a batch at a time
/// and pushed in order, so memory holds one batch whatever the film's length.
pub fn preview(
    sheet: &Sheet,
    frames: Range<u32>,
    scale: f64,
    threads: Option<usize>,
    preview: &mut crate::animate::Preview,
    on_frame: &(dyn Fn(u32) + Sync),
) -> Result<(), String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| e.to_string())?;
    let batch = (pool.current_num_threads() * 2).max(1);
    let all: Vec<u32> = frames.collect();
    for chunk in all.chunks(batch) {
        let pixmaps: Vec<Pixmap> = pool.install(|| {
            chunk
                .par_iter()
                .map(|&n| {
                    let p = crate::animate::scale(&frame_pixmap(sheet, n), scale);
                    on_frame(n);
                    p
                })
                .collect()
        });
        for p in &pixmaps {
            preview.push(p)?;
        }
    }
    Ok(())
}
