//! The sheet and a frame range → files, rendered in parallel. The only module that knows rayon.
//!
//! Each frame is a pure function of `(sheet, frame number)`: compose, rasterise, encode, write, then
//! dropped, so memory holds one frame per worker whatever the film's length, and the bytes of every file
//! are the same for any number of threads.

use crate::compose;
use crate::export::{self, ExportError, FramePattern, PngCompression};
use crate::raster;
use crate::sheet::Sheet;
use rayon::prelude::*;
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};
use tiny_skia::Pixmap;

/// What to render and how.
#[derive(Debug, Clone)]
pub struct Job<'a> {
    pub sheet: &'a Sheet,
    pub frames: Range<u32>,
    pub pattern: &'a FramePattern,
    pub compression: PngCompression,
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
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
            .try_for_each_init(Vec::new, |png, number| {
                let t = Instant::now();
                let frame = compose::frame(job.sheet, number);
                let t = timers.add(0, t);
                let pixmap = raster::raster(&frame);
                let t = timers.add(1, t);
                png.clear();
                let path = job.pattern.path(number);
                export::encode_png(&pixmap, job.compression, png).map_err(|e| ExportError {
                    path: path.clone(),
                    message: e.to_string(),
                })?;
                let t = timers.add(2, t);
                export::write_file(&path, png)?;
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
