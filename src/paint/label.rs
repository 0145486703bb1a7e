//! Where labels go on an overview so that none overprints another: the free place nearest each
//! label's anchor, found among the labels nearby on a grid, however many a sheet shows.

use glam::DVec2;
use std::collections::HashMap;

/// The labels placed on a sheet so far, indexed by a grid of [`Labels::CELL`]-pixel cells so that
/// finding a free place looks only at the labels nearby, however many keys the sheet shows.
#[derive(Default)]
pub(super) struct Labels {
    cells: HashMap<(i64, i64), Vec<usize>>,
    rects: Vec<[f64; 4]>,
}

impl Labels {
    const CELL: f64 = 32.0;
    /// Space kept between labels side by side (so `4` and `0` never read as `40`) and between lines.
    const GAP: (f64, f64) = (5.0, 1.0);
    /// How far a label may move from its anchor, in search rings of 2 px across and 3 px down.
    const RINGS: i64 = 60;

    fn cells_of(r: [f64; 4]) -> impl Iterator<Item = (i64, i64)> {
        let c = |v: f64| (v / Self::CELL).floor() as i64;
        let (x0, y0, x1, y1) = (c(r[0]), c(r[1]), c(r[2]), c(r[3]));
        (y0..=y1).flat_map(move |y| (x0..=x1).map(move |x| (x, y)))
    }

    pub(super) fn insert(&mut self, r: [f64; 4]) {
        for cell in Self::cells_of(r) {
            self.cells.entry(cell).or_default().push(self.rects.len());
        }
        self.rects.push(r);
    }

    /// Whether a `w` × `h` label at `p` keeps its distance from every placed one.
    fn free(&self, p: DVec2, (w, h): (f64, f64)) -> bool {
        let (gx, gy) = Self::GAP;
        let around = [p.x - gx, p.y - gy, p.x + w + gx, p.y + h + gy];
        !Self::cells_of(around).any(|cell| {
            self.cells.get(&cell).is_some_and(|ids| {
                ids.iter().any(|&i| {
                    let r = self.rects[i];
                    around[0] < r[2] && around[2] > r[0] && around[1] < r[3] && around[3] > r[1]
                })
            })
        })
    }

    /// The top-left corner nearest `want` (in rings of 2 px across and 3 px down, nearest first within a
    /// ring, at most [`Labels::RINGS`] rings out) where a `size` label lies on the canvas, a pixel in
    /// from its edges, and keeps its distance from every placed label; `None` when there is none.
    pub(super) fn place(&self, want: DVec2, (w, h): (f64, f64), (cw, ch): (u32, u32)) -> Option<DVec2> {
        let (cw, ch) = (f64::from(cw), f64::from(ch));
        let (max_x, max_y) = (cw - w - 1.0, ch - h - 1.0);
        if max_x < 1.0 || max_y < 1.0 {
            return None;
        }
        let start = DVec2::new(want.x.clamp(1.0, max_x), want.y.clamp(1.0, max_y));
        if self.free(start, (w, h)) {
            return Some(start);
        }
        let (sx, sy) = (2.0, 3.0);
        let rings = ((cw / sx).max(ch / sy).ceil() as i64 + 1).min(Self::RINGS);
        for k in 1..=rings {
            let mut best: Option<(f64, DVec2)> = None;
            let mut consider = |i: i64, j: i64| {
                let p = start + DVec2::new(i as f64 * sx, j as f64 * sy);
                if (1.0..=max_x).contains(&p.x) && (1.0..=max_y).contains(&p.y) && self.free(p, (w, h)) {
                    let d = p.distance_squared(want);
                    if best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, p));
                    }
                }
            };
            for i in -k..=k {
                consider(i, -k);
                consider(i, k);
            }
            for j in (1 - k)..k {
                consider(-k, j);
                consider(k, j);
            }
            if let Some((_, p)) = best {
                return Some(p);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_never_overlap_and_stay_on_the_canvas() {
        let (w, h) = (14.0, 9.0);
        let mut labels = Labels::default();
        // Forty labels all wanting the same place on a 64 x 48 canvas.
        while let Some(p) = labels.place(DVec2::new(30.0, 20.0), (w, h), (64, 48)) {
            assert!(
                p.x >= 1.0 && p.y >= 1.0 && p.x + w <= 63.0 && p.y + h <= 47.0,
                "{p} off the canvas"
            );
            for r in &labels.rects {
                assert!(
                    p.x >= r[2] + 1.0 || p.x + w + 1.0 <= r[0] || p.y >= r[3] + 1.0 || p.y + h + 1.0 <= r[1],
                    "{p} overlaps {r:?}"
                );
            }
            labels.insert([p.x, p.y, p.x + w, p.y + h]);
            assert!(labels.rects.len() < 40, "more labels than the canvas holds");
        }
        // The first is where it was wanted, the next nearby; then the canvas is full.
        let placed = &labels.rects;
        assert_eq!(placed[0][..2], [30.0, 20.0]);
        assert!(DVec2::new(placed[1][0], placed[1][1]).distance(DVec2::new(30.0, 20.0)) <= h + 3.0);
        assert!(placed.len() >= 6, "{} labels placed", placed.len());
        // On a large sheet, hundreds of labels wanting one place stay quick and apart: each looks only
        // at its neighbours and only so far.
        let mut many = Labels::default();
        let mut count = 0;
        for _ in 0..600 {
            if let Some(p) = many.place(DVec2::new(900.0, 500.0), (w, h), (1920, 1080)) {
                assert!(many.free(p, (w, h)));
                many.insert([p.x, p.y, p.x + w, p.y + h]);
                count += 1;
            }
        }
        assert!(count > 100, "{count} placed");
    }
}
