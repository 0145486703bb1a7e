//! The sheet and a set of frames → files, rendered in parallel. The only module that knows rayon.
//!
//! Each frame is a pure function of `(sheet, frame number)`: compose, rasterise, encode, write, then
//! dropped, so memory holds one frame per worker whatever the film's length, and the bytes of every file
//! are the same for any number of threads.

use crate::export::{self, ExportError, FramePattern, Preview, Settings};
use crate::frame::{self, Options};
use crate::model::Sheet;
use crate::paint::{self, Pass};
pub use crate::verify::VerifyJob;
use crate::verify::{self, FrameResult, Verdict};
use rayon::prelude::*;
use std::fmt;
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};
pub use tiny_skia::Pixmap;

/// Frames to work on: a range or a list, ascending without repeats.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FrameSet {
    Range(Range<u32>),
    List(Vec<u32>),
}

impl From<Range<u32>> for FrameSet {
    fn from(range: Range<u32>) -> Self {
        FrameSet::Range(range)
    }
}

impl FrameSet {
    /// A range as the command line writes it (`10..20`, `10..`, `..20`), open ends filled from a film of
    /// `total` frames; an empty range or one past the film is an error.
    pub fn bounded(start: Option<u32>, end: Option<u32>, total: u32) -> Result<FrameSet, String> {
        let (start, end) = (start.unwrap_or(0), end.unwrap_or(total));
        if start >= end {
            return Err(format!("the frame range {start}..{end} is empty"));
        }
        if end > total {
            return Err(format!(
                "the frame range {start}..{end} reaches past the film, which has frames 0..{total}"
            ));
        }
        Ok(FrameSet::Range(start..end))
    }

    pub fn len(&self) -> usize {
        match self {
            FrameSet::Range(r) => r.len(),
            FrameSet::List(l) => l.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The frames in order.
    pub fn frames(&self) -> Vec<u32> {
        match self {
            FrameSet::Range(r) => r.clone().collect(),
            FrameSet::List(l) => l.clone(),
        }
    }

    /// The first frame past the end of the film (of `total` frames), if any.
    pub fn past(&self, total: u32) -> Option<u32> {
        match self {
            FrameSet::Range(r) => (r.end > total).then(|| r.start.max(total)),
            FrameSet::List(l) => l.iter().copied().find(|&f| f >= total),
        }
    }
}

/// Why a batch did not finish.
#[derive(Debug)]
pub enum Error {
    /// The frames asked for are not all in the film.
    Frames(String),
    /// A file could not be written.
    Export(ExportError),
    /// The system refused worker threads.
    Threads(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Frames(message) => f.write_str(message),
            Error::Export(e) => e.fmt(f),
            Error::Threads(message) => write!(f, "cannot start worker threads: {message}"),
        }
    }
}

impl From<ExportError> for Error {
    fn from(e: ExportError) -> Self {
        Error::Export(e)
    }
}

fn check_frames(frames: &FrameSet, sheet: &Sheet) -> Result<(), Error> {
    match frames.past(sheet.film.frames) {
        Some(f) => Err(Error::Frames(format!(
            "frame {f} is past the film, which has frames 0..{}",
            sheet.film.frames
        ))),
        None => Ok(()),
    }
}

/// What to render and how.
#[derive(Debug, Clone)]
pub struct Job<'a> {
    pub sheet: &'a Sheet,
    pub frames: FrameSet,
    pub pattern: &'a FramePattern,
    pub compression: export::PngCompression,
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
    /// The frame composed with this look.
    fn frame(&self, sheet: &Sheet, number: u32) -> frame::Frame {
        let options = Options {
            cull: true,
            skeletons: self.show_skeletons,
            only: self.cels.as_deref(),
            occlusion: !self.no_occlusion,
        };
        let mut frame = frame::frame_with(sheet, number, options);
        if self.transparent {
            frame.background = None;
        }
        frame
    }
}

/// One frame's pixels with a look applied.
pub fn frame_pixmap_with(sheet: &Sheet, number: u32, look: &Look) -> Pixmap {
    paint::raster_pass(&look.frame(sheet, number), look.pass)
}

/// Renders one frame to pixels, without writing anything.
pub fn frame_pixmap(sheet: &Sheet, number: u32) -> Pixmap {
    paint::raster(&frame::frame(sheet, number))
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

/// The worker pool of a batch: `threads` workers, or one per core.
fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, Error> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| Error::Threads(e.to_string()))
}

/// Renders and writes every frame of the job; `on_frame` is called (from any worker) as each file lands.
/// Stops at the first write error.
pub fn render(job: &Job<'_>, on_frame: &(dyn Fn(u32) + Sync)) -> Result<Stats, Error> {
    check_frames(&job.frames, job.sheet)?;
    let start = Instant::now();
    export::prepare(job.pattern)?;
    let pool = pool(job.threads)?;
    let timers = Timers::default();
    let settings = Settings {
        png: job.compression,
        layers: job.look.layers,
        float: job.look.float,
    };
    let format = job.pattern.format;
    let frames = job.frames.frames();
    pool.install(|| {
        frames.par_iter().try_for_each_init(Vec::new, |bytes, &number| {
            let t = Instant::now();
            let frame = job.look.frame(job.sheet, number);
            let t = timers.add(0, t);
            let path = job.pattern.path(number);
            let images = format.render(job.sheet, &frame, job.look.pass, &settings);
            let t = timers.add(1, t);
            format
                .encode((job.sheet, &frame, job.look.pass), &images, &settings, bytes)
                .map_err(|message| ExportError {
                    path: path.clone(),
                    message,
                })?;
            let t = timers.add(2, t);
            // A placeholder may be in a folder name (`shot_##/frame.png`): each frame makes its own.
            export::write_file_creating(&path, bytes)?;
            timers.add(3, t);
            on_frame(number);
            Ok::<(), ExportError>(())
        })
    })?;
    Ok(Stats {
        frames: frames.len() as u32,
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

/// Renders the job's frames in parallel and judges each against its golden, writing diff images of
/// failing frames (and goldens, with `update`). Results come in frame order, stale goldens last.
pub fn verify(job: &VerifyJob<'_>) -> Result<Vec<FrameResult>, Error> {
    check_frames(&FrameSet::List(job.frames.clone()), job.sheet)?;
    let mut results: Vec<FrameResult> = pool(job.threads)?.install(|| {
        job.frames
            .par_iter()
            .map(|&frame| verify::check_frame(job, frame, &frame_pixmap(job.sheet, frame)))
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

/// Renders frames in order into an animated preview: frames are rendered in parallel a batch at a time
/// and pushed in order, so memory holds one batch whatever the film's length.
pub fn preview(
    sheet: &Sheet,
    frames: &FrameSet,
    scale: f64,
    threads: Option<usize>,
    preview: &mut Preview,
    on_frame: &(dyn Fn(u32) + Sync),
) -> Result<(), String> {
    check_frames(frames, sheet).map_err(|e| e.to_string())?;
    let pool = pool(threads).map_err(|e| e.to_string())?;
    let batch = (pool.current_num_threads() * 2).max(1);
    for chunk in frames.frames().chunks(batch) {
        let pixmaps: Vec<Pixmap> = pool.install(|| {
            chunk
                .par_iter()
                .map(|&n| {
                    let p = paint::resample::scale(&frame_pixmap(sheet, n), scale);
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
