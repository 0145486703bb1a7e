//! Text on a pixmap: the embedded label font (Hack), a line's size, a line shortened to fit, and the
//! glyphs drawn by their coverage. The overviews' frame numbers, titles and legends are drawn with it.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use std::sync::OnceLock;
use tiny_skia::{Color, Pixmap, PremultipliedColorU8};

/// The type size of frame numbers and legends, in pixels.
pub(super) const LABEL_PX: f32 = 11.0;

/// The embedded label font (Hack, a monospace face legible at small sizes), parsed once.
fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(epaint_default_fonts::HACK_REGULAR).expect("embedded font parses"))
}

/// Draws `text` with its top-left corner at `(x, y)` (the line's ascent starts at `y`), `px` pixels
/// high, blending glyph coverage into the premultiplied pixmap (source-over). Pixels outside are skipped.
pub(super) fn draw_text(pixmap: &mut Pixmap, text: &str, x: f32, y: f32, px: f32, color: Color) {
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

/// Rounds premultiplied channels (0..=255 scale) to a valid pixel (colour channels at most alpha).
fn premultiplied([r, g, b, a]: [f32; 4]) -> PremultipliedColorU8 {
    let q = |v: f32| v.round().clamp(0.0, 255.0) as u8;
    let a = q(a);
    PremultipliedColorU8::from_rgba(q(r).min(a), q(g).min(a), q(b).min(a), a).expect("channels at most alpha")
}

/// Width and height of a single line of `text` at `px` (advances plus kerning; ascent minus descent).
pub(super) fn text_size(text: &str, px: f32) -> (f32, f32) {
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

/// `text` as it fits in `room` pixels at `px`: whole, or shortened at a char boundary with `…`.
pub(super) fn fit_text(text: &str, px: f32, room: f32) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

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
