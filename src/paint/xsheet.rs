//! The exposure sheet as an image (`inbetween sheet --xsheet`): one row per frame, as on paper. Columns,
//! left to right: the frame number; the dialogue (the mix's waveform down the column, each row's four
//! quarters drawn as bars as wide as their loudest sample, left channel to the left of the centre line
//! and right to the right); the phoneme of each lip-synced cel where it changes; and each cel's drawing
//! at its keys (a vertical line while it holds). A pure function returning a premultiplied pixmap.

use super::rgba8;
use super::text::{LABEL_PX, draw_text, fit_text};
use crate::model::Sheet;
use crate::model::sound::sample_of_frame;
use tiny_skia::{Pixmap, Rect};

/// Rows and columns, in pixels.
const ROW: u32 = 14;
const HEADER: u32 = 18;
const NUMBER: u32 = 40;
const DIALOGUE: u32 = 96;
const PHONEME: u32 = 56;
const CEL: u32 = 88;
/// Quarters of a row drawn as waveform bars.
const SLICES: u64 = 4;

const PAPER: (u8, u8, u8, u8) = (250, 248, 240, 255);
const RULE: (u8, u8, u8, u8) = (200, 196, 186, 255);
const SECOND: (u8, u8, u8, u8) = (150, 140, 120, 255);
const INK: (u8, u8, u8, u8) = (40, 36, 32, 255);
const WAVE: (u8, u8, u8, u8) = (52, 92, 160, 255);
const PHONEME_INK: (u8, u8, u8, u8) = (160, 40, 48, 255);

/// The most rows one image holds.
pub const XSHEET_MAX_FRAMES: usize = ((crate::model::MAX_SIDE as u32 - HEADER) / ROW) as usize;

/// The exposure sheet of `frames` (at most [`XSHEET_MAX_FRAMES`], in the order given).
pub fn exposure_sheet(sheet: &Sheet, frames: &[u32]) -> Pixmap {
    let frames = &frames[..frames.len().min(XSHEET_MAX_FRAMES)];
    let synced = &sheet.lipsync;
    let width = NUMBER + DIALOGUE + PHONEME * synced.len() as u32 + CEL * sheet.cels.len() as u32;
    let height = HEADER + ROW * frames.len().max(1) as u32;
    let mut pixmap = Pixmap::new(width, height).expect("sized within the frame limits");
    pixmap.fill(rgba8(PAPER));
    let mut x = NUMBER;
    header(&mut pixmap, 2, "frame");
    header(&mut pixmap, x + 2, "dialogue");
    x += DIALOGUE;
    for l in synced {
        header(&mut pixmap, x + 2, &l.cel);
        x += PHONEME;
    }
    for c in &sheet.cels {
        header(&mut pixmap, x + 2, &c.name);
        x += CEL;
    }
    let film = &sheet.film;
    for (row, &f) in frames.iter().enumerate() {
        let y = HEADER + ROW * row as u32;
        let second = film.rate.fract() == 0.0 && f % (film.rate as u32).max(1) == 0;
        rule(&mut pixmap, y, width, if second { SECOND } else { RULE });
        draw_text(&mut pixmap, &f.to_string(), 4.0, y as f32 + 1.0, LABEL_PX, rgba8(INK));
        if let Some(track) = &sheet.sound {
            let (from, to) = (
                sample_of_frame(u64::from(f), film.audio, film.rate),
                sample_of_frame(u64::from(f) + 1, film.audio, film.rate),
            );
            for s in 0..SLICES {
                let (a, b) = (from + (to - from) * s / SLICES, from + (to - from) * (s + 1) / SLICES);
                let half = (DIALOGUE / 2 - 4) as f32 * track.peak(a, b).min(1.0);
                let centre = (NUMBER + DIALOGUE / 2) as f32;
                let top = y as f32 + 1.0 + (ROW as f32 - 2.0) * s as f32 / SLICES as f32;
                bar(
                    &mut pixmap,
                    centre - half,
                    top,
                    2.0 * half + 1.0,
                    (ROW as f32 - 2.0) / SLICES as f32,
                );
            }
        }
        let mut x = NUMBER + DIALOGUE;
        for l in synced {
            let now = l.phoneme_at(f);
            let before = f.checked_sub(1).and_then(|p| l.phoneme_at(p));
            if let Some(p) = now.filter(|p| f == 0 || Some(*p) != before || row == 0) {
                let text = fit_text(p, LABEL_PX, PHONEME as f32 - 6.0);
                draw_text(
                    &mut pixmap,
                    &text,
                    x as f32 + 4.0,
                    y as f32 + 1.0,
                    LABEL_PX,
                    rgba8(PHONEME_INK),
                );
            }
            x += PHONEME;
        }
        for c in &sheet.cels {
            match c.keys.iter().find(|k| k.frame == f) {
                Some(k) => {
                    let text = fit_text(&k.drawing_name, LABEL_PX, CEL as f32 - 6.0);
                    draw_text(&mut pixmap, &text, x as f32 + 4.0, y as f32 + 1.0, LABEL_PX, rgba8(INK));
                }
                None if c.keys.first().is_some_and(|k| k.frame < f) => {
                    fill(&mut pixmap, x as f32 + 8.0, y as f32, 1.0, ROW as f32, INK);
                }
                None => {}
            }
            x += CEL;
        }
    }
    // Column rules.
    let mut x = NUMBER;
    for w in std::iter::once(DIALOGUE)
        .chain(synced.iter().map(|_| PHONEME))
        .chain(sheet.cels.iter().map(|_| CEL))
    {
        fill(&mut pixmap, x as f32, 0.0, 1.0, height as f32, RULE);
        x += w;
    }
    pixmap
}

fn header(pixmap: &mut Pixmap, x: u32, text: &str) {
    let text = fit_text(text, LABEL_PX, 80.0);
    draw_text(pixmap, &text, x as f32 + 2.0, 2.0, LABEL_PX, rgba8(INK));
}

fn rule(pixmap: &mut Pixmap, y: u32, width: u32, color: (u8, u8, u8, u8)) {
    fill(pixmap, 0.0, y as f32, width as f32, 1.0, color);
}

fn bar(pixmap: &mut Pixmap, x: f32, y: f32, w: f32, h: f32) {
    fill(pixmap, x, y, w, h.max(1.0), WAVE);
}

fn fill(pixmap: &mut Pixmap, x: f32, y: f32, w: f32, h: f32, color: (u8, u8, u8, u8)) {
    if let Some(rect) = Rect::from_xywh(x, y, w, h) {
        let mut paint = tiny_skia::Paint::default();
        paint.set_color(rgba8(color));
        pixmap.fill_rect(rect, &paint, tiny_skia::Transform::identity(), None);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_per_frame_and_a_column_per_cel() {
        let sheet = crate::paint::onion::tests::sheet(crate::paint::onion::tests::MOVING);
        let image = exposure_sheet(&sheet, &[0, 1, 2, 3]);
        assert_eq!(image.height(), HEADER + 4 * ROW);
        assert_eq!(image.width(), NUMBER + DIALOGUE + CEL * sheet.cels.len() as u32);
    }
}
