//! Verifying a job: its frames composed, keyed and rendered in parallel, each judged against its
//! golden reference and told apart as a scene change or a renderer change by the keys the goldens were
//! blessed with (the judging and the goldens are `verify`'s; this is the parallel part). `--update`
//! records the keys of the goldens it blesses.

use super::frames::FrameSet;
use super::job::{Error, check_frames, pool};
use crate::export::manifest::GoldenKeys;
use crate::export::{self, ExportError, FrameKey, Output};
use crate::frame;
use crate::paint::{self, Pass, Raster};
use crate::verify::{self, FrameResult, Verdict, VerifyJob};
use rayon::prelude::*;

/// Renders the job's frames in parallel and judges each against its golden, writing diff images of
/// failing frames (and goldens and their keys, with `update`). Results come in frame order, stale
/// goldens last.
pub fn verify(job: &VerifyJob<'_>) -> Result<Vec<FrameResult>, Error> {
    check_frames(&FrameSet::List(job.frames.clone()), job.sheet)?;
    let folder = job.golden.join(job.scene);
    let recorded = GoldenKeys::read(&folder);
    let raster = raster_word(job.raster);
    let judged: Vec<(FrameResult, FrameKey)> = pool(job.threads)?.install(|| {
        job.frames
            .par_iter()
            .map(|&n| {
                let (key, pixmap) = keyed_pixmap(job, n);
                let change = verify::change_of(recorded.as_ref(), raster, n, key);
                let result = verify::check_frame(job, n, change, &pixmap)?;
                paint::recycle(pixmap);
                Ok((result, key))
            })
            .collect::<Result<Vec<_>, ExportError>>()
    })?;
    let keys: Vec<(u32, FrameKey)> = judged.iter().filter_map(|(r, k)| Some((r.frame?, *k))).collect();
    let mut results: Vec<FrameResult> = judged.into_iter().map(|(r, _)| r).collect();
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
                change: None,
                images: None,
            });
        }
    }
    if job.update {
        record_keys(job, recorded, raster, &keys)?;
    }
    Ok(results)
}

/// The frames of the job whose key differs from the one their golden was blessed with — every frame
/// when the goldens have no keys, or keys of another output version or rasteriser — in order: the
/// frames a CI job renders and verifies after an edit (`verify --list-changed`). Nothing is rasterised.
pub fn changed_since_goldens(job: &VerifyJob<'_>) -> Result<Vec<u32>, Error> {
    check_frames(&FrameSet::List(job.frames.clone()), job.sheet)?;
    let recorded = GoldenKeys::read(&job.golden.join(job.scene));
    let raster = raster_word(job.raster);
    let changed = pool(job.threads)?.install(|| {
        job.frames
            .par_iter()
            .filter(|&&n| {
                let key = golden_key(job, &frame::frame(job.sheet, n));
                verify::change_of(recorded.as_ref(), raster, n, key) != Some(verify::Change::Renderer)
            })
            .copied()
            .collect()
    });
    Ok(changed)
}

/// The key of a frame as a golden is compared: its composite pixels by the job's rasteriser.
fn golden_key(job: &VerifyJob<'_>, frame: &frame::Frame) -> FrameKey {
    let output = Output::Pixels {
        pass: Pass::Composite,
        raster: job.raster,
    };
    export::frame_key(job.sheet, frame, output)
}

/// Frame `n` composed once, keyed and rasterised.
fn keyed_pixmap(job: &VerifyJob<'_>, n: u32) -> (FrameKey, tiny_skia::Pixmap) {
    let frame = frame::frame(job.sheet, n);
    let key = golden_key(job, &frame);
    (key, paint::raster_with(&frame, Pass::Composite, job.raster))
}

fn raster_word(raster: Raster) -> &'static str {
    paint::word_of(Raster::WORDS, &raster).unwrap_or("?")
}

/// `--update`: the keys of the frames verified recorded beside their goldens (the other frames' kept,
/// but those of goldens no frame of the scene's own list verifies), written only when they changed.
fn record_keys(
    job: &VerifyJob<'_>,
    recorded: Option<GoldenKeys>,
    raster: &str,
    keys: &[(u32, FrameKey)],
) -> Result<(), ExportError> {
    let folder = job.golden.join(job.scene);
    let mut next = recorded
        .clone()
        .filter(|r| r.raster == raster && r.output == export::OUTPUT_VERSION)
        .unwrap_or_else(|| GoldenKeys::new(raster));
    if job.frames_from_scene {
        next.frames.retain(|f, _| job.frames.contains(f));
    }
    next.frames.extend(keys.iter().copied());
    if recorded.as_ref() == Some(&next) {
        return Ok(());
    }
    next.write(&folder)
}
