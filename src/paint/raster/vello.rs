//! The fast backend: vello_cpu's u8 pipeline, single-threaded (frames are the unit of parallelism, in
//! `batch`), at a pinned SIMD level so bytes do not depend on the CPU. The background is vello's
//! clear colour; in a frame with a draw of another blend mode (the erasing passes: destination-out
//! in the lines pass and by occluders) vello isolates it under the whole scene, so erasing removes
//! ink and paint but never the background — what tiny-skia gets by drawing on a clear pixmap and
//! putting it over the background. Frames without such a draw are drawn straight onto the background,
//! which rounds some anti-aliased pixels a level differently, so an erasing pass keeps one such draw
//! even when all its erases were of an empty canvas ([`Canvas::erase_left_out`]).

use super::{Area, Canvas, Pass, drawable, overlays, planes};
use crate::frame::Frame;
use crate::model::Rgba;
use glam::DVec2;
use tiny_skia::Pixmap;
use vello_cpu::color::{AlphaColor, Srgb};
use vello_cpu::kurbo::{BezPath, Cap, Circle, Join, Shape, Stroke};
use vello_cpu::peniko::{BlendMode, Compose, Fill, Mix};
use vello_cpu::{
    Level, PixmapMut, RasterizerSettings, RenderContext, RenderMode, RenderSettings, Resources, TargetInit,
};

/// The SIMD level every frame is drawn at: AVX2 where the CPU has it, else the architecture's
/// baseline (SSE2 on x86-64). The two draw the same bytes because the vendored fearless_simd's AVX2
/// `mul_add` rounds as SSE2's does, a product and then a sum, instead of fusing them (a fused
/// multiply-add in vello's coverage arithmetic moved two pixels of the reference film's frame 0 by a
/// level: vendor/fearless_simd/PATCHED.md). AVX-512 is never taken: no emulator here can check it.
/// Unit tests below check that every level draws the recorded bytes, and `scripts/cpu_test.sh` that
/// files are the same on CPUs with and without AVX2.
fn level() -> Level {
    static LEVEL: std::sync::OnceLock<Level> = std::sync::OnceLock::new();
    *LEVEL.get_or_init(|| {
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        if let Some(avx2) = Level::new().as_avx2() {
            return Level::Avx2(avx2);
        }
        Level::baseline()
    })
}

/// A vello_cpu render context as a [`Canvas`].
struct Vello {
    ctx: RenderContext,
    path: BezPath,
    /// Whether this frame has put down the stand-in for erases left out ([`Canvas::erase_left_out`]).
    erases: bool,
}

fn paint(c: Rgba) -> AlphaColor<Srgb> {
    let unit = |v: f32| v.clamp(0.0, 1.0);
    AlphaColor::new([unit(c.r), unit(c.g), unit(c.b), unit(c.a)])
}

impl Vello {
    /// Loads `points` into the path buffer as tiny-skia would see them (`f32`); false when tiny-skia
    /// would not draw them.
    fn load(&mut self, points: &[DVec2], closed: bool) -> bool {
        if !drawable(points) {
            return false;
        }
        self.path.truncate(0);
        let at = |p: &DVec2| (f64::from(p.x as f32), f64::from(p.y as f32));
        self.path.move_to(at(&points[0]));
        for p in &points[1..] {
            self.path.line_to(at(p));
        }
        if closed {
            self.path.close_path();
        }
        true
    }
}

impl Canvas for Vello {
    fn fill(&mut self, points: &[DVec2], c: Rgba, erase: bool) {
        if self.load(points, true) {
            self.ctx.set_paint(paint(c));
            if erase {
                self.ctx.set_blend_mode(BlendMode::new(Mix::Normal, Compose::DestOut));
            }
            self.ctx.fill_path(&self.path);
            self.ctx.set_blend_mode(BlendMode::default());
        }
    }

    /// vello keeps the background apart from the drawing (and composites the drawing over it at the
    /// end) only when the frame has a draw with a blend mode; its u8 blending is not associative, so
    /// that choice moves anti-aliased pixels by a level. An erase left out of an empty canvas must not
    /// change it: one destination-out fill of a pixel's corner stands in for it — on the still empty
    /// canvas it removes nothing, and it costs one small strip instead of a blend over the frame.
    fn erase_left_out(&mut self, points: &[DVec2]) {
        if !self.erases && drawable(points) {
            self.erases = true;
            let corner = [DVec2::ZERO, DVec2::X, DVec2::Y];
            self.fill(&corner, Rgba::BLACK, true);
        }
    }

    fn stroke(&mut self, points: &[DVec2], closed: bool, width: f32, c: Rgba) {
        if self.load(points, closed) {
            self.ctx.set_paint(paint(c));
            self.ctx.set_stroke(
                Stroke::new(f64::from(width))
                    .with_join(Join::Round)
                    .with_caps(Cap::Round),
            );
            self.ctx.stroke_path(&self.path);
        }
    }

    fn dot(&mut self, center: DVec2, radius: f32, c: Rgba) {
        let circle = Circle::new(
            (f64::from(center.x as f32), f64::from(center.y as f32)),
            f64::from(radius),
        );
        self.ctx.set_paint(paint(c));
        self.ctx.fill_path(&circle.to_path(0.1));
    }
}

pub(super) fn raster(frame: &Frame, pass: Pass) -> Pixmap {
    raster_at(frame, pass, level(), Area::whole(frame))
}

/// The pixels of `area` of the frame, drawn as the whole frame would be, as the first pixels of a
/// frame-sized pixmap (`area.width` to a row): vello's scene is the whole frame, and rasterising it
/// at an offset into a target of the area's size fills only the area's wide tiles, with the same
/// bytes (a unit test below compares them).
pub(super) fn raster_area(frame: &Frame, pass: Pass, area: Area) -> Pixmap {
    raster_at(frame, pass, level(), area)
}

thread_local! {
    /// Each worker's render context, reset for every frame (vello's buffers are kept, not its state).
    static CONTEXT: std::cell::RefCell<Option<Vello>> = const { std::cell::RefCell::new(None) };
}

fn raster_at(frame: &Frame, pass: Pass, level: Level, area: Area) -> Pixmap {
    // The sheet keeps frames within 16384 pixels a side.
    let (w, h) = (frame.width as u16, frame.height as u16);
    // vello's `TargetInit::Clear` paints every pixel, so a recycled pixmap's old pixels never show.
    let mut pixmap = super::spare_pixmap(frame.width, frame.height);
    CONTEXT.with_borrow_mut(|slot| {
        let fits = slot.as_ref().is_some_and(|c| {
            (c.ctx.width(), c.ctx.height()) == (w, h)
                && std::mem::discriminant(&c.ctx.render_settings().level) == std::mem::discriminant(&level)
        });
        let canvas = match slot {
            Some(c) if fits => {
                c.ctx.reset();
                c.erases = false;
                c
            }
            _ => slot.insert(Vello {
                ctx: RenderContext::new_with(w, h, RenderSettings { level, num_threads: 0 }),
                path: BezPath::new(),
                erases: false,
            }),
        };
        draw(canvas, frame, pass, &mut pixmap, area);
    });
    pixmap
}

/// Draws the frame and rasterises `area` of it into the first pixels of `pixmap`, `area.width` to a row.
fn draw(canvas: &mut Vello, frame: &Frame, pass: Pass, pixmap: &mut Pixmap, area: Area) {
    let (w, h) = (area.width as u16, area.height as u16);
    let offset = (-(area.left as i32), -(area.top as i32));
    canvas.ctx.set_fill_rule(Fill::NonZero);
    planes(canvas, frame, pass);
    overlays(canvas, frame);
    canvas.ctx.flush();
    let bytes = 4 * area.width as usize * area.height as usize;
    let target = PixmapMut::new(w, h, &mut pixmap.data_mut()[..bytes]).expect("the area's bytes");
    let background = frame.background.map_or(AlphaColor::TRANSPARENT, paint);
    canvas.ctx.render_with(
        target,
        &mut Resources::new(),
        RasterizerSettings {
            render_mode: RenderMode::OptimizeSpeed,
            target_init: TargetInit::Clear(background),
            offset,
            ..RasterizerSettings::default()
        },
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// FNV-1a, 64 bits: a fixed hash of a frame's bytes.
    fn fnv(bytes: &[u8]) -> u64 {
        bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    }

    fn frames() -> Vec<(String, Frame, Pass)> {
        let text = include_str!("../../../scenes/reference.dope");
        let sheet = crate::check("scenes/reference.dope", text).sheet.expect("valid scene");
        let options = crate::frame::Options {
            cull: true,
            skeletons: true,
            only: Some(&[0]),
            occlusion: true,
        };
        let mut out = Vec::new();
        for number in [0, 118, 180] {
            let plain = crate::frame::frame(&sheet, number);
            out.push((format!("{number} composite"), plain.clone(), Pass::Composite));
            out.push((format!("{number} lines"), plain, Pass::Lines));
            let subset = crate::frame::frame_with(&sheet, number, options);
            out.push((format!("{number} subset"), subset, Pass::Composite));
        }
        // Frames whose every erase is of an empty canvas: the lines pass of one cel, and the top cel
        // with both cels below it as occluders.
        let top = [2];
        let alone = crate::frame::Options {
            cull: true,
            skeletons: false,
            only: Some(&top),
            occlusion: false,
        };
        let one = crate::frame::frame_with(&sheet, 118, alone);
        out.push(("118 one cel's lines".into(), one, Pass::Lines));
        let over = crate::frame::Options {
            occlusion: true,
            ..alone
        };
        let occluded = crate::frame::frame_with(&sheet, 118, over);
        out.push(("118 top cel over occluders".into(), occluded, Pass::Composite));
        out
    }

    /// What `raster` draws is the baseline's bytes whatever this CPU has: SSE2, SSE4.2 and AVX2 (with
    /// the vendored fearless_simd's unfused `mul_add`) draw the same bytes, and those are the ones
    /// recorded here (hashes of the reference film's frames 0, 118 and 180: the composite, the lines
    /// pass and a `--cels` subset with occluders and skeletons). AVX-512, which is never used, is
    /// compared and reported, not required to agree.
    #[test]
    fn frames_are_drawn_at_the_pinned_level_with_the_recorded_bytes() {
        let detected = Level::new();
        let mut levels = vec![("detected", detected)];
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        {
            levels.extend(detected.as_sse4_2().map(|l| ("sse4.2", Level::Sse4_2(l))));
            levels.extend(detected.as_avx2().map(|l| ("avx2", Level::Avx2(l))));
            levels.extend(detected.as_avx512().map(|l| ("avx512", Level::Avx512(l))));
        }
        let mut hashes = Vec::new();
        for (name, frame, pass) in frames() {
            let pinned = raster(&frame, pass);
            assert!(
                pinned.data() == raster_at(&frame, pass, Level::baseline(), Area::whole(&frame)).data(),
                "{name}: raster does not draw the baseline level's bytes"
            );
            for (level, l) in &levels {
                let other = raster_at(&frame, pass, *l, Area::whole(&frame));
                if !matches!(*level, "avx512" | "detected") {
                    assert!(other.data() == pinned.data(), "{name}: {level} draws other bytes");
                }
                let max = pinned
                    .data()
                    .iter()
                    .zip(other.data())
                    .map(|(a, b)| a.abs_diff(*b))
                    .max()
                    .unwrap_or(0);
                eprintln!("{name}: {level} differs from the pinned level by at most {max}");
            }
            hashes.push((name, fnv(pinned.data())));
        }
        eprintln!("{hashes:#x?}");
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        assert_eq!(hashes, RECORDED.map(|(n, h)| (n.to_string(), h)).to_vec());
    }

    /// AVX2 and the baseline draw the same bytes on every frame of the reference film, in the
    /// composite and the lines pass (where the erasing blend isolates the background): the fused
    /// multiply-add that made them differ is gone from the vendored fearless_simd. Runs where the CPU
    /// has AVX2; `scripts/cpu_test.sh` checks files under an emulated CPU without it.
    #[test]
    fn avx2_draws_the_baselines_bytes_on_every_reference_frame() {
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        if let Some(avx2) = Level::new().as_avx2() {
            let text = include_str!("../../../scenes/reference.dope");
            let sheet = crate::check("scenes/reference.dope", text).sheet.expect("valid scene");
            for number in 0..sheet.film.frames {
                let frame = crate::frame::frame(&sheet, number);
                for pass in [Pass::Composite, Pass::Lines] {
                    let at = |level| raster_at(&frame, pass, level, Area::whole(&frame));
                    let (base, wide) = (at(Level::baseline()), at(Level::Avx2(avx2)));
                    assert!(
                        base.data() == wide.data(),
                        "frame {number} {pass:?}: AVX2 draws other bytes"
                    );
                }
            }
        }
    }

    /// A cel alone on transparency rasterised over its painted box only has, in the box, the very
    /// bytes of the whole frame's raster, and the whole frame is empty outside it: the reference
    /// film's cels at five frames, in every pass (the lines pass erases through vello's blend layer).
    #[test]
    fn a_placed_raster_has_the_whole_frames_bytes() {
        let text = include_str!("../../../scenes/reference.dope");
        let sheet = crate::check("scenes/reference.dope", text).sheet.expect("valid scene");
        let mut cropped = 0;
        for number in [0, 60, 118, 180, 239] {
            for index in 0..sheet.cels.len() {
                let only = [index];
                let options = crate::frame::Options {
                    only: Some(&only),
                    ..crate::frame::Options::RENDER
                };
                let mut alone = crate::frame::frame_with(&sheet, number, options);
                alone.background = None;
                for pass in [Pass::Composite, Pass::Lines, Pass::Surfaces] {
                    let whole = raster(&alone, pass);
                    let placed = super::super::raster_placed(&alone, pass, super::super::Raster::Vello);
                    let (w, left, top) = (alone.width as usize, placed.left as usize, placed.top as usize);
                    let inner = placed.width as usize;
                    cropped += usize::from(placed.pixels().len() < whole.pixels().len());
                    for (y, row) in whole.pixels().chunks_exact(w).enumerate() {
                        let got = placed.pixels().chunks_exact(inner).nth(y.wrapping_sub(top));
                        for (x, p) in row.iter().enumerate() {
                            let inside = got.and_then(|g| g.get(x.wrapping_sub(left)));
                            let want = inside.copied().unwrap_or(tiny_skia::PremultipliedColorU8::TRANSPARENT);
                            assert!(*p == want, "frame {number} cel {index} {pass:?} at ({x}, {y})");
                        }
                    }
                }
            }
        }
        assert!(
            cropped >= 20,
            "the character and the tube are drawn over boxes: {cropped}"
        );
    }

    /// The pinned level's bytes on x86-64 (SSE2), recorded on the machine the README's numbers come from.
    const RECORDED: [(&str, u64); 11] = [
        ("0 composite", 0x1931cc043d9ef3a2),
        ("0 lines", 0x41721a66e3a34798),
        ("0 subset", 0x8fd2db70d03423c1),
        ("118 composite", 0xda39d665a7c658c9),
        ("118 lines", 0x30cc47d58a646b14),
        ("118 subset", 0x66bda910e792491),
        ("180 composite", 0xc7fcbf9909ba87e2),
        ("180 lines", 0x4721baa100b11c80),
        ("180 subset", 0x345344c612d84cf8),
        // Recorded before erases of an empty canvas were left out: leaving them out changes nothing.
        ("118 one cel's lines", 0x9aa2634d5147b7a4),
        ("118 top cel over occluders", 0x3fbac8d6105d97d1),
    ];
}
