//! A preview: the film's frames rendered in parallel a batch at a time, downscaled, and pushed in
//! order into an animation (GIF, APNG, or a video through ffmpeg).

use super::frames::FrameSet;
use super::job::{check_frames, pool};
use super::look::frame_pixmap;
use crate::export::Preview;
use crate::model::Sheet;
use crate::paint;
use rayon::prelude::*;
use tiny_skia::Pixmap;

/// Renders frames in order into an animated preview: frames are rendered in parallel a batch at a time
/// and pushed in order, so memory holds one batch whatever the film's length.
pub fn preview(
    sheet: &Sheet,
    frames: &FrameSet,
    scale: f64,
    threads: Option<usize>,
    raster: paint::Raster,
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
                    let p = paint::resample::scale(&frame_pixmap(sheet, n, raster), scale);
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
