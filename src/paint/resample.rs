//! The one box filter: a premultiplied pixmap resized by exact area weights (previews scaled down,
//! contact-sheet thumbnails).

use tiny_skia::Pixmap;

/// Rescales a pixmap by `factor` (finite, positive), deterministically: each output pixel is the exact
/// area-weighted mean of the source pixels it covers (a box filter; integer arithmetic on premultiplied
/// values). The output is `round(w·factor)` x `round(h·factor)`, at least 1x1; a factor that keeps the
/// size returns a copy.
pub fn scale(pixmap: &Pixmap, factor: f64) -> Pixmap {
    assert!(
        factor.is_finite() && factor > 0.0,
        "scale factor {factor} is not positive"
    );
    let size = |n: u32| ((f64::from(n) * factor).round().clamp(1.0, f64::from(u32::MAX))) as u32;
    resize(pixmap, size(pixmap.width()), size(pixmap.height()))
}

/// Resizes a pixmap to `ow` x `oh` (each at least 1) with the exact box filter of [`scale`]; the same
/// size returns a copy.
pub fn resize(pixmap: &Pixmap, ow: u32, oh: u32) -> Pixmap {
    let (w, h) = (pixmap.width(), pixmap.height());
    if (ow, oh) == (w, h) {
        return pixmap.clone();
    }
    let xs = box_weights(w, ow);
    let ys = box_weights(h, oh);
    let total = u64::from(w) * u64::from(h);
    let mut out = Pixmap::new(ow, oh).expect("scaled size is valid");
    let src = pixmap.data();
    let row = w as usize * 4;
    let data = out.data_mut();
    for (oy, ywts) in ys.iter().enumerate() {
        for (ox, xwts) in xs.iter().enumerate() {
            let mut sum = [0u64; 4];
            for &(sy, wy) in ywts {
                for &(sx, wx) in xwts {
                    let wgt = wy * wx;
                    let i = sy as usize * row + sx as usize * 4;
                    for (s, &v) in sum.iter_mut().zip(&src[i..i + 4]) {
                        *s += u64::from(v) * wgt;
                    }
                }
            }
            let o = (oy * ow as usize + ox) * 4;
            for (d, s) in data[o..o + 4].iter_mut().zip(sum) {
                // Rounding is monotonic, so each colour stays at most its alpha (valid premultiplied).
                *d = ((s + total / 2) / total) as u8;
            }
        }
    }
    out
}

/// For each of `m` output pixels along an axis of `n` source pixels, the source pixels it covers and by
/// how much, in units of `1/m` source pixel… scaled so that output pixel `o` spans `[o·n, (o+1)·n)` and
/// source pixel `s` spans `[s·m, (s+1)·m)`: the weights of one output pixel sum to `n`.
fn box_weights(n: u32, m: u32) -> Vec<Vec<(u32, u64)>> {
    let (n64, m64) = (u64::from(n), u64::from(m));
    (0..m64)
        .map(|o| {
            let (start, end) = (o * n64, (o + 1) * n64);
            let first = start / m64;
            let last = (end - 1) / m64;
            (first..=last)
                .map(|s| {
                    let overlap = end.min((s + 1) * m64) - start.max(s * m64);
                    (s as u32, overlap)
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use tiny_skia::{Color, PremultipliedColorU8};

    fn solid(w: u32, h: u32, c: Color) -> Pixmap {
        let mut p = Pixmap::new(w, h).unwrap();
        p.fill(c);
        p
    }

    #[test]
    fn scale_halves_sizes_and_averages_colours() {
        // Left 2x2 block red, right 2x2 block half the pixels blue, half transparent.
        let mut p = Pixmap::new(4, 2).unwrap();
        let red = PremultipliedColorU8::from_rgba(255, 0, 0, 255).unwrap();
        let blue = PremultipliedColorU8::from_rgba(0, 0, 255, 255).unwrap();
        for (i, px) in p.pixels_mut().iter_mut().enumerate() {
            let (x, y) = (i % 4, i / 4);
            *px = if x < 2 {
                red
            } else if (x + y) % 2 == 0 {
                blue
            } else {
                PremultipliedColorU8::TRANSPARENT
            };
        }
        let half = scale(&p, 0.5);
        assert_eq!((half.width(), half.height()), (2, 1));
        let px = half.pixels();
        assert_eq!(
            (px[0].red(), px[0].green(), px[0].blue(), px[0].alpha()),
            (255, 0, 0, 255)
        );
        // Premultiplied mean: half-covered blue, straight colour still pure blue.
        assert_eq!(
            (px[1].red(), px[1].green(), px[1].blue(), px[1].alpha()),
            (0, 0, 128, 128)
        );
        assert_eq!(px[1].demultiply().blue(), 255);

        // Factor 1 is a copy; sizes round; never below 1x1.
        assert_eq!(scale(&p, 1.0).data(), p.data());
        let odd = solid(5, 3, Color::from_rgba8(10, 20, 30, 255));
        let s = scale(&odd, 0.5);
        assert_eq!((s.width(), s.height()), (3, 2));
        assert!(
            s.pixels()
                .iter()
                .all(|c| (c.red(), c.green(), c.blue(), c.alpha()) == (10, 20, 30, 255))
        );
        let tiny = scale(&odd, 0.01);
        assert_eq!((tiny.width(), tiny.height()), (1, 1));
        // Upscaling by the same box rule keeps a solid colour solid.
        let big = scale(&odd, 2.0);
        assert_eq!((big.width(), big.height()), (10, 6));
        assert!(big.pixels().iter().all(|c| c.red() == 10 && c.alpha() == 255));
    }

    #[test]
    fn box_weights_cover_each_output_pixel() {
        for (n, m) in [(4, 2), (5, 3), (3, 5), (7, 1), (1, 4)] {
            for ws in box_weights(n, m) {
                assert_eq!(ws.iter().map(|w| w.1).sum::<u64>(), u64::from(n), "{n} → {m}");
            }
        }
        assert_eq!(box_weights(5, 3)[1], [(1, 1), (2, 3), (3, 1)]);
    }

    #[test]
    fn downscale_averages_areas() {
        let mut src = Pixmap::new(4, 2).expect("size");
        src.fill(Color::WHITE);
        for y in 0..2 {
            src.pixels_mut()[y * 4] = PremultipliedColorU8::from_rgba(0, 0, 0, 255).expect("valid");
        }
        let small = resize(&src, 2, 1);
        assert_eq!(small.pixel(0, 0).expect("inside").red(), 128);
        assert_eq!(small.pixel(1, 0).expect("inside").red(), 255);
    }
}
