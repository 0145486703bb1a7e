//! What a batch is asked and what it gives back: the `Job`, each frame file as it lands (`Written`),
//! the `Stats` and the `Error`s; the worker pool every batch runs on, and the check that the frames
//! asked for are in the film.

use super::farm::Farm;
use super::frames::FrameSet;
use super::look::Look;
use crate::export::{self, ExportError, FramePattern};
use crate::model::Sheet;
use std::fmt;
use std::time::Duration;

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
    /// How the render runs on a farm: its shard, manifest, resuming, syncing, stopping.
    pub farm: Farm<'a>,
}

/// A frame file as it lands.
#[derive(Debug, Clone, Copy)]
pub struct Written<'p> {
    pub frame: u32,
    pub path: &'p std::path::Path,
    pub bytes: usize,
    /// The frame's key ([`export::frame_key`]).
    pub key: export::FrameKey,
    /// The frame whose drawing this file's bytes are: itself, or the first frame of the render with the
    /// same key (a held frame, drawn once and written to each of its files).
    pub drawn_as: u32,
    /// From the frame's start to its file in place.
    pub elapsed: Duration,
}

/// Time spent in each stage, summed over all workers.
#[derive(Debug, Clone, Copy, Default)]
pub struct StageTimes {
    /// Every frame's key, before the first is drawn (each frame composed and hashed, and the files
    /// a manifest records hashed to see whether they are still whole).
    pub keys: Duration,
    /// tween, camera and compose.
    pub evaluate: Duration,
    pub raster: Duration,
    pub encode: Duration,
    pub write: Duration,
}

/// What a render did.
#[derive(Debug, Clone, Copy)]
pub struct Stats {
    /// Frame files written.
    pub frames: u32,
    /// Frames drawn (rasterised and encoded): fewer than `frames` when frames hold a drawing, whose
    /// bytes are written to each of them.
    pub drawn: u32,
    /// Frames left as they were: the file a manifest records for the frame's key is there, whole.
    pub skipped: u32,
    pub elapsed: Duration,
    pub stages: StageTimes,
    pub threads: usize,
}

impl Stats {
    pub fn frames_per_second(&self) -> f64 {
        f64::from(self.frames) / self.elapsed.as_secs_f64().max(1e-9)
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
    /// Stopped by [`Farm::stop`]: what was done until then.
    Interrupted(Stats),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Frames(message) => f.write_str(message),
            Error::Export(e) => e.fmt(f),
            Error::Threads(message) => write!(f, "cannot start worker threads: {message}"),
            Error::Interrupted(stats) => write!(f, "interrupted after {} frames", stats.frames),
        }
    }
}

impl Error {
    /// Whether the frames went to standard output (`-`) and its reader closed it.
    pub fn stdout_closed(&self) -> bool {
        matches!(self, Error::Export(e) if e.stdout_closed())
    }
}

impl From<ExportError> for Error {
    fn from(e: ExportError) -> Self {
        Error::Export(e)
    }
}

/// An error naming the first of `frames` past the film, if one is.
pub(super) fn check_frames(frames: &FrameSet, sheet: &Sheet) -> Result<(), Error> {
    match frames.past(sheet.film.frames) {
        Some(f) => Err(Error::Frames(format!(
            "frame {f} is past the film, which has frames 0..{}",
            sheet.film.frames
        ))),
        None => Ok(()),
    }
}

/// The worker pool of a batch: `threads` workers, or one per core.
pub(super) fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, Error> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| Error::Threads(e.to_string()))
}
