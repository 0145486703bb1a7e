//! Verifying a job: its frames rendered in parallel and each judged against its golden reference
//! (the judging and the goldens are `verify`'s; this is the parallel part).

use super::frames::FrameSet;
use super::job::{Error, check_frames, pool};
use super::look::frame_pixmap;
use crate::export::{self, ExportError};
use crate::verify::{self, FrameResult, Verdict, VerifyJob};
use rayon::prelude::*;

/// Renders the job's frames in parallel and judges each against its golden, writing diff images of
/// failing frames (and goldens, with `update`). Results come in frame order, stale goldens last.
pub fn verify(job: &VerifyJob<'_>) -> Result<Vec<FrameResult>, Error> {
    check_frames(&FrameSet::List(job.frames.clone()), job.sheet)?;
    let mut results: Vec<FrameResult> = pool(job.threads)?.install(|| {
        job.frames
            .par_iter()
            .map(|&frame| verify::check_frame(job, frame, &frame_pixmap(job.sheet, frame, job.raster)))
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
