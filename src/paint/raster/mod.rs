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

use super::canvas::Canvas;
use super::{Word, overlay};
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

impl Pass {
    /// Each pass by its word (`--pass`), with a line of help.
    pub const WORDS: &'static [Word<Pass>] = &[
        ("composite", Pass::Composite, Some("paint and ink of every cel")),
        (
            "lines",
            Pass::Lines,
            Some("ink only, hidden lines removed by the cels' paint"),
        ),
        ("surfaces", Pass::Surfaces, Some("paint only")),
    ];
}

impl Raster {
    /// Each backend by its word (`--raster`).
    pub const WORDS: &'static [Word<Raster>] = &[("tiny-skia", Raster::TinySkia, None), ("vello", Raster::Vello, None)];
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

/// A frame's pixels within a box of it, `width` × `height` with its top-left corner at (`left`,
/// `top`): every pixel of the frame outside it is transparent. A cel's layer alone on transparency is
/// drawn so, only over the box its paint and ink can touch ([`raster_placed`]). The box's pixels are
/// the first of a frame-sized pixmap's, row after row ([`Placed::pixels`]), so pixmaps of one size
/// serve every image and go back to be reused ([`recycle`]).
pub struct Placed {
    pub pixmap: Pixmap,
    pub left: u32,
    pub top: u32,
    pub width: u32,
    pub height: u32,
}

impl Placed {
    /// The box's pixels, row after row, `width` to a row.
    pub fn pixels(&self) -> &[tiny_skia::PremultipliedColorU8] {
        &self.pixmap.pixels()[..self.width as usize * self.height as usize]
    }
}

/// Rasterises one pass of a frame, with vello, only over the box that what is drawn can touch when
/// the frame has no background (a cel alone, for an EXR layer): the pixels are the same as those of
/// [`raster_with`] in the box, and transparent outside it, but neither the raster nor the encoder
/// spends anything on the empty rest. Otherwise the whole frame, as [`raster_with`] draws it.
pub fn raster_placed(frame: &Frame, pass: Pass, backend: Raster) -> Placed {
    let whole = Area::whole(frame);
    let area = match backend {
        Raster::Vello if frame.background.is_none() => painted_area(frame, pass).unwrap_or(Area {
            width: 1,
            height: 1,
            ..whole
        }),
        _ => whole,
    };
    let pixmap = if area == whole {
        raster_with(frame, pass, backend)
    } else {
        vello::raster_area(frame, pass, area)
    };
    Placed {
        pixmap,
        left: area.left,
        top: area.top,
        width: area.width,
        height: area.height,
    }
}

/// A rectangle of a frame's pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Area {
    left: u32,
    top: u32,
    width: u32,
    height: u32,
}

impl Area {
    /// All of the frame.
    fn whole(frame: &Frame) -> Area {
        Area {
            left: 0,
            top: 0,
            width: frame.width,
            height: frame.height,
        }
    }
}

/// How far outside the geometry anti-aliasing (and flattening round caps and joins into segments)
/// may colour a pixel: one pixel is enough, two leave room.
const AREA_MARGIN: f64 = 2.0;

/// The pixels a pass of a frame can colour, from the very draws [`planes`] and [`overlays`] make:
/// the bounding box of every painting fill, every stroke widened by half its width (round joins and
/// caps stay within that of the polyline) and every dot, plus [`AREA_MARGIN`], within the frame.
/// Erasing fills only take away, so they do not count. `None` when nothing would be coloured.
fn painted_area(frame: &Frame, pass: Pass) -> Option<Area> {
    let mut bounds = Bounds {
        lo: DVec2::INFINITY,
        hi: DVec2::NEG_INFINITY,
    };
    planes(&mut bounds, frame, pass);
    overlays(&mut bounds, frame);
    let size = DVec2::new(f64::from(frame.width), f64::from(frame.height));
    let lo = (bounds.lo - AREA_MARGIN).floor().max(DVec2::ZERO);
    let hi = (bounds.hi + AREA_MARGIN).ceil().min(size);
    (lo.x < hi.x && lo.y < hi.y).then_some(Area {
        left: lo.x as u32,
        top: lo.y as u32,
        width: (hi.x - lo.x) as u32,
        height: (hi.y - lo.y) as u32,
    })
}

/// A canvas that only gathers the bounding box of what would be coloured.
struct Bounds {
    lo: DVec2,
    hi: DVec2,
}

impl Bounds {
    fn take(&mut self, points: &[DVec2], reach: f64) {
        if drawable(points) {
            for p in points {
                self.lo = self.lo.min(*p - reach);
                self.hi = self.hi.max(*p + reach);
            }
        }
    }
}

impl Canvas for Bounds {
    fn fill(&mut self, points: &[DVec2], _: Rgba, erase: bool) {
        if !erase {
            self.take(points, 0.0);
        }
    }
    fn stroke(&mut self, points: &[DVec2], _: bool, width: f32, _: Rgba) {
        self.take(points, f64::from(width) / 2.0);
    }
    fn dot(&mut self, center: DVec2, radius: f32, _: Rgba) {
        let r = f64::from(radius);
        self.lo = self.lo.min(center - r);
        self.hi = self.hi.max(center + r);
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
                        let placed = raster_placed(&frame, pass, backend);
                        for _ in 0..2 {
                            let mut old = Pixmap::new(41, 30).unwrap();
                            old.fill(tiny_skia::Color::from_rgba8(250, 10, 10, 200));
                            recycle(old);
                        }
                        let reused = raster_with(&frame, pass, backend);
                        let reused_placed = raster_placed(&frame, pass, backend);
                        assert_eq!(SPARE.with_borrow(Vec::len), 0, "the spares were taken");
                        assert!(fresh.data() == reused.data(), "{background} {backend:?} {pass:?}");
                        assert!(
                            placed.pixels() == reused_placed.pixels(),
                            "{background} {backend:?} {pass:?}"
                        );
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

    /// The box a pass can colour holds every coloured pixel of the whole frame's raster: fills, wide
    /// strokes with round caps, and skeleton overlays' dots, near and over the frame's edges; nothing
    /// drawn is no box.
    #[test]
    fn the_painted_area_holds_every_coloured_pixel() {
        let text = r#"film "x" { size 90 x 60 rate 24 frames 1 background none }
drawing a { fill (30,20) (50,22) (44,40) color #c848  stroke (10,50) (40,48) width 9 color #246 }
drawing b { stroke (70,-3) (95,30) width 4 color #a22  fill (60,5) (66,5) (66,11) color #0f0 }
drawing bar { stroke (0, 30) (0, 50) width 2 color #000 }
skeleton rest { core (45,50) (45,30)  plus (40,50) (40,30)  minus (50,50) (50,30) }
control moves {
  key 0 { core (45,50) (60,38)  plus (41,47) (56,35)  minus (49,53) (64,41) }
}
cel low { key 0 a }
cel high { key 0 b }
cel bound skeleton rest control moves { key 0 bar }
"#;
        let checked = crate::check("x.dope", text);
        let sheet = checked.sheet.unwrap_or_else(|| panic!("{:?}", checked.diagnostics));
        let options = crate::frame::Options {
            skeletons: true,
            ..crate::frame::Options::RENDER
        };
        let frame = crate::frame::frame_with(&sheet, 0, options);
        assert!(frame.planes.iter().any(|p| p.skeleton.is_some()));
        for pass in [Pass::Composite, Pass::Lines, Pass::Surfaces] {
            let whole = raster_with(&frame, pass, Raster::Vello);
            let area = painted_area(&frame, pass).expect("something is drawn");
            for (i, p) in whole.pixels().iter().enumerate() {
                let (x, y) = ((i % 90) as u32, (i / 90) as u32);
                let inside =
                    (area.left..area.left + area.width).contains(&x) && (area.top..area.top + area.height).contains(&y);
                assert!(inside || p.alpha() == 0, "{pass:?}: ({x}, {y}) outside {area:?}");
            }
        }
        let nothing = crate::frame::Frame {
            planes: Vec::new(),
            ..frame
        };
        assert_eq!(painted_area(&nothing, Pass::Composite), None);
        let placed = raster_placed(&nothing, Pass::Composite, Raster::Vello);
        assert_eq!((placed.width, placed.height), (1, 1));
        assert_eq!(placed.pixels()[0].alpha(), 0);
    }
}
