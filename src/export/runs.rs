//! A frame's image as runs of equal pixels, row by row: what the EXR encoder reads.
//!
//! Flat colour and empty pixels are most of a film, and the run coders (EXR's ZIP, PNG's `fast`) cost
//! in proportion to runs, not pixels. An EXR layer's runs are taken as soon as it is rasterised, while
//! its pixels are still in the cache, and its pixmap goes back for the next layer's raster: a frame
//! with `--layers` holds one pixmap and the six images' runs (a few hundred KB each), not six 8 MB
//! pixmaps read back from memory.

use crate::paint::Placed;
use tiny_skia::{Pixmap, PremultipliedColorU8};

/// An image the size of a frame as runs of equal premultiplied pixels: each row's runs, left to
/// right, as where each ends and its pixel.
pub struct Runs {
    width: u32,
    height: u32,
    /// Where each row's runs begin in `runs`, and then their end.
    rows: Vec<u32>,
    runs: Vec<(u32, PremultipliedColorU8)>,
}

impl Runs {
    /// The runs of a whole frame's pixmap.
    pub fn whole(pixmap: &Pixmap) -> Runs {
        let (w, h) = (pixmap.width(), pixmap.height());
        Runs::boxed(pixmap.pixels(), (0, 0, w, h), (w, h))
    }

    /// The runs of a frame of `size` of which a raster gives a box ([`Placed`]), every pixel outside
    /// it transparent (a cel alone).
    pub fn placed(placed: &Placed, size: (u32, u32)) -> Runs {
        let area = (placed.left, placed.top, placed.width, placed.height);
        Runs::boxed(placed.pixels(), area, size)
    }

    /// The runs of a frame of `size` whose box (`left`, `top`, `width`, `height`) holds `pixels`, row
    /// after row, every pixel outside it transparent. The empty pixels either side of the box join its
    /// own empty runs at its edges, so the runs are those of the whole frame's image. The box must lie
    /// within the frame.
    pub fn boxed(pixels: &[PremultipliedColorU8], area: (u32, u32, u32, u32), size: (u32, u32)) -> Runs {
        let (width, height) = size;
        let (left, top, inner, rows_in) = area;
        assert!(
            left + inner <= width && top + rows_in <= height && pixels.len() == (inner * rows_in) as usize,
            "the box lies within the frame"
        );
        let inner = inner as usize;
        let empty = PremultipliedColorU8::TRANSPARENT;
        let mut rows = Vec::with_capacity(height as usize + 1);
        let mut runs = Vec::new();
        for y in 0..height {
            rows.push(runs.len() as u32);
            let Some(row) = y.checked_sub(top).filter(|r| *r < rows_in) else {
                runs.push((width, empty));
                continue;
            };
            let pixels = &pixels[row as usize * inner..(row as usize + 1) * inner];
            // The run not yet given, which may go on into the next: first the empty run before the
            // pixmap. Runs within the pixmap's row are whole, so only its first can join it.
            let (mut start, mut end, mut value) = (0, left, empty);
            pixel_runs(pixels, |_, stop, p| {
                if p != value {
                    if end > start {
                        runs.push((end, value));
                    }
                    (start, value) = (end, p);
                }
                end = left + stop as u32;
            });
            if value == empty {
                runs.push((width, empty));
            } else {
                runs.push((end, value));
                if end < width {
                    runs.push((width, empty));
                }
            }
        }
        rows.push(runs.len() as u32);
        Runs {
            width,
            height,
            rows,
            runs,
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// Row `y`'s runs, left to right: where each ends (the next begins there) and its pixel.
    pub fn row(&self, y: usize) -> &[(u32, PremultipliedColorU8)] {
        &self.runs[self.rows[y] as usize..self.rows[y + 1] as usize]
    }
}

/// A row of pixels as runs of equal pixels, left to right: `each(start, end, pixel)`. The one walk
/// the run coders (EXR's ZIP, PNG's `fast`) share. Sixteen pixels are compared at a time (without
/// stopping early, so the comparison is vector instructions) until a group differs; most of a film's
/// pixels are in runs much longer than sixteen.
pub(super) fn pixel_runs(
    pixels: &[tiny_skia::PremultipliedColorU8],
    mut each: impl FnMut(usize, usize, tiny_skia::PremultipliedColorU8),
) {
    let mut x = 0;
    while x < pixels.len() {
        let p = pixels[x];
        let mut end = x + 1;
        while let Some(group) = pixels.get(end..end + 16) {
            if !group.iter().fold(true, |same, q| same & (*q == p)) {
                break;
            }
            end += 16;
        }
        end += pixels[end..].iter().take_while(|q| **q == p).count();
        each(x, end, p);
        x = end;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The runs of every row, rebuilt into pixels, are the pixmap's; no two neighbouring runs share a
    /// pixel (they are whole); and a pixmap placed in a larger frame gives the runs of that frame's
    /// whole image, for boxes against every edge and boxes whose edges are empty or coloured.
    #[test]
    fn runs_are_whole_and_a_placed_pixmap_gives_the_whole_frames() {
        let check = |runs: &Runs, pixmap: &Pixmap| {
            let w = pixmap.width() as usize;
            for (y, row) in pixmap.pixels().chunks_exact(w).enumerate() {
                let mut rebuilt = Vec::new();
                for &(end, p) in runs.row(y) {
                    rebuilt.resize(end as usize, p);
                }
                assert!(rebuilt == row, "row {y}");
                assert!(runs.row(y).windows(2).all(|r| r[0].1 != r[1].1), "row {y}: whole runs");
            }
        };
        for (i, cut) in super::super::test_pixmaps(200, false).iter().enumerate() {
            check(&Runs::whole(cut), cut);
            let (w, h) = (cut.width() + 7, cut.height() + 5);
            for at in [(0, 0), (3, 2), (7, 5), (0, 5), (7, 0)] {
                let mut whole = Pixmap::new(w, h).unwrap();
                for (y, row) in cut.pixels().chunks_exact(cut.width() as usize).enumerate() {
                    let start = (at.1 as usize + y) * w as usize + at.0 as usize;
                    whole.pixels_mut()[start..start + row.len()].copy_from_slice(row);
                }
                let placed = Runs::boxed(cut.pixels(), (at.0, at.1, cut.width(), cut.height()), (w, h));
                check(&placed, &whole);
                let same = (0..h as usize).all(|y| placed.row(y) == Runs::whole(&whole).row(y));
                assert!(same, "pixmap {i} at {at:?}");
            }
        }
    }
}
