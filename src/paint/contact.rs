//! Contact sheets (`inbetween sheet`): thumbnails of chosen frames in rows, each numbered, under a
//! title row; key frames marked. A pure function of its arguments returning a premultiplied pixmap;
//! nothing is written.

use super::onion::key_frames;
use super::text::{LABEL_PX, draw_text, fit_text, text_size};
use super::{path, raster, resample, rgba8};
use crate::frame;
use crate::model::{Film, MAX_PIXELS, MAX_SIDE, Sheet};
use glam::DVec2;
use std::collections::BTreeSet;
use tiny_skia::{FillRule, Paint, Pixmap, PixmapPaint, Transform};

/// Contact sheet layout, in pixels: around and between cells, and the label row under each thumbnail.
const MARGIN: u64 = 8;
const LABEL_ROW: u64 = 16;
/// The title row above the thumbnails (below the top margin) and its type size.
const TITLE_ROW: u64 = 20;
const TITLE_PX: f32 = 13.0;
/// A key frame's mark (width, px) and label colour.
const KEY_MARK: f32 = 7.0;
const KEY_LABEL: (u8, u8, u8, u8) = (255, 196, 64, 255);
const CONTACT_BACKGROUND: (u8, u8, u8, u8) = (64, 64, 64, 255);
const CONTACT_LABEL: (u8, u8, u8, u8) = (224, 224, 224, 255);

/// Thumbnails of `frames` (each rendered as `inbetween render --raster tiny-skia` would — the
/// reference backend — then area-filtered down by
/// `scale`), `columns` per row (fewer when there are fewer frames), each with its frame number centred
/// under it, on a neutral dark grey, under a title row: the film's title (shortened with `…` to fit)
/// and, when a key frame is shown, the key's mark and the words `key frame`. A key frame (a key of any
/// cel, or a control frame of a cel's control sequence) has its number in amber after the mark, a small
/// diamond. The layout is 8 px (`MARGIN`) around and between cells, a 20 px (`TITLE_ROW`) title row, each
/// cell a thumbnail over a 16 px (`LABEL_ROW`) label row. A sheet that would exceed the largest frame
/// ([`MAX_SIDE`], [`MAX_PIXELS`]) has its scale reduced until it fits.
pub fn contact_sheet(sheet: &Sheet, frames: &[u32], columns: u32, scale: f64) -> Pixmap {
    let n = frames.len() as u64;
    let cols = u64::from(columns).clamp(1, n.max(1));
    let rows = n.div_ceil(cols);
    let (tw, th, w, h) = layout(&sheet.film, (cols, rows), scale);
    let mut pixmap = Pixmap::new(w as u32, h as u32).expect("sized within the frame limits");
    pixmap.fill(rgba8(CONTACT_BACKGROUND));
    let keys: BTreeSet<u32> = (0..sheet.cels.len()).flat_map(|c| key_frames(sheet, c)).collect();
    let any_key = frames.iter().any(|f| keys.contains(f));
    draw_title_row(&mut pixmap, &sheet.film.title, any_key);
    for (i, &f) in frames.iter().enumerate() {
        let (col, row) = (i as u64 % cols, i as u64 / cols);
        let x = MARGIN + col * (tw + MARGIN);
        let y = TITLE_ROW + MARGIN + row * (th + LABEL_ROW + MARGIN);
        let full = raster(&frame::frame(sheet, f));
        let thumb = resample::resize(&full, tw as u32, th as u32);
        pixmap.draw_pixmap(
            x as i32,
            y as i32,
            thumb.as_ref(),
            &PixmapPaint::default(),
            Transform::identity(),
            None,
        );
        draw_number(&mut pixmap, f, keys.contains(&f), (x, y + th), tw);
    }
    pixmap
}

/// The sheet's thumbnail and whole size `(thumbnail width, height, sheet width, height)` for `cols` ×
/// `rows` cells at `scale` (1 where it is not a positive number), the scale reduced until the sheet
/// fits the largest frame.
fn layout(film: &Film, (cols, rows): (u64, u64), scale: f64) -> (u64, u64, u64, u64) {
    let mut scale = if scale.is_finite() && scale > 0.0 { scale } else { 1.0 };
    let layout = |scale: f64| {
        let tw = (f64::from(film.width) * scale).round().max(1.0) as u64;
        let th = (f64::from(film.height) * scale).round().max(1.0) as u64;
        let w = cols * (tw + MARGIN) + MARGIN;
        let h = TITLE_ROW + rows * (th + LABEL_ROW + MARGIN) + MARGIN;
        (tw, th, w, h)
    };
    loop {
        let (tw, th, w, h) = layout(scale);
        if (w <= MAX_SIDE && h <= MAX_SIDE && w * h <= MAX_PIXELS) || (tw == 1 && th == 1) {
            break (tw, th, w, h);
        }
        scale *= 0.9;
    }
}

/// The title row: the title at the left (shortened to fit), and at the right, when a key frame is
/// shown (`any_key`) and there is room, the key's mark and the words `key frame`.
fn draw_title_row(pixmap: &mut Pixmap, title: &str, any_key: bool) {
    let w = u64::from(pixmap.width());
    let legend = "key frame";
    let (legend_w, legend_h) = text_size(legend, LABEL_PX);
    // The legend goes where it fits beside at least a few letters of the title.
    let legend_fits = legend_w + KEY_MARK + 4.0 + 40.0 <= (w - 2 * MARGIN) as f32;
    let legend_room = if any_key && legend_fits {
        legend_w + KEY_MARK + 16.0
    } else {
        0.0
    };
    let title_room = (w as f32 - 2.0 * MARGIN as f32 - legend_room).max(0.0);
    let title = fit_text(title, TITLE_PX, title_room);
    let (_, title_h) = text_size(&title, TITLE_PX);
    let title_y = MARGIN as f32 + (TITLE_ROW as f32 - MARGIN as f32 - title_h) * 0.5;
    draw_text(pixmap, &title, MARGIN as f32, title_y, TITLE_PX, rgba8(CONTACT_LABEL));
    if any_key && legend_fits {
        let lx = w as f32 - MARGIN as f32 - legend_w;
        let ly = MARGIN as f32 + (TITLE_ROW as f32 - MARGIN as f32 - legend_h) * 0.5;
        key_mark(pixmap, lx - 4.0 - KEY_MARK, ly + legend_h * 0.5);
        draw_text(pixmap, legend, lx, ly, LABEL_PX, rgba8(CONTACT_LABEL));
    }
}

/// Frame `f`'s number centred in the label row under its thumbnail (`tw` wide, its bottom-left corner
/// at `(x, y)`); a key frame's in amber after the key's mark.
fn draw_number(pixmap: &mut Pixmap, f: u32, is_key: bool, (x, y): (u64, u64), tw: u64) {
    let text = f.to_string();
    let (lw, lh) = text_size(&text, LABEL_PX);
    let mark = if is_key { KEY_MARK + 4.0 } else { 0.0 };
    let lx = x as f32 + (tw as f32 - lw - mark) * 0.5 + mark;
    let ly = y as f32 + (LABEL_ROW as f32 - lh) * 0.5;
    let label = if is_key { KEY_LABEL } else { CONTACT_LABEL };
    if is_key {
        key_mark(pixmap, lx - 4.0 - KEY_MARK, ly + lh * 0.5);
    }
    draw_text(pixmap, &text, lx.max(0.0), ly, LABEL_PX, rgba8(label));
}

/// The key frame's mark on a contact sheet: an amber diamond `KEY_MARK` px wide, its left corner at
/// `(x, y)`.
fn key_mark(pixmap: &mut Pixmap, x: f32, y: f32) {
    let r = f64::from(KEY_MARK) * 0.5;
    let (x, y) = (f64::from(x), f64::from(y));
    let diamond = [
        DVec2::new(x, y),
        DVec2::new(x + r, y - r),
        DVec2::new(x + 2.0 * r, y),
        DVec2::new(x + r, y + r),
    ];
    if let Some(p) = path(&diamond, true) {
        let paint = Paint {
            anti_alias: true,
            shader: tiny_skia::Shader::SolidColor(rgba8(KEY_LABEL)),
            ..Paint::default()
        };
        pixmap.fill_path(&p, &paint, FillRule::Winding, Transform::identity(), None);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paint::onion::tests::{MOVING, sheet};

    #[test]
    fn contact_sheet_lays_out_numbered_thumbnails() {
        let s = sheet(MOVING);
        let p = contact_sheet(&s, &[0, 5, 10], 2, 0.5);
        // 2 columns x 2 rows of 60 x 30 thumbnails, margins around and between, a label row under each,
        // under the title row.
        let (m, l, t) = (MARGIN as u32, LABEL_ROW as u32, TITLE_ROW as u32);
        assert_eq!(p.width(), 2 * 60 + 3 * m);
        assert_eq!(p.height(), t + 2 * (30 + l) + 3 * m);
        let bg = rgba8(CONTACT_BACKGROUND).premultiply().to_color_u8();
        let is_bg = |x: u32, y: u32| {
            let c = p.pixel(x, y).expect("inside");
            (c.red(), c.green(), c.blue()) == (bg.red(), bg.green(), bg.blue())
        };
        // The first thumbnail is the white film with the first key's dash scaled down.
        let c = p.pixel(m + 20, t + m + 20).expect("inside");
        assert_eq!((c.red(), c.green(), c.blue()), (255, 255, 255));
        assert!(
            p.pixel(m + 7, t + m + 15).expect("inside").red() < 100,
            "the dash, halved"
        );
        // Text under each thumbnail, none in the margins or the empty fourth cell; the keys' labels
        // (frames 0 and 10) in amber, the in-between's (5) in grey.
        let amber = |x: u32, y: u32| {
            let c = p.pixel(x, y).expect("inside");
            c.red() > 150 && c.blue() < c.red() / 2
        };
        for ((col, row), key) in [((0, 0), true), ((1, 0), false), ((0, 1), true)] {
            let (x0, y0) = (m + col * (60 + m), t + m + row * (30 + l + m) + 30);
            let text = (x0..x0 + 60).any(|x| (y0..y0 + l).any(|y| !is_bg(x, y)));
            assert!(text, "label under cell ({col}, {row})");
            let marked = (x0..x0 + 60).any(|x| (y0..y0 + l).any(|y| amber(x, y)));
            assert_eq!(marked, key, "key mark under cell ({col}, {row})");
        }
        // The title ("t") in the title row, and the legend of the key mark.
        assert!((m..m + 12).any(|x| (m..t).any(|y| !is_bg(x, y))), "the title");
        assert!(
            (p.width() / 2..p.width()).any(|x| (m..t).any(|y| amber(x, y))),
            "the legend's mark"
        );
        let (x0, y0) = (m + 60 + m, t + m + 30 + l + m);
        assert!(
            (x0..x0 + 60).all(|x| (y0..y0 + 30 + l).all(|y| is_bg(x, y))),
            "fourth cell empty"
        );
        // Fewer frames than columns: the sheet shrinks to them.
        assert_eq!(contact_sheet(&s, &[3], 8, 0.5).width(), 60 + 2 * m);
    }
}
