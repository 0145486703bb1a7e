//! A [`Frame`] → pixels: anti-aliased, painted bottom plane first, by one of two backends.
//!
//! Each plane paints its fills (non-zero winding) and then strokes its lines with round joins and caps,
//! so upper planes cover lower ones: the composite with hidden lines and surfaces removed by plane order.
//! The lines and surfaces passes keep ink or paint only; in the lines pass a plane's paint erases the
//! ink below it instead of covering it. Every path is rasterised exactly once.
//!
//! What is drawn is decided here, once ([`planes`], [`overlays`]), against the [`Canvas`] both backends
//! implement; a backend only says how a fill, a stroke and a dot are put down and how the background
//! goes under them. vello_cpu ([`vello`]) is the default, the fast one, which the goldens are made
//! with; tiny-skia ([`skia`]) is the reference backend it is measured against, within a stated
//! tolerance (README, `tests/raster_fidelity.rs`).

mod skia;
mod vello;

pub use skia::Skia;

use super::overlay;
use crate::frame::{Frame, Plane};
use crate::model::Rgba;
use glam::DVec2;
use tiny_skia::Pixmap;

/// Which image of the composite playback to produce (the paper's "composite line image with hidden
/// lines removed and a composite surface sequence", and their composite).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Pass {
    /// Paint and ink of every plane, bottom to top.
    #[default]
    Composite,
    /// Only ink (strokes); each plane's paint still hides the ink of the planes below: hidden lines removed.
    Lines,
    /// Only paint (fills), composited by plane order.
    Surfaces,
}

/// The rasteriser that turns a frame into pixels (`--raster`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Raster {
    /// tiny-skia: the reference backend, which `tests/raster_fidelity.rs` measures vello against, and
    /// what onion and contact sheets draw with.
    TinySkia,
    /// vello_cpu (its u8 pipeline, one thread per frame, SIMD level pinned): the default, which the
    /// goldens are made with — faster, and within the tolerance `tests/raster_fidelity.rs` states of
    /// tiny-skia.
    #[default]
    Vello,
}

/// A surface the raster draws on. Colours are straight (not premultiplied) RGBA.
pub trait Canvas {
    /// Fills a closed polygon with the non-zero rule; with `erase`, removes what lies below instead
    /// (destination-out), by the fill's coverage and alpha.
    fn fill(&mut self, points: &[DVec2], color: Rgba, erase: bool);
    /// Strokes a polyline `width` pixels wide with round joins and caps.
    fn stroke(&mut self, points: &[DVec2], closed: bool, width: f32, color: Rgba);
    /// Fills a disc.
    fn dot(&mut self, center: DVec2, radius: f32, color: Rgba);
    /// An erasing fill of `points` was left out because nothing is painted yet (see [`planes`]): the
    /// pixels stay as they are. A backend whose bytes depend on whether a frame erases at all says so
    /// here.
    fn erase_left_out(&mut self, _points: &[DVec2]) {}
}

/// Rasterises a frame's composite with the reference backend. The pixmap is premultiplied RGBA.
pub fn raster(frame: &Frame) -> Pixmap {
    raster_pass(frame, Pass::Composite)
}

/// Rasterises one pass of a frame with the reference backend.
pub fn raster_pass(frame: &Frame, pass: Pass) -> Pixmap {
    raster_with(frame, pass, Raster::TinySkia)
}

/// Rasterises one pass of a frame with a backend. Occluding planes (cels left out of a `--cels`
/// subset) only hide what is below them.
pub fn raster_with(frame: &Frame, pass: Pass, backend: Raster) -> Pixmap {
    match backend {
        Raster::TinySkia => skia::raster(frame, pass),
        Raster::Vello => vello::raster(frame, pass),
    }
}

thread_local! {
    /// Pixmaps handed back by [`recycle`] on this worker, for the next frame of the same size: a new
    /// 1080p pixmap is 8 MB of memory zeroed (or faulted in) only for vello's clear to paint over it.
    static SPARE: std::cell::RefCell<Vec<Pixmap>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// The most pixmaps a worker keeps for reuse: one frame's images with `--layers` and a few cels.
const SPARE_PIXMAPS: usize = 8;

/// Hands a frame's pixmap back once it is encoded, so the next frame rasterised on this thread can
/// reuse its memory. Its pixels are not kept: a reused pixmap is cleared by the raster. Spare pixmaps
/// of another size (an earlier scene's) are let go, so a worker never holds more than one frame size.
pub fn recycle(pixmap: Pixmap) {
    SPARE.with_borrow_mut(|spare| {
        spare.retain(|p| (p.width(), p.height()) == (pixmap.width(), pixmap.height()));
        if spare.len() < SPARE_PIXMAPS {
            spare.push(pixmap);
        }
    });
}

/// A pixmap of the size, recycled where one is spare (holding old pixels: the caller clears every
/// pixel), new otherwise.
fn spare_pixmap(width: u32, height: u32) -> Pixmap {
    SPARE
        .with_borrow_mut(|spare| {
            let i = spare.iter().position(|p| (p.width(), p.height()) == (width, height))?;
            Some(spare.swap_remove(i))
        })
        .unwrap_or_else(|| Pixmap::new(width, height).expect("sheet guarantees a valid frame size"))
}

/// Whether the pass erases (the lines pass, or occluders): hiding without painting removes what lies
/// below, and the background must not be removed with it, so it goes under the planes afterwards.
fn erases(frame: &Frame, pass: Pass) -> bool {
    pass == Pass::Lines || frame.planes.iter().any(|p| p.occluder)
}

/// What a plane does in a pass: (paints its fills, erases with its fills, inks its strokes).
fn roles(plane: &Plane, pass: Pass) -> (bool, bool, bool) {
    match (plane.occluder, pass) {
        (true, _) => (false, true, false),
        (false, Pass::Composite) => (true, false, true),
        (false, Pass::Lines) => (false, true, true),
        (false, Pass::Surfaces) => (true, false, false),
    }
}

/// The planes, bottom to top: per plane its fills (painting or erasing), then its strokes.
///
/// Erasing fills before anything is painted are left out: the canvas is still empty (the background
/// goes under afterwards in erasing passes), and erasing nothing leaves exactly nothing. In the lines
/// pass that is every fill of the planes below the first ink — the full-frame backdrop among them,
/// whose erase costs vello a blend over every pixel.
fn planes(canvas: &mut impl Canvas, frame: &Frame, pass: Pass) {
    let mut painted = false;
    for plane in &frame.planes {
        let (paint_fills, erase_fills, ink) = roles(plane, pass);
        if paint_fills || (erase_fills && painted) {
            for fill in &plane.fills {
                canvas.fill(&fill.points, fill.color, erase_fills);
            }
            painted |= paint_fills && !plane.fills.is_empty();
        } else if erase_fills {
            for fill in &plane.fills {
                canvas.erase_left_out(&fill.points);
            }
        }
        if ink {
            for stroke in &plane.strokes {
                canvas.stroke(&stroke.points, stroke.closed, stroke.width as f32, stroke.color);
            }
            painted |= !plane.strokes.is_empty();
        }
    }
}

/// Skeleton overlays (`--show-skeletons`), over every plane and the background.
fn overlays(canvas: &mut impl Canvas, frame: &Frame) {
    for sk in frame.planes.iter().filter_map(|p| p.skeleton.as_ref()) {
        overlay::skeleton(canvas, sk, true, true);
    }
}

/// Whether tiny-skia can draw a polyline (the rule [`super::path`] applies): two points or more whose
/// coordinates, as `f32`, are finite and span a finite box. Both backends skip the same paths.
fn drawable(points: &[DVec2]) -> bool {
    if points.len() < 2 {
        return false;
    }
    let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
    for p in points {
        let (x, y) = (p.x as f32, p.y as f32);
        if !x.is_finite() || !y.is_finite() {
            return false;
        }
        lo = [lo[0].min(x), lo[1].min(y)];
        hi = [hi[0].max(x), hi[1].max(y)];
    }
    (hi[0] - lo[0]).is_finite() && (hi[1] - lo[1]).is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A canvas that records what is put down.
    struct Log(Vec<&'static str>);

    impl Canvas for Log {
        fn fill(&mut self, _: &[DVec2], _: Rgba, erase: bool) {
            self.0.push(if erase { "erase" } else { "paint" });
        }
        fn stroke(&mut self, _: &[DVec2], _: bool, _: f32, _: Rgba) {
            self.0.push("ink");
        }
        fn dot(&mut self, _: DVec2, _: f32, _: Rgba) {
            self.0.push("dot");
        }
        fn erase_left_out(&mut self, _: &[DVec2]) {
            self.0.push("left out");
        }
    }

    /// In the lines pass the lowest plane's fills would erase an empty canvas: they are left out, and
    /// the upper plane's fills still erase the ink below them. The composite paints everything.
    #[test]
    fn erasing_before_anything_is_painted_is_left_out() {
        let text = r#"film "x" { size 48 x 32 rate 24 frames 1 background #fff }
drawing a { fill (4,4) (30,4) (30,28) (4,28) color #c84  stroke (2,30) (46,2) width 3 color #246 }
drawing b { fill (18,4) (44,4) (44,28) (18,28) color #48c  stroke (2,2) (46,30) width 5 color #a22 }
cel low { key 0 a }
cel high { key 0 b }
"#;
        let sheet = crate::check("x.dope", text).sheet.expect("valid scene");
        let frame = crate::frame::frame(&sheet, 0);
        let drawn = |pass| {
            let mut log = Log(Vec::new());
            planes(&mut log, &frame, pass);
            log.0
        };
        assert_eq!(drawn(Pass::Lines), ["left out", "ink", "erase", "ink"]);
        assert_eq!(drawn(Pass::Composite), ["paint", "ink", "paint", "ink"]);
        assert_eq!(drawn(Pass::Surfaces), ["paint", "paint"]);
    }

    /// A reused pixmap full of an earlier frame's paint gives the bytes of a new one, with both
    /// backends, on an opaque background and on transparency, in every pass.
    #[test]
    fn a_recycled_pixmap_shows_none_of_its_old_pixels() {
        std::thread::spawn(|| {
            for background in ["#fff", "none"] {
                let text = format!(
                    r#"film "x" {{ size 41 x 30 rate 24 frames 1 background {background} }}
drawing a {{ fill (4,4) (30,4) (30,26) (4,26) color #c848  stroke (2,28) (38,2) width 3 color #246 }}
cel only {{ key 0 a }}
"#
                );
                let sheet = crate::check("x.dope", &text).sheet.expect("valid scene");
                let frame = crate::frame::frame(&sheet, 0);
                for backend in [Raster::TinySkia, Raster::Vello] {
                    for pass in [Pass::Composite, Pass::Lines, Pass::Surfaces] {
                        let fresh = raster_with(&frame, pass, backend);
                        let mut old = Pixmap::new(41, 30).unwrap();
                        old.fill(tiny_skia::Color::from_rgba8(250, 10, 10, 200));
                        recycle(old);
                        let reused = raster_with(&frame, pass, backend);
                        assert_eq!(SPARE.with_borrow(Vec::len), 0, "the spare was taken");
                        assert!(fresh.data() == reused.data(), "{background} {backend:?} {pass:?}");
                    }
                }
            }
        })
        .join()
        .unwrap();
    }

    /// A worker keeps at most [`SPARE_PIXMAPS`] pixmaps, all of the last size handed back, and a
    /// recycled pixmap is reused for its size only.
    #[test]
    fn recycled_pixmaps_are_bounded_and_of_one_size() {
        std::thread::spawn(|| {
            for _ in 0..SPARE_PIXMAPS + 3 {
                recycle(Pixmap::new(4, 3).unwrap());
            }
            assert_eq!(SPARE.with_borrow(Vec::len), SPARE_PIXMAPS);
            recycle(Pixmap::new(5, 5).unwrap());
            assert_eq!(SPARE.with_borrow(Vec::len), 1, "the other size is let go");
            assert_eq!(spare_pixmap(4, 3).width(), 4);
            assert_eq!(SPARE.with_borrow(Vec::len), 1, "a new pixmap for a size with no spare");
            assert_eq!(spare_pixmap(5, 5).width(), 5);
            assert_eq!(SPARE.with_borrow(Vec::len), 0);
        })
        .join()
        .unwrap();
    }
}
