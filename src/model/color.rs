//! Colours: sRGB with straight alpha, as scenes write them (`#rrggbbaa`).

/// A colour in sRGB with straight (not premultiplied) alpha, each channel in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rgba {
    pub r: f32,
    pub g: f32,
    pub b: f32,
    pub a: f32,
}

impl Rgba {
    pub const BLACK: Rgba = Rgba {
        r: 0.0,
        g: 0.0,
        b: 0.0,
        a: 1.0,
    };
    pub const WHITE: Rgba = Rgba {
        r: 1.0,
        g: 1.0,
        b: 1.0,
        a: 1.0,
    };

    /// Channel-wise `self + (other − self)·s`, in sRGB values.
    pub fn lerp(self, other: Rgba, s: f64) -> Rgba {
        let s = s as f32;
        Rgba {
            r: self.r + (other.r - self.r) * s,
            g: self.g + (other.g - self.g) * s,
            b: self.b + (other.b - self.b) * s,
            a: self.a + (other.a - self.a) * s,
        }
    }

    /// Parses `#rgb`, `#rgba`, `#rrggbb` or `#rrggbbaa`.
    pub fn parse_hex(text: &str) -> Option<Rgba> {
        let hex = text.strip_prefix('#')?;
        if !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
            return None;
        }
        let digit = |i: usize| u8::from_str_radix(&hex[i..i + 1], 16).ok();
        let pair = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
        let (r, g, b, a) = match hex.len() {
            3 => (digit(0)? * 17, digit(1)? * 17, digit(2)? * 17, 255),
            4 => (digit(0)? * 17, digit(1)? * 17, digit(2)? * 17, digit(3)? * 17),
            6 => (pair(0)?, pair(2)?, pair(4)?, 255),
            8 => (pair(0)?, pair(2)?, pair(4)?, pair(6)?),
            _ => return None,
        };
        let f = |v: u8| f32::from(v) / 255.0;
        Some(Rgba {
            r: f(r),
            g: f(g),
            b: f(b),
            a: f(a),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_colours() {
        assert_eq!(Rgba::parse_hex("#fff"), Some(Rgba::WHITE));
        assert_eq!(Rgba::parse_hex("#000000"), Some(Rgba::BLACK));
        let c = Rgba::parse_hex("#ff000080").unwrap();
        assert!((c.a - 128.0 / 255.0).abs() < 1e-6 && c.r == 1.0);
        assert_eq!(Rgba::parse_hex("#12345"), None);
        assert_eq!(Rgba::parse_hex("#ggg"), None);
    }
}
