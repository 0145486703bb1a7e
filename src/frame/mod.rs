//! The sheet at a frame → a [`Frame`]: every visible cel's geometry in frame pixels, in plane order.
//! Pure and infallible: a frame is a function of `(&Sheet, frame number, Options)`.
//!
//! This is where the per-frame stages meet: `skeleton` gives a bound cel's skeleton, `tween` each cel's
//! drawing (a bound cel's relative coordinates mapped through it by `geom::rubber::RubberSheet`), the
//! camera transform moves it into the frame, and whatever lies wholly outside the frame is dropped so
//! that nothing invisible is rasterised. Hidden surfaces need no sorting: planes are already bottom to
//! top (the paper's animator-specified visibility order), and each plane's paint lies under its own
//! ink.

mod camera;
mod skeleton;
mod tween;

pub use camera::{View, view_at};
pub use skeleton::skeleton_at;
pub use tween::cel_at;

use crate::model::{Drawing, Fill, Rgba, Sheet, Skeleton, Stroke};
use glam::{DAffine2, DVec2};

/// One cel's visible geometry in a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Plane {
    /// Index into `Sheet::cels`.
    pub cel: usize,
    pub fills: Vec<Fill>,
    pub strokes: Vec<Stroke>,
    /// The cel's skeleton in frame pixels, for a skeleton-bound cel when [`Options::skeletons`] is set.
    pub skeleton: Option<Skeleton>,
    /// A cel outside the chosen subset (`--cels`): its paint only hides what is below it.
    pub occluder: bool,
}

/// What a frame is composed for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options<'a> {
    /// Drop geometry wholly outside the frame (for rasterising; `eval` keeps everything).
    pub cull: bool,
    /// Keep each bound cel's skeleton (for `--show-skeletons` and `eval`).
    pub skeletons: bool,
    /// With a subset of cels (indices into `Sheet::cels`), the others are left out, or kept as
    /// occluders when `occlusion` is set.
    pub only: Option<&'a [usize]>,
    pub occlusion: bool,
}

impl Options<'_> {
    /// For rendering: culled, no skeletons, every cel.
    pub const RENDER: Options<'static> = Options {
        cull: true,
        skeletons: false,
        only: None,
        occlusion: true,
    };
}

/// A frame's geometry in frame pixels, ready to rasterise: planes bottom to top.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub number: u32,
    pub width: u32,
    pub height: u32,
    pub background: Option<Rgba>,
    pub planes: Vec<Plane>,
}

impl Frame {
    /// The frame drawn `s` times its size, each side at least a pixel: every point, stroke width and
    /// skeleton node times `s`, what a camera `s` times closer about the frame's top-left corner
    /// composes. For a picture shown smaller than 1:1 (`serve`'s `scale`), drawn at the size shown
    /// rather than resampled from the whole frame. `s` is taken as it is: 0 < `s` ≤ 1 is for callers
    /// to ensure.
    pub fn scaled(mut self, s: f64) -> Frame {
        let side = |n: u32| (f64::from(n) * s).round().max(1.0) as u32;
        self.width = side(self.width);
        self.height = side(self.height);
        let t = DAffine2::from_scale(DVec2::splat(s));
        for plane in &mut self.planes {
            for fill in &mut plane.fills {
                fill.points.iter_mut().for_each(|p| *p *= s);
            }
            for stroke in &mut plane.strokes {
                stroke.points.iter_mut().for_each(|p| *p *= s);
                stroke.width *= s;
            }
            plane.skeleton = plane.skeleton.take().map(|sk| sk.transformed(&t));
        }
        self
    }
}

/// Composes frame `number` of the sheet for rendering. Pure and infallible.
pub fn frame(sheet: &Sheet, number: u32) -> Frame {
    frame_with(sheet, number, Options::RENDER)
}

/// Composes frame `number` with the given options.
pub fn frame_with(sheet: &Sheet, number: u32, options: Options<'_>) -> Frame {
    let film = &sheet.film;
    let t = view_at(&sheet.camera, f64::from(number)).transform(film);
    let scale = t.matrix2.determinant().abs().sqrt();
    let bounds = (DVec2::ZERO, DVec2::new(f64::from(film.width), f64::from(film.height)));
    let planes = sheet
        .cels
        .iter()
        .enumerate()
        .filter_map(|(index, cel)| {
            let chosen = options.only.is_none_or(|only| only.contains(&index));
            if !chosen && !options.occlusion {
                return None;
            }
            let skeleton = skeleton_at(cel, f64::from(number));
            let drawing = cel_at(cel, f64::from(number), skeleton.as_ref());
            let mut plane = place(index, drawing, &t, scale, options.cull.then_some(bounds));
            if options.skeletons && chosen {
                plane.skeleton = skeleton.map(|sk| sk.transformed(&t));
            }
            if !chosen {
                plane.occluder = true;
                plane.strokes.clear();
            }
            let empty = plane.fills.is_empty() && plane.strokes.is_empty() && plane.skeleton.is_none();
            (!empty || !options.cull).then_some(plane)
        })
        .collect();
    Frame {
        number,
        width: film.width,
        height: film.height,
        background: film.background,
        planes,
    }
}

/// Cel `index` alone at frame `number`: culled, the other cels left out with their occlusion, on
/// transparency — an EXR cel layer, which a compositor re-stacks.
pub fn alone(sheet: &Sheet, number: u32, index: usize) -> Frame {
    let only = [index];
    let options = Options {
        cull: true,
        skeletons: false,
        only: Some(&only),
        occlusion: false,
    };
    let mut frame = frame_with(sheet, number, options);
    frame.background = None;
    frame
}

fn place(cel: usize, drawing: Drawing, t: &DAffine2, scale: f64, bounds: Option<(DVec2, DVec2)>) -> Plane {
    let mut fills = drawing.fills;
    for f in &mut fills {
        transform(&mut f.points, t);
    }
    if let Some(bounds) = bounds {
        fills.retain(|f| f.color.a > 0.0 && overlaps(&f.points, 0.0, bounds));
    }
    let mut strokes = drawing.strokes;
    for s in &mut strokes {
        transform(&mut s.points, t);
        s.width *= scale;
    }
    // Round joins and caps reach half a width past the points; one more pixel covers anti-aliasing.
    if let Some(bounds) = bounds {
        // Strokes thinner than a thousandth of a pixel are invisible (tiny-skia would draw a hairline).
        strokes.retain(|s| s.color.a > 0.0 && s.width >= 1e-3 && overlaps(&s.points, s.width * 0.5 + 1.0, bounds));
    }
    Plane {
        cel,
        fills,
        strokes,
        skeleton: None,
        occluder: false,
    }
}

fn transform(points: &mut [DVec2], t: &DAffine2) {
    for p in points {
        *p = t.transform_point2(*p);
    }
}

/// Whether the points' bounding box, grown by `margin`, touches the frame.
fn overlaps(points: &[DVec2], margin: f64, (lo, hi): (DVec2, DVec2)) -> bool {
    let (mut min, mut max) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for p in points {
        min = min.min(*p);
        max = max.max(*p);
    }
    min.x - margin < hi.x && max.x + margin > lo.x && min.y - margin < hi.y && max.y + margin > lo.y
}
