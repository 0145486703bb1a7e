//! The paper's INBETWEEN display (Figure 7(b)–(h)), which `inbetween onion` writes: many frames of a
//! sheet superimposed on one film-size canvas, in-betweens in a light tone and key frames (keys and
//! control frames of the drawn cels) in full colour with their frame number beside them; bound cels
//! show their skeleton cores as stick figures (boundaries hidden unless asked for, "to prevent
//! excessive clutter"); a positional offset per successive frame separates motion on the spot, and
//! trails join successive positions of points (Figure 7(h), `paint::trail`).
//!
//! A pure function of its arguments returning a premultiplied pixmap; nothing is written.

use super::label::Labels;
use super::text::{LABEL_PX, draw_text, text_size};
use super::trail::draw_trails;
use super::{Skia, color, line, overlay, path, rgba8};
use crate::frame::{self, Frame, Options, Plane};
use crate::model::{MAX_PIXELS, MAX_SIDE, Rgba, Sheet, Skeleton};
use glam::DVec2;
use std::collections::BTreeSet;
use tiny_skia::{Color, FillRule, Paint, Pixmap, Transform};

/// What [`onion`] superimposes and how.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OnionOptions {
    /// The frames to superimpose, ascending (the caller applies `--skip`).
    pub frames: Vec<u32>,
    /// Only these cels (indices into `Sheet::cels`); `None` = all.
    pub cels: Option<Vec<usize>>,
    /// Draw only the skeleton cores (stick figures) of bound cels, not the drawings.
    pub skeletons_only: bool,
    /// Also draw skeleton boundaries (hidden by default, as in the paper).
    pub boundaries: bool,
    /// Positional offset added per successive drawn frame: `frames[i]` is shifted by `i · offset`.
    pub offset: DVec2,
    /// Join successive positions of skeleton nodes (and, for unbound cels, of each stroke's first and
    /// last point) with smooth paths (Akima through the positions).
    pub trails: bool,
}

/// How strongly a frame's drawings are drawn: alpha multipliers of its ink (strokes) and paint (fills).
#[derive(Debug, Clone, Copy)]
struct Tone {
    ink: f32,
    paint: f32,
}

/// In-betweens: the light tone.
const LIGHT: Tone = Tone { ink: 0.25, paint: 0.08 };
/// Key frames: strokes in full colour, fills at a low alpha so in-betweens below stay visible.
const STRONG: Tone = Tone { ink: 1.0, paint: 0.35 };
/// The key frames' numbers.
const LABEL: (u8, u8, u8, u8) = (34, 34, 34, 255);

/// The INBETWEEN display: `options.frames` of the sheet superimposed on a film-size canvas over the
/// film's background (white when the film has none). Drawn bottom to top: in-between drawings (light),
/// key-frame drawings (full-colour ink, paint at a low alpha), trails, in-between stick figures (light),
/// key-frame stick figures, then the key frames' numbers (`number_key_frames`). A key frame is a key
/// of any drawn cel or a control frame of a drawn cel's control sequence. Deterministic.
pub fn onion(sheet: &Sheet, options: &OnionOptions) -> Pixmap {
    let ((canvas_w, canvas_h), base) = onion_canvas(sheet, options);
    let mut pixmap = Pixmap::new(canvas_w, canvas_h).expect("onion_canvas keeps the canvas within the limits");
    let background = color(sheet.film.background.unwrap_or(Rgba::WHITE), 1.0);
    pixmap.fill(background);
    let drawn: Vec<usize> = match &options.cels {
        Some(only) => (0..sheet.cels.len()).filter(|i| only.contains(i)).collect(),
        None => (0..sheet.cels.len()).collect(),
    };
    let cel_keys: Vec<(usize, BTreeSet<u32>)> = drawn.iter().map(|&c| (c, key_frames(sheet, c))).collect();
    let strong = |f: u32| cel_keys.iter().any(|(_, keys)| keys.contains(&f));

    let compose_options = Options {
        cull: true,
        skeletons: true,
        only: options.cels.as_deref(),
        occlusion: false,
    };
    let frames: Vec<(u32, DVec2, Frame)> = options
        .frames
        .iter()
        .enumerate()
        .map(|(i, &f)| {
            let shift = base + options.offset * i as f64;
            let mut frame = frame::frame_with(sheet, f, compose_options);
            shift_frame(&mut frame, shift);
            (f, shift, frame)
        })
        .collect();

    let mut paint = Paint {
        anti_alias: true,
        ..Paint::default()
    };
    if !options.skeletons_only {
        for want_strong in [false, true] {
            let tone = if want_strong { STRONG } else { LIGHT };
            for (_, _, frame) in frames.iter().filter(|(f, _, _)| strong(*f) == want_strong) {
                draw_drawings(&mut pixmap, frame, tone, &mut paint);
            }
        }
    }
    if options.trails {
        let shifts: Vec<(u32, DVec2)> = frames.iter().map(|(f, shift, _)| (*f, *shift)).collect();
        let only = options.cels.as_deref();
        draw_trails(&mut pixmap, sheet, &shifts, only, options.skeletons_only, &mut paint);
    }
    for want_strong in [false, true] {
        for (_, _, frame) in frames.iter().filter(|(f, _, _)| strong(*f) == want_strong) {
            for sk in frame.planes.iter().filter_map(|p| p.skeleton.as_ref()) {
                stick_figure(&mut pixmap, sk, want_strong, options.boundaries);
            }
        }
    }
    number_key_frames(
        &mut pixmap,
        &frames,
        &cel_keys,
        options.skeletons_only,
        background,
        &mut paint,
    );
    pixmap
}

/// The key frames' numbers, dark with a one-pixel halo of the background, beside their drawings
/// ([`label_anchor`]) of the cels whose keys they are (`cel_keys`). A number that would overprint
/// another goes to the nearest free place, with a leader line to its anchor, and is left out when the
/// canvas has no room left.
fn number_key_frames(
    pixmap: &mut Pixmap,
    frames: &[(u32, DVec2, Frame)],
    cel_keys: &[(usize, BTreeSet<u32>)],
    skeletons_only: bool,
    halo: Color,
    paint: &mut Paint,
) {
    let canvas = (pixmap.width(), pixmap.height());
    let mut placed = Labels::default();
    for (f, _, frame) in frames {
        let owners: Vec<usize> = cel_keys
            .iter()
            .rev()
            .filter(|(_, keys)| keys.contains(f))
            .map(|(c, _)| *c)
            .collect();
        if owners.is_empty() {
            continue; // an in-between: no number
        }
        let Some(anchor) = label_anchor(frame, &owners, skeletons_only) else {
            continue;
        };
        let text = f.to_string();
        let (w, h) = text_size(&text, LABEL_PX);
        let (w, h) = (f64::from(w), f64::from(h));
        let want = DVec2::new(anchor.x, anchor.y - h);
        // A label never overprints another: the free place nearest its anchor, with a leader line
        // back to the anchor when it had to move away; none when the canvas has no room left.
        let Some(at) = placed.place(want, (w, h), canvas) else {
            continue;
        };
        let (x, y) = (at.x, at.y);
        if at.distance(want) > h + 1.0 {
            let near = DVec2::new(anchor.x.clamp(x, x + w), anchor.y.clamp(y, y + h));
            if let Some(leader) = path(&[near, anchor], false) {
                paint.set_color(rgba8((LABEL.0, LABEL.1, LABEL.2, 110)));
                pixmap.stroke_path(&leader, paint, &line(1.0), Transform::identity(), None);
            }
        }
        placed.insert([x, y, x + w, y + h]);
        let (x, y) = (x as f32, y as f32);
        for (dx, dy) in [(-1.0, 0.0), (1.0, 0.0), (0.0, -1.0), (0.0, 1.0)] {
            draw_text(pixmap, &text, x + dx, y + dy, LABEL_PX, halo);
        }
        draw_text(pixmap, &text, x, y, LABEL_PX, rgba8(LABEL));
    }
}

/// The key frames of cel `cel`: its keys and the control frames of its control sequence.
pub(super) fn key_frames(sheet: &Sheet, cel: usize) -> BTreeSet<u32> {
    let c = &sheet.cels[cel];
    let control = c.control.iter().flat_map(|ctl| ctl.keys.iter().map(|k| k.frame));
    c.keys.iter().map(|k| k.frame).chain(control).collect()
}

/// The onion sheet's canvas and where the first frame goes on it: the film's size grown by the whole
/// `--offset` run, so that no shifted frame falls off it (the first frame moved right or down when the
/// offset points left or up), as far as the largest frame ([`MAX_SIDE`], [`MAX_PIXELS`]) allows.
fn onion_canvas(sheet: &Sheet, options: &OnionOptions) -> ((u32, u32), DVec2) {
    let film = &sheet.film;
    let run = options.offset * options.frames.len().saturating_sub(1) as f64;
    let grow = |size: u32, by: f64| {
        let limit = MAX_SIDE.min(MAX_PIXELS / u64::from(film.width.max(film.height).max(1))) as f64;
        (f64::from(size) + by.abs().ceil()).min(limit.max(f64::from(size))) as u32
    };
    let (w, h) = (grow(film.width, run.x), grow(film.height, run.y));
    let (w, h) = if u64::from(w) * u64::from(h) > MAX_PIXELS {
        (film.width, film.height)
    } else {
        (w, h)
    };
    let base = DVec2::new(
        (-run.x).max(0.0).min(f64::from(w - film.width)),
        (-run.y).max(0.0).min(f64::from(h - film.height)),
    );
    ((w, h), base)
}

/// Moves every point of a frame (fills, strokes, skeleton) by `by`: its place on the onion sheet.
fn shift_frame(frame: &mut Frame, by: DVec2) {
    if by == DVec2::ZERO {
        return;
    }
    for plane in &mut frame.planes {
        for f in &mut plane.fills {
            f.points.iter_mut().for_each(|p| *p += by);
        }
        for s in &mut plane.strokes {
            s.points.iter_mut().for_each(|p| *p += by);
        }
        if let Some(sk) = &mut plane.skeleton {
            for piece in &mut sk.pieces {
                for line in [&mut piece.core, &mut piece.plus, &mut piece.minus] {
                    line.iter_mut().for_each(|p| *p += by);
                }
            }
        }
    }
}

/// A frame's fills then strokes per plane, bottom to top, with alphas scaled.
fn draw_drawings(pixmap: &mut Pixmap, frame: &Frame, tone: Tone, paint: &mut Paint) {
    for plane in &frame.planes {
        for fill in &plane.fills {
            if let Some(p) = path(&fill.points, true) {
                paint.set_color(color(fill.color, tone.paint));
                pixmap.fill_path(&p, paint, FillRule::Winding, Transform::identity(), None);
            }
        }
        for stroke in &plane.strokes {
            if let Some(p) = path(&stroke.points, stroke.closed) {
                paint.set_color(color(stroke.color, tone.ink));
                pixmap.stroke_path(&p, paint, &line(stroke.width as f32), Transform::identity(), None);
            }
        }
    }
}

/// The stick figure: core lines and node dots; boundaries thin when asked for.
fn stick_figure(pixmap: &mut Pixmap, sk: &Skeleton, strong: bool, boundaries: bool) {
    overlay::skeleton(&mut Skia::new(pixmap), sk, strong, boundaries);
}

/// Where a key frame's number goes (its baseline-left corner, before clamping into the canvas): beside
/// the tip (last core node of the first piece) of the top-most owning cel's skeleton, else above the
/// top-left of its drawing's bounding box; falling back to any plane of the frame.
fn label_anchor(frame: &Frame, owners: &[usize], skeletons_only: bool) -> Option<DVec2> {
    let anchor = |plane: &Plane| -> Option<DVec2> {
        if let Some(tip) = plane
            .skeleton
            .as_ref()
            .and_then(|sk| sk.pieces.first())
            .and_then(|p| p.core.last())
        {
            return Some(*tip + DVec2::new(5.0, -5.0));
        }
        if skeletons_only {
            return None;
        }
        let points = plane
            .strokes
            .iter()
            .flat_map(|s| s.points.iter())
            .chain(plane.fills.iter().flat_map(|f| f.points.iter()));
        let min = points.fold(DVec2::splat(f64::INFINITY), |m, p| m.min(*p));
        min.is_finite().then_some(min + DVec2::new(0.0, -3.0))
    };
    let by_owner = owners
        .iter()
        .filter_map(|&c| frame.planes.iter().find(|p| p.cel == c))
        .find_map(anchor);
    by_owner.or_else(|| frame.planes.iter().rev().find_map(anchor))
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// A 120 x 60 white film: a black 4 px dash moving from x 10..20 (frame 0) to 90..100 (frame 10).
    pub(crate) const MOVING: &str = r#"film "t" { size 120 x 60 frames 11 background #ffffff }
        drawing a { pen width 4 color #000000 stroke (10,30) (20,30) }
        drawing b { pen width 4 color #000000 stroke (90,30) (100,30) }
        cel c { key 0 a linear key 10 b }"#;

    /// A bound cel: a straight skeleton along y = 30 that stays put, with a drawing whose second stroke
    /// (y = 55) lies outside every quad.
    const BOUND: &str = r#"film "t" { size 120 x 80 frames 11 background #ffffff }
        skeleton rest { core (20,30) (60,30) (100,30) plus (20,20) (60,20) (100,20) minus (20,40) (60,40) (100,40) }
        control still { key 0 rest key 10 rest }
        drawing arm { pen width 3 color #000000 stroke (20,30) (100,30) stroke (30,55) (90,55) }
        cel c skeleton rest control still { key 0 arm }"#;

    pub(crate) fn sheet(text: &str) -> Sheet {
        crate::check("t.dope", text).sheet.expect("valid scene")
    }

    fn options(frames: impl IntoIterator<Item = u32>) -> OnionOptions {
        OnionOptions {
            frames: frames.into_iter().collect(),
            ..OnionOptions::default()
        }
    }

    /// Red channel at a pixel (premultiplied; the canvas is opaque).
    fn red(p: &Pixmap, x: u32, y: u32) -> u8 {
        p.pixel(x, y).expect("inside").red()
    }

    fn is_background(p: &Pixmap, x: u32, y: u32) -> bool {
        let c = p.pixel(x, y).expect("inside");
        (c.red(), c.green(), c.blue(), c.alpha()) == (255, 255, 255, 255)
    }

    #[test]
    fn keys_are_strong_and_inbetweens_light() {
        let s = sheet(MOVING);
        let p = onion(&s, &options(0..=10));
        assert_eq!((p.width(), p.height()), (120, 60));
        // Keys 0 and 10 in full black; the in-between at frame 5 (x 50..60) light grey.
        assert!(red(&p, 15, 30) < 40, "key 0: {}", red(&p, 15, 30));
        assert!(red(&p, 95, 30) < 40, "key 10: {}", red(&p, 95, 30));
        let light = red(&p, 55, 30);
        assert!((120..240).contains(&light), "in-between 5: {light}");
        // Nothing far from the path but the labels.
        assert!(is_background(&p, 60, 55));
        // Labels above the keys' drawings: dark pixels in the band above each key.
        let dark_in = |x0: u32, x1: u32| (x0..x1).any(|x| (8..27).any(|y| red(&p, x, y) < 128));
        assert!(dark_in(10, 30), "label 0 above the first key");
        assert!(dark_in(90, 118), "label 10 above the last key");
        assert!(!dark_in(40, 70), "no label over an in-between");
    }

    #[test]
    fn the_same_options_give_the_same_bytes() {
        let s = sheet(MOVING);
        let o = OnionOptions {
            trails: true,
            offset: DVec2::new(0.0, 1.5),
            ..options(0..=10)
        };
        assert_eq!(onion(&s, &o).data(), onion(&s, &o).data());
    }

    #[test]
    fn skeletons_only_draws_near_the_skeleton() {
        let s = sheet(BOUND);
        let with_drawing = onion(&s, &options([0, 5, 10]));
        assert!(
            red(&with_drawing, 60, 55) < 128,
            "the stroke outside the skeleton is drawn"
        );
        let o = OnionOptions {
            skeletons_only: true,
            ..options([0, 5, 10])
        };
        let p = onion(&s, &o);
        // The core (red bones) is drawn; the stroke at y = 55 is not.
        let c = p.pixel(40, 30).expect("inside");
        assert!(c.red() > 180 && c.green() < 120, "core in the bone colour: {c:?}");
        for y in 36..80 {
            for x in 0..120 {
                assert!(is_background(&p, x, y), "({x}, {y}) far below the skeleton is drawn");
            }
        }
        // Boundaries only on request.
        assert!(is_background(&p, 40, 20));
        let b = onion(
            &s,
            &OnionOptions {
                boundaries: true,
                ..o.clone()
            },
        );
        assert!(!is_background(&b, 40, 20), "boundary drawn");
    }

    #[test]
    fn trails_of_unbound_cels_are_left_out_with_skeletons_only() {
        // An unbound dash moving across below a still bound arm: its stroke-end trails run along y = 70.
        let text = r#"film "t" { size 120 x 80 frames 11 background #ffffff }
            skeleton rest { core (20,30) (60,30) (100,30) plus (20,20) (60,20) (100,20) minus (20,40) (60,40) (100,40) }
            control still { key 0 rest key 10 rest }
            drawing arm { pen width 3 color #000000 stroke (20,30) (100,30) }
            drawing a { pen width 2 color #000000 stroke (10,70) (14,70) }
            drawing b { pen width 2 color #000000 stroke (96,70) (100,70) }
            cel c skeleton rest control still { key 0 arm }
            cel dash { key 0 a linear key 10 b }"#;
        let s = sheet(text);
        let trails = |skeletons_only| {
            onion(
                &s,
                &OnionOptions {
                    trails: true,
                    skeletons_only,
                    ..options(0..=10)
                },
            )
        };
        let with_drawings = trails(false);
        assert!(
            !is_background(&with_drawings, 55, 70),
            "the dash's trail is drawn with its drawings"
        );
        let p = trails(true);
        for x in 0..120 {
            assert!(
                is_background(&p, x, 70),
                "({x}, 70): a trail of a cel that is not drawn"
            );
        }
    }

    #[test]
    fn offset_shifts_successive_frames() {
        let s = sheet(MOVING);
        let plain = onion(&s, &options([0, 10]));
        let o = OnionOptions {
            offset: DVec2::new(0.0, 20.0),
            ..options([0, 10])
        };
        let shifted = onion(&s, &o);
        // Frame 0 (index 0) stays; frame 10 (index 1) moves 20 px down.
        assert!(red(&shifted, 15, 30) < 40);
        assert!(red(&plain, 95, 30) < 40 && is_background(&plain, 95, 50));
        assert!(red(&shifted, 95, 50) < 40 && is_background(&shifted, 95, 30));
    }

    #[test]
    fn trails_join_positions_where_no_frame_is() {
        let s = sheet(MOVING);
        let plain = onion(&s, &options([0, 10]));
        assert!(is_background(&plain, 55, 30), "nothing between the keys without trails");
        let o = OnionOptions {
            trails: true,
            ..options([0, 10])
        };
        let p = onion(&s, &o);
        let c = p.pixel(55, 30).expect("inside");
        assert!(
            c.blue() > c.red() && c.red() < 200,
            "a blue trail between the keys: {c:?}"
        );
        // Bound cels: each node's trail (a resting skeleton has none; the skeleton moves below).
        let moving = r#"film "t" { size 120 x 80 frames 11 background #ffffff }
            skeleton rest { core (20,30) (60,30) plus (20,20) (60,20) minus (20,40) (60,40) }
            control drop { key 0 rest key 10 { core (20,60) (60,60) plus (20,50) (60,50) minus (20,70) (60,70) } }
            drawing arm { pen width 3 color #000000 stroke (20,30) (60,30) }
            cel c skeleton rest control drop { key 0 arm }"#;
        let s = sheet(moving);
        let o = OnionOptions {
            trails: true,
            skeletons_only: true,
            ..options([0, 10])
        };
        let p = onion(&s, &o);
        let c = p.pixel(60, 45).expect("inside");
        assert!(c.blue() > c.red(), "a node's trail: {c:?}");
    }
}
