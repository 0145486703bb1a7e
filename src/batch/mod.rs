//! The sheet and a set of frames → files, rendered in parallel. The only module that knows rayon.
//!
//! Each frame is a pure function of `(sheet, frame number)`: compose, rasterise, encode, write, then
//! dropped, so memory holds one frame per worker whatever the film's length, and the bytes of every file
//! are the same for any number of threads.
//!
//! The files import one way: `frames` (which frames) ← `farm` (shards of them, and what a farm render
//! carries) and `look` (how a frame looks) ← `job` (what a batch is asked and gives back, the worker
//! pool) ← `memory` (the estimate and the probe), `render`, `verify`, `preview` (the three batches).
//! This file only names them.

mod farm;
mod frames;
mod job;
mod look;
mod memory;
mod preview;
mod render;
mod verify;

pub use crate::verify::VerifyJob;
pub use farm::{Farm, SHARD_COUNT_ENV, Shard, ShardSpec};
pub use frames::{FrameSet, FrameSpec};
pub use job::{Error, Job, StageTimes, Stats, Written};
pub use look::{Look, Still, frame_pixmap, frame_pixmap_with};
pub use memory::{MEMORY_ENV, fit_workers, memory_available, peak_memory};
pub use preview::preview;
pub use render::{frames_past_the_film, render};
pub use tiny_skia::Pixmap;
pub use verify::{changed_since_goldens, verify};
