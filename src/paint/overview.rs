//! A sheet and chosen frames → one overview image: the paper's INBETWEEN display (frames superimposed)
//! or a contact sheet of thumbnails.
//!
//! [`onion`] is the paper's INBETWEEN display mode (Figure 7(b)–(h)): many frames superimposed on one
//! film-size canvas, in-betweens in a light tone and key frames (keys and control frames of the drawn
//! cels) in full colour with their frame number beside them; bound cels show their skeleton cores as
//! stick figures (boundaries hidden unless asked for, "to prevent excessive clutter"); a positional
//! offset per successive frame separates motion on the spot, and trails join successive positions of
//! points (Figure 7(h)). [`contact_sheet`] lays out rendered thumbnails in rows, each numbered.
//!
//! Both are pure functions of their arguments returning premultiplied pixmaps; nothing is written.

use super::{color, line, overlay, path, raster, resample};
use crate::frame::{self, Frame, Options, Plane};
use crate::model::{Akima, MAX_PIXELS, MAX_SIDE, Rgba, Sheet, Skeleton};
use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use glam::DVec2;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::OnceLock;
use tiny_skia::{Color, FillRule, Paint, Pixmap, PixmapPaint, PremultipliedColorU8, Transform};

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

/// Frame-number labels, in pixels.
const LABEL_PX: f32 = 11.0;
/// In-betweens: stroke and fill alpha multipliers (the light tone).
const LIGHT_INK: f32 = 0.25;
const LIGHT_PAINT: f32 = 0.08;
/// Key frames: strokes in full colour, fills at this alpha so in-betweens below stay visible.
const STRONG_PAINT: f32 = 0.35;
/// Trails: a blue distinct from the bones.
const TRAIL: (u8, u8, u8, u8) = (43, 108, 176, 200);
const LABEL: (u8, u8, u8, u8) = (34, 34, 34, 255);
/// Trail samples per pixel of chord between successive positions (at least 4 per interval).
const TRAIL_DENSITY: f64 = 0.5;

fn rgba8((r, g, b, a): (u8, u8, u8, u8)) -> Color {
    Color::from_rgba8(r, g, b, a)
}

/// The INBETWEEN display: `options.frames` of the sheet superimposed on a film-size canvas over the
/// film's background (white when the film has none). Drawn bottom to top: in-between drawings (light),
/// key-frame drawings (full-colour ink, paint at a low alpha), trails, in-between stick figures (light),
/// key-frame stick figures, then the key frames' numbers (dark, with a one-pixel halo of the background;
/// one that would overprint another goes to the nearest free place, with a leader line to its anchor,
/// and is left out when the canvas has no room left). A key frame is a key of any drawn cel or a
/// control frame of a drawn cel's control sequence. Deterministic.
pub fn onion(sheet: &Sheet, options: &OnionOptions) -> Pixmap {
    let film = &sheet.film;
    let (canvas, base) = onion_canvas(sheet, options);
    let (canvas_w, canvas_h) = canvas;
    let mut pixmap = Pixmap::new(canvas_w, canvas_h).expect("onion_canvas keeps the canvas within the limits");
    pixmap.fill(color(film.background.unwrap_or(Rgba::WHITE), 1.0));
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
            for (_, _, frame) in frames.iter().filter(|(f, _, _)| strong(*f) == want_strong) {
                let (ink, fills) = if want_strong {
                    (1.0, STRONG_PAINT)
                } else {
                    (LIGHT_INK, LIGHT_PAINT)
                };
                draw_drawings(&mut pixmap, frame, ink, fills, &mut paint);
            }
        }
    }
    if options.trails {
        draw_trails(&mut pixmap, sheet, options, base, &mut paint);
    }
    for want_strong in [false, true] {
        for (_, _, frame) in frames.iter().filter(|(f, _, _)| strong(*f) == want_strong) {
            for sk in frame.planes.iter().filter_map(|p| p.skeleton.as_ref()) {
                stick_figure(&mut pixmap, sk, want_strong, options.boundaries);
            }
        }
    }
    let halo = color(film.background.unwrap_or(Rgba::WHITE), 1.0);
    let mut placed = Labels::default();
    for (f, _, frame) in frames.iter().filter(|(f, _, _)| strong(*f)) {
        let owners: Vec<usize> = cel_keys
            .iter()
            .rev()
            .filter(|(_, keys)| keys.contains(f))
            .map(|(c, _)| *c)
            .collect();
        let Some(anchor) = label_anchor(frame, &owners, options.skeletons_only) else {
            continue;
        };
        let text = f.to_string();
        let (w, h) = text_size(&text, LABEL_PX);
        let (w, h) = (f64::from(w), f64::from(h));
        let want = DVec2::new(anchor.x, anchor.y - h);
        // A label never overprints another: the free place nearest its anchor, with a leader line
        // back to the anchor when it had to move away; none when the canvas has no room left.
        let Some(at) = placed.place(want, (w, h), (canvas_w, canvas_h)) else {
            continue;
        };
        let (x, y) = (at.x, at.y);
        if at.distance(want) > h + 1.0 {
            let near = DVec2::new(anchor.x.clamp(x, x + w), anchor.y.clamp(y, y + h));
            if let Some(leader) = path(&[near, anchor], false) {
                paint.set_color(rgba8((LABEL.0, LABEL.1, LABEL.2, 110)));
                pixmap.stroke_path(&leader, &paint, &line(1.0), Transform::identity(), None);
            }
        }
        placed.insert([x, y, x + w, y + h]);
        let (x, y) = (x as f32, y as f32);
        for (dx, dy) in [(-1.0, 0.0), (1.0, 0.0), (0.0, -1.0), (0.0, 1.0)] {
            draw_text(&mut pixmap, &text, x + dx, y + dy, LABEL_PX, halo);
        }
        draw_text(&mut pixmap, &text, x, y, LABEL_PX, rgba8(LABEL));
    }
    pixmap
}

/// The key frames of cel `cel`: its keys and the control frames of its control sequence.
fn key_frames(sheet: &Sheet, cel: usize) -> BTreeSet<u32> {
    let c = &sheet.cels[cel];
    let control = c.control.iter().flat_map(|ctl| ctl.keys.iter().map(|k| k.frame));
    c.keys.iter().map(|k| k.frame).chain(control).collect()
}

/// The labels placed on a sheet so far, indexed by a grid of [`Labels::CELL`]-pixel cells so that
/// finding a free place looks only at the labels nearby, however many keys the sheet shows.
#[derive(Default)]
struct Labels {
    cells: std::collections::HashMap<(i64, i64), Vec<usize>>,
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

    fn insert(&mut self, r: [f64; 4]) {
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
    fn place(&self, want: DVec2, (w, h): (f64, f64), (cw, ch): (u32, u32)) -> Option<DVec2> {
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
    let film = &sheet.film;
    let n = frames.len() as u64;
    let cols = u64::from(columns).clamp(1, n.max(1));
    let rows = n.div_ceil(cols);
    let mut scale = if scale.is_finite() && scale > 0.0 { scale } else { 1.0 };
    let layout = |scale: f64| {
        let tw = (f64::from(film.width) * scale).round().max(1.0) as u64;
        let th = (f64::from(film.height) * scale).round().max(1.0) as u64;
        let w = cols * (tw + MARGIN) + MARGIN;
        let h = TITLE_ROW + rows * (th + LABEL_ROW + MARGIN) + MARGIN;
        (tw, th, w, h)
    };
    let (tw, th, w, h) = loop {
        let (tw, th, w, h) = layout(scale);
        if (w <= MAX_SIDE && h <= MAX_SIDE && w * h <= MAX_PIXELS) || (tw == 1 && th == 1) {
            break (tw, th, w, h);
        }
        scale *= 0.9;
    };
    let mut pixmap = Pixmap::new(w as u32, h as u32).expect("sized within the frame limits");
    pixmap.fill(rgba8(CONTACT_BACKGROUND));
    let keys: BTreeSet<u32> = (0..sheet.cels.len()).flat_map(|c| key_frames(sheet, c)).collect();
    let legend = "key frame";
    let (legend_w, legend_h) = text_size(legend, LABEL_PX);
    // The legend goes where it fits beside at least a few letters of the title.
    let any_key = frames.iter().any(|f| keys.contains(f));
    let legend_fits = legend_w + KEY_MARK + 4.0 + 40.0 <= (w - 2 * MARGIN) as f32;
    // The title row: the title at the left, the legend of the key mark at the right when it is used.
    let legend_room = if any_key && legend_fits {
        legend_w + KEY_MARK + 16.0
    } else {
        0.0
    };
    let title_room = (w as f32 - 2.0 * MARGIN as f32 - legend_room).max(0.0);
    let title = fit_text(&film.title, TITLE_PX, title_room);
    let (_, title_h) = text_size(&title, TITLE_PX);
    let title_y = MARGIN as f32 + (TITLE_ROW as f32 - MARGIN as f32 - title_h) * 0.5;
    draw_text(
        &mut pixmap,
        &title,
        MARGIN as f32,
        title_y,
        TITLE_PX,
        rgba8(CONTACT_LABEL),
    );
    if any_key && legend_fits {
        let lx = w as f32 - MARGIN as f32 - legend_w;
        let ly = MARGIN as f32 + (TITLE_ROW as f32 - MARGIN as f32 - legend_h) * 0.5;
        key_mark(&mut pixmap, lx - 4.0 - KEY_MARK, ly + legend_h * 0.5);
        draw_text(&mut pixmap, legend, lx, ly, LABEL_PX, rgba8(CONTACT_LABEL));
    }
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
        let text = f.to_string();
        let is_key = keys.contains(&f);
        let (lw, lh) = text_size(&text, LABEL_PX);
        let mark = if is_key { KEY_MARK + 4.0 } else { 0.0 };
        let lx = x as f32 + (tw as f32 - lw - mark) * 0.5 + mark;
        let ly = (y + th) as f32 + (LABEL_ROW as f32 - lh) * 0.5;
        let label = if is_key { KEY_LABEL } else { CONTACT_LABEL };
        if is_key {
            key_mark(&mut pixmap, lx - 4.0 - KEY_MARK, ly + lh * 0.5);
        }
        draw_text(&mut pixmap, &text, lx.max(0.0), ly, LABEL_PX, rgba8(label));
    }
    pixmap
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

/// `text` as it fits in `room` pixels at `px`: whole, or shortened at a char boundary with `…`.
fn fit_text(text: &str, px: f32, room: f32) -> String {
    if text_size(text, px).0 <= room {
        return text.to_string();
    }
    let mut cut: Vec<char> = text.chars().collect();
    while !cut.is_empty() {
        cut.pop();
        let shorter: String = cut.iter().collect::<String>() + "…";
        if text_size(&shorter, px).0 <= room {
            return shorter;
        }
    }
    String::new()
}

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
fn draw_drawings(pixmap: &mut Pixmap, frame: &Frame, ink: f32, fills: f32, paint: &mut Paint) {
    for plane in &frame.planes {
        for fill in &plane.fills {
            if let Some(p) = path(&fill.points, true) {
                paint.set_color(color(fill.color, fills));
                pixmap.fill_path(&p, paint, FillRule::Winding, Transform::identity(), None);
            }
        }
        for stroke in &plane.strokes {
            if let Some(p) = path(&stroke.points, stroke.closed) {
                paint.set_color(color(stroke.color, ink));
                pixmap.stroke_path(&p, paint, &line(stroke.width as f32), Transform::identity(), None);
            }
        }
    }
}

/// The stick figure: core lines and node dots; boundaries thin when asked for.
fn stick_figure(pixmap: &mut Pixmap, sk: &Skeleton, strong: bool, boundaries: bool) {
    overlay::skeleton(&mut super::Skia::new(pixmap), sk, strong, boundaries);
}

/// What a trail follows: a skeleton node (cel, piece, node) or a stroke end (cel, stroke, last?).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Track {
    Node(usize, usize, usize),
    StrokeEnd(usize, usize, bool),
}

/// Trails through successive positions (offset included), Akima curves in x and y over the frame
/// number, sampled finely. Positions come from unculled frames so stroke indices are stable.
fn draw_trails(pixmap: &mut Pixmap, sheet: &Sheet, options: &OnionOptions, base: DVec2, paint: &mut Paint) {
    let unculled = Options {
        cull: false,
        skeletons: true,
        only: options.cels.as_deref(),
        occlusion: false,
    };
    let mut tracks: BTreeMap<Track, Vec<(f64, DVec2)>> = BTreeMap::new();
    let mut last_frame = None;
    for (i, &f) in options.frames.iter().enumerate() {
        if last_frame.is_some_and(|l| f <= l) {
            continue; // Akima needs strictly increasing frames
        }
        last_frame = Some(f);
        let shift = base + options.offset * i as f64;
        let frame = frame::frame_with(sheet, f, unculled);
        let t = f64::from(f);
        for plane in &frame.planes {
            match &plane.skeleton {
                Some(sk) => {
                    for (pi, piece) in sk.pieces.iter().enumerate() {
                        for (ni, node) in piece.core.iter().enumerate() {
                            tracks
                                .entry(Track::Node(plane.cel, pi, ni))
                                .or_default()
                                .push((t, *node + shift));
                        }
                    }
                }
                // With `--skeletons-only` nothing of an unbound cel is drawn, so neither are its trails.
                None if options.skeletons_only => {}
                None => add_stroke_ends(&mut tracks, plane, t, shift),
            }
        }
    }
    paint.set_color(rgba8(TRAIL));
    for positions in tracks.values() {
        if let Some(p) = trail_path(positions) {
            pixmap.stroke_path(&p, paint, &line(1.0), Transform::identity(), None);
        }
    }
}

fn add_stroke_ends(tracks: &mut BTreeMap<Track, Vec<(f64, DVec2)>>, plane: &Plane, t: f64, shift: DVec2) {
    for (si, stroke) in plane.strokes.iter().enumerate() {
        let (Some(first), Some(last)) = (stroke.points.first(), stroke.points.last()) else {
            continue;
        };
        tracks
            .entry(Track::StrokeEnd(plane.cel, si, false))
            .or_default()
            .push((t, *first + shift));
        if !stroke.closed && stroke.points.len() > 1 {
            tracks
                .entry(Track::StrokeEnd(plane.cel, si, true))
                .or_default()
                .push((t, *last + shift));
        }
    }
}

/// The smooth path through a track's positions; `None` for fewer than two or a point that never moves.
fn trail_path(positions: &[(f64, DVec2)]) -> Option<tiny_skia::Path> {
    if positions.len() < 2 || positions.iter().any(|(_, p)| !p.is_finite()) {
        return None;
    }
    let first = positions[0].1;
    if positions.iter().all(|(_, p)| p.distance(first) < 0.5) {
        return None;
    }
    let ts: Vec<f64> = positions.iter().map(|(t, _)| *t).collect();
    let xs: Vec<f64> = positions.iter().map(|(_, p)| p.x).collect();
    let ys: Vec<f64> = positions.iter().map(|(_, p)| p.y).collect();
    let (ax, ay) = (Akima::new(&ts, &xs), Akima::new(&ts, &ys));
    let mut points = vec![first];
    for w in positions.windows(2) {
        let ((t0, p0), (t1, p1)) = (w[0], w[1]);
        let n = ((p0.distance(p1) * TRAIL_DENSITY).ceil() as usize).clamp(4, 256);
        for k in 1..=n {
            let t = t0 + (t1 - t0) * k as f64 / n as f64;
            points.push(DVec2::new(ax.eval(t), ay.eval(t)));
        }
    }
    path(&points, false)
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

/// Rounds premultiplied channels (0..=255 scale) to a valid pixel (colour channels at most alpha).
fn premultiplied([r, g, b, a]: [f32; 4]) -> PremultipliedColorU8 {
    let q = |v: f32| v.round().clamp(0.0, 255.0) as u8;
    let a = q(a);
    PremultipliedColorU8::from_rgba(q(r).min(a), q(g).min(a), q(b).min(a), a).expect("channels at most alpha")
}

/// The embedded label font (Hack, a monospace face legible at small sizes), parsed once.
fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(epaint_default_fonts::HACK_REGULAR).expect("embedded font parses"))
}

/// Draws `text` with its top-left corner at `(x, y)` (the line's ascent starts at `y`), `px` pixels
/// high, blending glyph coverage into the premultiplied pixmap (source-over). Pixels outside are skipped.
fn draw_text(pixmap: &mut Pixmap, text: &str, x: f32, y: f32, px: f32, color: Color) {
    let font = font();
    let scale = PxScale::from(px);
    let scaled = font.as_scaled(scale);
    let baseline = y + scaled.ascent();
    let (w, h) = (pixmap.width() as i64, pixmap.height() as i64);
    let c = color.premultiply();
    let (cr, cg, cb, ca) = (c.red() * 255.0, c.green() * 255.0, c.blue() * 255.0, c.alpha());
    let pixels = pixmap.pixels_mut();
    let mut caret = x;
    let mut previous = None;
    for ch in text.chars() {
        let id = scaled.glyph_id(ch);
        if let Some(p) = previous {
            caret += scaled.kern(p, id);
        }
        previous = Some(id);
        let glyph = id.with_scale_and_position(scale, point(caret, baseline));
        caret += scaled.h_advance(id);
        let Some(outlined) = font.outline_glyph(glyph) else {
            continue;
        };
        let bounds = outlined.px_bounds();
        outlined.draw(|gx, gy, coverage| {
            let (px, py) = (bounds.min.x as i64 + i64::from(gx), bounds.min.y as i64 + i64::from(gy));
            if px < 0 || py < 0 || px >= w || py >= h || coverage <= 0.0 {
                return;
            }
            let k = coverage.min(1.0);
            let d = &mut pixels[(py * w + px) as usize];
            let keep = 1.0 - ca * k;
            *d = premultiplied([
                cr * k + f32::from(d.red()) * keep,
                cg * k + f32::from(d.green()) * keep,
                cb * k + f32::from(d.blue()) * keep,
                ca * k * 255.0 + f32::from(d.alpha()) * keep,
            ]);
        });
    }
}

/// Width and height of a single line of `text` at `px` (advances plus kerning; ascent minus descent).
fn text_size(text: &str, px: f32) -> (f32, f32) {
    let font = font();
    let scaled = font.as_scaled(PxScale::from(px));
    let mut width = 0.0;
    let mut previous = None;
    for ch in text.chars() {
        let id = scaled.glyph_id(ch);
        if let Some(p) = previous {
            width += scaled.kern(p, id);
        }
        width += scaled.h_advance(id);
        previous = Some(id);
    }
    (width, scaled.ascent() - scaled.descent())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 120 x 60 white film: a black 4 px dash moving from x 10..20 (frame 0) to 90..100 (frame 10).
    const MOVING: &str = r#"film "t" { size 120 x 60 frames 11 background #ffffff }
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

    fn sheet(text: &str) -> Sheet {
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

    #[test]
    fn downscale_averages_areas() {
        let mut src = Pixmap::new(4, 2).expect("size");
        src.fill(Color::WHITE);
        for y in 0..2 {
            src.pixels_mut()[y * 4] = PremultipliedColorU8::from_rgba(0, 0, 0, 255).expect("valid");
        }
        let small = resample::resize(&src, 2, 1);
        assert_eq!(small.pixel(0, 0).expect("inside").red(), 128);
        assert_eq!(small.pixel(1, 0).expect("inside").red(), 255);
    }

    #[test]
    fn draw_text_draws_digits_and_nothing_for_empty_text() {
        let blank = || {
            let mut p = Pixmap::new(40, 20).expect("size");
            p.fill(Color::WHITE);
            p
        };
        let mut p = blank();
        draw_text(&mut p, "12", 2.0, 2.0, 11.0, Color::BLACK);
        let inked = p.pixels().iter().filter(|c| c.red() < 200).count();
        assert!(inked > 10, "{inked} dark pixels");
        assert!(p.pixels().iter().all(|c| c.alpha() == 255 && c.red() == c.green()));
        let mut e = blank();
        draw_text(&mut e, "", 2.0, 2.0, 11.0, Color::BLACK);
        assert_eq!(e.data(), blank().data());
        // Clipped at the edges without panicking.
        draw_text(&mut e, "12", -5.0, 15.0, 11.0, Color::BLACK);
    }
}
