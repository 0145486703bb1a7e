//! Click to source (a frame and a point on it → the stroke or fill drawn there, with its cel, drawing
//! and source): the frame is composed as `render` composes it and tested from the top down, as it is
//! painted — planes top to bottom, in each plane its strokes (ink, over the paint) last drawn first,
//! then its fills — so what is named is what the pixel shows.

use glam::DVec2;
use inbetween::diag::{LineIndex, Sources, Span};
use inbetween::frame;
use inbetween::model::{Cel, Sheet};

/// What lies under a point of a frame, and where the scene draws it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Hit {
    pub frame: u32,
    pub cel: String,
    /// The drawing the cel shows there (for in-betweens, the key drawing they leave).
    pub drawing: String,
    /// `stroke` or `fill`.
    pub kind: &'static str,
    /// Its index among the drawing's strokes (or fills), from 0.
    pub index: usize,
    /// The file that draws it (as the scene names it), and where: 1-based line and column.
    pub file: String,
    pub line: usize,
    pub column: usize,
    /// The text drawing it, 0-based lines and UTF-16 columns (the Language Server Protocol's
    /// positions), start and end.
    #[serde(skip)]
    pub range: ((u32, u32), (u32, u32)),
}

/// The topmost stroke or fill of frame `number` under the point `at` (frame pixels), if any.
pub fn hit(sheet: &Sheet, sources: &Sources, number: u32, at: DVec2) -> Option<Hit> {
    let composed = frame::frame(sheet, number);
    for plane in composed.planes.iter().rev() {
        let Some(cel) = sheet.cels.get(plane.cel) else {
            continue;
        };
        let stroke = plane
            .strokes
            .iter()
            .enumerate()
            .rev()
            // Antialiasing inks half a pixel past the edge; a hairline is still clickable.
            .find(|(_, s)| s.width > 0.0 && s.color.a > 0.0 && near(&s.points, s.closed, at, s.width / 2.0 + 0.5))
            .map(|(i, s)| ("stroke", i, s.span));
        let found = stroke.or_else(|| {
            plane
                .fills
                .iter()
                .enumerate()
                .rev()
                .find(|(_, f)| f.color.a > 0.0 && inside(&f.points, at))
                .map(|(i, f)| ("fill", i, f.span))
        });
        if let Some((kind, index, span)) = found {
            return Some(place(sources, number, cel, kind, index, span));
        }
    }
    None
}

fn place(sources: &Sources, number: u32, cel: &Cel, kind: &'static str, index: usize, span: Span) -> Hit {
    let text = sources.text(span.file);
    let lines = LineIndex::new(text);
    let (line, column) = lines.line_column(text, span.start as usize);
    let drawing = cel
        .keys
        .iter()
        .rev()
        .find(|k| k.frame <= number)
        .or(cel.keys.first())
        .map_or(String::new(), |k| k.drawing_name.clone());
    Hit {
        frame: number,
        cel: cel.name.clone(),
        drawing,
        kind,
        index,
        file: sources.name(span.file).to_string(),
        line,
        column,
        range: (
            lines.utf16_position(text, span.start as usize),
            lines.utf16_position(text, span.end as usize),
        ),
    }
}

/// Whether `at` is within `reach` of the polyline (a dot where it has one point).
fn near(points: &[DVec2], closed: bool, at: DVec2, reach: f64) -> bool {
    let close = closed.then(|| (points.last(), points.first()));
    let segments = points.windows(2).map(|w| (w[0], w[1]));
    let closing = close.into_iter().filter_map(|(a, b)| Some((*a?, *b?)));
    if points.len() == 1 {
        return points[0].distance(at) <= reach;
    }
    segments.chain(closing).any(|(a, b)| {
        let along = b - a;
        let t = if along.length_squared() > 0.0 {
            ((at - a).dot(along) / along.length_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (a + along * t).distance(at) <= reach
    })
}

/// Whether `at` is inside the closed outline by the non-zero winding rule, the rule fills are
/// painted with.
fn inside(points: &[DVec2], at: DVec2) -> bool {
    let mut winding = 0i32;
    for (i, &a) in points.iter().enumerate() {
        let b = points[(i + 1) % points.len()];
        let side = (b - a).perp_dot(at - a);
        if a.y <= at.y && b.y > at.y && side > 0.0 {
            winding += 1;
        } else if a.y > at.y && b.y <= at.y && side < 0.0 {
            winding -= 1;
        }
    }
    winding != 0
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = "film \"t\" {\n  size 100 x 100\n  frames 2\n}\n\
        drawing a {\n  fill (10, 10) (90, 10) (90, 90) (10, 90) color #ff0000\n  \
        stroke (0, 50) (100, 50) width 4 color #000000\n}\n\
        drawing b {\n  stroke (50, 0) (50, 100) width 2 color #0000ff\n}\n\
        cel under {\n  key 0 a\n}\ncel over {\n  key 0 b\n}\n";

    #[test]
    fn the_topmost_as_painted_is_named_with_its_line() {
        let checked = inbetween::check("t.dope", SCENE);
        let sheet = checked.sheet.expect("the scene checks");
        let at = |x, y| hit(&sheet, &checked.sources, 0, DVec2::new(x, y));
        let over = at(50.0, 50.0).unwrap();
        assert_eq!(
            (over.cel.as_str(), over.drawing.as_str(), over.kind),
            ("over", "b", "stroke")
        );
        assert_eq!((over.line, over.column), (10, 3));
        assert_eq!(over.range, ((9, 2), (9, 48)));
        let ink = at(20.0, 51.0).unwrap();
        assert_eq!((ink.cel.as_str(), ink.kind, ink.line), ("under", "stroke", 7));
        let paint = at(20.0, 20.0).unwrap();
        assert_eq!((paint.kind, paint.index, paint.line), ("fill", 0, 6));
        assert_eq!(at(5.0, 5.0), None);
    }

    #[test]
    fn winding_and_reach() {
        let square = [
            DVec2::new(0.0, 0.0),
            DVec2::new(10.0, 0.0),
            DVec2::new(10.0, 10.0),
            DVec2::new(0.0, 10.0),
        ];
        assert!(inside(&square, DVec2::new(5.0, 5.0)));
        assert!(!inside(&square, DVec2::new(15.0, 5.0)));
        assert!(near(&square, true, DVec2::new(-1.0, 5.0), 1.5));
        assert!(!near(&square, false, DVec2::new(-1.0, 5.0), 0.5));
        assert!(near(&square[..1], false, DVec2::new(0.5, 0.0), 1.0));
    }
}
