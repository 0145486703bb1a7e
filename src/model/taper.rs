//! Interpolation laws ("tapers", the paper's weighting functions of time) and Akima's smooth curves.
//!
//! A taper maps the normalised time `u` in `[0, 1]` of a key-to-key interval to the weight `s` of the
//! next key (`s = 0`: the earlier key's image, `s = 1`: the later one's). All tapers are exact at both
//! ends, so key images are reproduced exactly on their own frames.

/// An interpolation law between two keys.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Taper {
    /// `s = u`.
    Linear,
    /// `s = u²`; equals CSS `cubic-bezier(1/3, 0, 2/3, 1/3)` and Penner's / Lottie presets' easeInQuad.
    EaseIn,
    /// `s = 1 − (1 − u)²`; equals CSS `cubic-bezier(1/3, 2/3, 2/3, 1)` and easeOutQuad.
    EaseOut,
    /// `s = 3u² − 2u³` (smoothstep); equals CSS `cubic-bezier(1/3, 0, 2/3, 1)`.
    EaseInOut,
    /// CSS `cubic-bezier(x1, y1, x2, y2)`: the curve from (0,0) to (1,1) with those control points,
    /// `s = y(t)` where `x(t) = u`. CSS `ease` is `cubic-bezier(0.25, 0.1, 0.25, 1)`.
    CubicBezier { x1: f64, y1: f64, x2: f64, y2: f64 },
    /// CSS `steps(n, jump-end)`: `s = floor(n·u) / n` for `u < 1`, and 1 at `u = 1`.
    Steps(u32),
    /// `s = 0` until the next key (which then takes over): the image holds. CSS `steps(1, jump-end)`.
    Hold,
    /// Akima's smooth curve through all keys of the run (see [`Akima`]); the weight is `s = u` where a
    /// pairwise weight is needed.
    Smooth,
}

impl Taper {
    /// CSS `ease`.
    pub const EASE: Taper = Taper::CubicBezier {
        x1: 0.25,
        y1: 0.1,
        x2: 0.25,
        y2: 1.0,
    };

    /// The law a scene names with a word, without parameters (an alias included: `constant`).
    pub fn named(word: &str) -> Option<Taper> {
        law(word)?.taper()
    }

    /// The law as a scene writes it (`ease-in`, `steps(4)`, `cubic-bezier(…)`): the word of its row of
    /// [`LAWS`], with the parameters written out.
    pub fn text(self) -> String {
        let word = LAWS.iter().find(|l| l.writes(self)).map_or("", |l| l.word);
        match self {
            t if t == Taper::EASE => word.into(),
            Taper::CubicBezier { x1, y1, x2, y2 } => format!("{word}({x1}, {y1}, {x2}, {y2})"),
            Taper::Steps(n) => format!("{word}({n})"),
            _ => word.into(),
        }
    }

    /// The law's formula in words, as the README's table and each variant's doc give it (the language
    /// server's hover on a law).
    pub fn formula(self) -> String {
        match self {
            Taper::Linear => "s = u".into(),
            Taper::EaseIn => "s = u² (CSS cubic-bezier(1/3, 0, 2/3, 1/3), easeInQuad)".into(),
            Taper::EaseOut => "s = 1 − (1 − u)² (CSS cubic-bezier(1/3, 2/3, 2/3, 1), easeOutQuad)".into(),
            Taper::EaseInOut => "s = 3u² − 2u³ (smoothstep; CSS cubic-bezier(1/3, 0, 2/3, 1))".into(),
            Taper::CubicBezier { x1, y1, x2, y2 } if self == Taper::EASE => {
                format!("CSS ease: s = y(t) where x(t) = u on the Bézier (0,0) ({x1},{y1}) ({x2},{y2}) (1,1)")
            }
            Taper::CubicBezier { x1, y1, x2, y2 } => {
                format!("s = y(t) where x(t) = u on the Bézier (0,0) ({x1},{y1}) ({x2},{y2}) (1,1), as CSS")
            }
            Taper::Steps(n) => format!("s = ⌊{n}·u⌋ / {n}, and 1 at u = 1 (CSS steps({n}, jump-end))"),
            Taper::Hold => "s = 0 until the next key: the image holds (CSS steps(1, jump-end))".into(),
            Taper::Smooth => {
                "Akima's smooth curve through the positions at the keys of a run of three or more smooth keys \
                 (continuous in position and rate); s = u for two"
                    .into()
            }
        }
    }

    /// What an editor shows on a law (the language server's hover): the word, the formula, and what
    /// the weight does.
    pub fn hover(self, word: &str) -> String {
        format!(
            "**law `{word}`**\n\n`{}`\n\nthe weight of the next key at the interval's normalised time u: \
             an in-between point is a + (b − a)·s",
            self.formula()
        )
    }

    /// The weight of the later key at normalised time `u` (clamped to `[0, 1]`).
    pub fn weight(self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match self {
            Taper::Linear | Taper::Smooth => u,
            Taper::EaseIn => u * u,
            Taper::EaseOut => 1.0 - (1.0 - u) * (1.0 - u),
            Taper::EaseInOut => u * u * (3.0 - 2.0 * u),
            Taper::CubicBezier { x1, y1, x2, y2 } => cubic_bezier(x1, y1, x2, y2, u),
            Taper::Steps(n) => {
                if u >= 1.0 {
                    1.0
                } else {
                    let n = f64::from(n.max(1));
                    (u * n).floor() / n
                }
            }
            Taper::Hold => {
                if u >= 1.0 {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }
}

/// A law as the language spells it: one row per word a scene may write.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Law {
    /// The word (`ease-in`, `steps`).
    pub word: &'static str,
    /// What follows the word and what it means.
    pub form: LawForm,
    /// What completion offers (`steps(4)`).
    pub example: &'static str,
    /// Another spelling of a listed law (`constant` for `hold`): parsed and completed, left out of the
    /// hint that lists the laws and never written by [`Taper::text`].
    pub alias: bool,
}

/// What follows a law's word.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LawForm {
    /// Nothing: the word is the law.
    Word(Taper),
    /// `(x1, y1, x2, y2)`, checked by `resolve` (x in 0..1, y within the overshoot limit).
    CubicBezier,
    /// `(n)`, n ≥ 1, checked by `resolve`.
    Steps,
}

impl Law {
    const fn word(word: &'static str, taper: Taper) -> Law {
        Law {
            word,
            form: LawForm::Word(taper),
            example: word,
            alias: false,
        }
    }

    const fn alias(word: &'static str, taper: Taper) -> Law {
        Law {
            alias: true,
            ..Law::word(word, taper)
        }
    }

    /// The law the word names alone; `None` for one that takes parameters.
    pub fn taper(&self) -> Option<Taper> {
        match self.form {
            LawForm::Word(t) => Some(t),
            LawForm::CubicBezier | LawForm::Steps => None,
        }
    }

    /// The parameters as hints write them (`(n)`); empty for a word alone.
    pub fn params(&self) -> &'static str {
        match self.form {
            LawForm::Word(_) => "",
            LawForm::CubicBezier => "(x1, y1, x2, y2)",
            LawForm::Steps => "(n)",
        }
    }

    /// Whether parameters in parentheses follow the word (`steps(4)`): the formatter glues them on.
    pub fn takes_params(&self) -> bool {
        !matches!(self.form, LawForm::Word(_))
    }

    /// Whether this row is how [`Taper::text`] writes `taper`.
    fn writes(&self, taper: Taper) -> bool {
        !self.alias
            && match (self.form, taper) {
                (LawForm::Word(t), _) => t == taper,
                (LawForm::CubicBezier, Taper::CubicBezier { .. }) | (LawForm::Steps, Taper::Steps(_)) => true,
                _ => false,
            }
    }
}

/// Every law of the language, in the order hints list them: the one table the parser (the word a
/// `law_word` token holds), the error hints, the formatter, the language server's completion and hover,
/// and the generated editor grammars read. A new law is a row here (and its token in
/// `grammar/dope.pest`). `ease` comes before `cubic-bezier`, so [`Taper::text`] writes CSS `ease` as
/// its word.
pub const LAWS: [Law; 10] = [
    Law::word("linear", Taper::Linear),
    Law::word("ease-in", Taper::EaseIn),
    Law::word("ease-out", Taper::EaseOut),
    Law::word("ease-in-out", Taper::EaseInOut),
    Law::word("ease", Taper::EASE),
    Law {
        word: "cubic-bezier",
        form: LawForm::CubicBezier,
        example: "cubic-bezier(0.25, 0.1, 0.25, 1)",
        alias: false,
    },
    Law {
        word: "steps",
        form: LawForm::Steps,
        example: "steps(4)",
        alias: false,
    },
    Law::word("hold", Taper::Hold),
    Law::alias("constant", Taper::Hold),
    Law::word("smooth", Taper::Smooth),
];

/// The row of a word, if it is a law's.
pub fn law(word: &str) -> Option<&'static Law> {
    LAWS.iter().find(|l| l.word == word)
}

/// Solves `x(t) = u` on the Bézier's x polynomial (monotone because `x1, x2 ∈ [0, 1]`), then returns `y(t)`.
/// Newton steps from `t = u`, falling back to bisection; a fixed iteration count keeps it deterministic.
fn cubic_bezier(x1: f64, y1: f64, x2: f64, y2: f64, u: f64) -> f64 {
    if u <= 0.0 {
        return 0.0;
    }
    if u >= 1.0 {
        return 1.0;
    }
    // B(t) = 3(1-t)²t·p1 + 3(1-t)t²·p2 + t³ as a polynomial a t³ + b t² + c t.
    let coeffs = |p1: f64, p2: f64| {
        let c = 3.0 * p1;
        let b = 3.0 * (p2 - p1) - c;
        let a = 1.0 - c - b;
        (a, b, c)
    };
    let (ax, bx, cx) = coeffs(x1, x2);
    let (ay, by, cy) = coeffs(y1, y2);
    let x_of = |t: f64| ((ax * t + bx) * t + cx) * t;
    let dx_of = |t: f64| (3.0 * ax * t + 2.0 * bx) * t + cx;
    let mut t = u;
    let mut solved = false;
    for _ in 0..8 {
        let err = x_of(t) - u;
        if err.abs() < 1e-12 {
            solved = true;
            break;
        }
        let d = dx_of(t);
        if d.abs() < 1e-9 {
            break;
        }
        t -= err / d;
        if !(0.0..=1.0).contains(&t) {
            break;
        }
    }
    if !solved {
        let (mut lo, mut hi) = (0.0, 1.0);
        t = u;
        for _ in 0..60 {
            if x_of(t) < u {
                lo = t;
            } else {
                hi = t;
            }
            t = 0.5 * (lo + hi);
        }
    }
    ((ay * t + by) * t + cy) * t
}

/// The runs of consecutive `smooth` intervals that span three or more keys, as `(first, last)` key
/// indices (interval `i` joins keys `i` and `i + 1`). A run of one interval (two keys) is a straight
/// line, which the pairwise weight `s = u` already draws.
pub fn smooth_runs(intervals: &[Taper]) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut i = 0;
    while i < intervals.len() {
        if intervals[i] != Taper::Smooth {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < intervals.len() && intervals[j] == Taper::Smooth {
            j += 1;
        }
        if j - i >= 2 {
            runs.push((i, j));
        }
        i = j;
    }
    runs
}

/// Akima's (1970) piecewise cubic through points `(x_i, y_i)`, `x` strictly increasing.
///
/// Matches `scipy.interpolate.Akima1DInterpolator(method="akima")`, including its end rule: two
/// secant slopes are extrapolated past each end (`m₋₁ = 2m₀ − m₁`, `m₋₂ = 2m₋₁ − m₀`, and likewise on
/// the right). The slope at node i is `(|m_{i+1} − m_i|·m_{i−1} + |m_{i−1} − m_{i−2}|·m_i) /
/// (|m_{i+1} − m_i| + |m_{i−1} − m_{i−2}|)`; where that denominator is at most `1e-9 · max` of all
/// denominators (equal neighbouring slopes on both sides, the degenerate case) it is scipy's fill
/// `(m_{i−2} + m_{i+1}) / 2`. Two points give a straight line.
#[derive(Debug, Clone, PartialEq)]
pub struct Akima {
    x: Vec<f64>,
    /// The last node's value, returned exactly at and after the last node.
    y_last: f64,
    /// Per interval: `y = c0 + c1·h + c2·h² + c3·h³`, `h = x − x_i`.
    coeffs: Vec<[f64; 4]>,
}

impl Akima {
    /// `x` must be strictly increasing and as long as `y`, with at least two points (checked by callers).
    pub fn new(x: &[f64], y: &[f64]) -> Akima {
        let n = x.len();
        debug_assert!(n >= 2 && y.len() == n);
        let secants: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / (x[i + 1] - x[i])).collect();
        let slopes: Vec<f64> = if n == 2 {
            vec![secants[0]; 2]
        } else {
            // m[k] = secant k-2, padded with two extrapolated slopes on each side.
            let mut m = vec![0.0; n + 3];
            m[2..n + 1].copy_from_slice(&secants);
            m[1] = 2.0 * m[2] - m[3];
            m[0] = 2.0 * m[1] - m[2];
            m[n + 1] = 2.0 * m[n] - m[n - 1];
            m[n + 2] = 2.0 * m[n + 1] - m[n];
            let f1: Vec<f64> = (0..n).map(|i| (m[i + 3] - m[i + 2]).abs()).collect();
            let f2: Vec<f64> = (0..n).map(|i| (m[i + 1] - m[i]).abs()).collect();
            let max = (0..n).map(|i| f1[i] + f2[i]).fold(f64::NEG_INFINITY, f64::max);
            (0..n)
                .map(|i| {
                    let f12 = f1[i] + f2[i];
                    if f12 > 1e-9 * max {
                        (f1[i] * m[i + 1] + f2[i] * m[i + 2]) / f12
                    } else {
                        // scipy's fill, (m_{i−2} + m_{i+1}) / 2: the same as (m_{i−1} + m_i) / 2 where
                        // both differences are exactly 0, but not below the threshold, where the two
                        // would part by up to 1e-9 · max.
                        0.5 * (m[i] + m[i + 3])
                    }
                })
                .collect()
        };
        let coeffs = (0..n - 1)
            .map(|i| {
                let dx = x[i + 1] - x[i];
                let (t0, t1, m) = (slopes[i], slopes[i + 1], secants[i]);
                [
                    y[i],
                    t0,
                    (3.0 * m - 2.0 * t0 - t1) / dx,
                    (t0 + t1 - 2.0 * m) / (dx * dx),
                ]
            })
            .collect();
        Akima {
            x: x.to_vec(),
            y_last: y[n - 1],
            coeffs,
        }
    }

    /// The curve's value at `x`; outside the nodes it holds the end values.
    pub fn eval(&self, x: f64) -> f64 {
        let last = self.x.len() - 1;
        let i = match self.x.partition_point(|&xi| xi <= x) {
            0 => return self.coeffs[0][0],
            p if p > last => return self.y_last,
            p => p - 1,
        };
        let c = self.coeffs[i];
        let h = x - self.x[i];
        c[0] + h * (c[1] + h * (c[2] + h * c[3]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [Taper; 9] = [
        Taper::Linear,
        Taper::EaseIn,
        Taper::EaseOut,
        Taper::EaseInOut,
        Taper::EASE,
        Taper::CubicBezier {
            x1: 0.1,
            y1: -0.6,
            x2: 0.2,
            y2: 1.8,
        },
        Taper::Steps(4),
        Taper::Hold,
        Taper::Smooth,
    ];

    #[test]
    fn every_law_is_written_as_its_row_says() {
        for row in LAWS.iter().filter(|l| !l.alias) {
            if let Some(taper) = row.taper() {
                assert_eq!(taper.text(), row.word);
                assert_eq!(Taper::named(row.word), Some(taper));
            }
        }
        assert_eq!(Taper::named("constant"), Some(Taper::Hold));
        assert_eq!(Taper::Hold.text(), "hold", "an alias is never written");
        assert_eq!(Taper::Steps(3).text(), "steps(3)");
        let bezier = Taper::CubicBezier {
            x1: 0.5,
            y1: 0.0,
            x2: 1.0,
            y2: 1.5,
        };
        assert_eq!(bezier.text(), "cubic-bezier(0.5, 0, 1, 1.5)");
        assert!(
            Taper::named("steps").is_none(),
            "a law with parameters is no word alone"
        );
    }

    #[test]
    fn every_taper_is_exact_at_both_ends() {
        for t in ALL {
            assert_eq!(t.weight(0.0), 0.0, "{t:?}");
            assert_eq!(t.weight(1.0), 1.0, "{t:?}");
        }
    }

    #[test]
    fn quadratic_and_smoothstep_formulas() {
        assert_eq!(Taper::EaseIn.weight(0.5), 0.25);
        assert_eq!(Taper::EaseOut.weight(0.5), 0.75);
        assert_eq!(Taper::EaseInOut.weight(0.5), 0.5);
        assert!((Taper::EaseInOut.weight(0.25) - 0.15625).abs() < 1e-15);
    }

    #[test]
    fn named_eases_equal_their_cubic_bezier_forms() {
        let pairs = [
            (
                Taper::EaseIn,
                Taper::CubicBezier {
                    x1: 1.0 / 3.0,
                    y1: 0.0,
                    x2: 2.0 / 3.0,
                    y2: 1.0 / 3.0,
                },
            ),
            (
                Taper::EaseOut,
                Taper::CubicBezier {
                    x1: 1.0 / 3.0,
                    y1: 2.0 / 3.0,
                    x2: 2.0 / 3.0,
                    y2: 1.0,
                },
            ),
            (
                Taper::EaseInOut,
                Taper::CubicBezier {
                    x1: 1.0 / 3.0,
                    y1: 0.0,
                    x2: 2.0 / 3.0,
                    y2: 1.0,
                },
            ),
        ];
        for (named, bezier) in pairs {
            for i in 0..=100 {
                let u = i as f64 / 100.0;
                assert!((named.weight(u) - bezier.weight(u)).abs() < 1e-9, "{named:?} at {u}");
            }
        }
    }

    #[test]
    fn css_ease_matches_browser_values() {
        // Reference values of CSS `ease` (cubic-bezier(0.25, 0.1, 0.25, 1)), as computed by WebKit's UnitBezier.
        assert!((Taper::EASE.weight(0.5) - 0.8024033877399112).abs() < 1e-6);
        assert!((Taper::EASE.weight(0.25) - 0.4085).abs() < 1e-3);
    }

    #[test]
    fn steps_jump_at_the_end_of_each_step() {
        let s = Taper::Steps(4);
        assert_eq!(s.weight(0.24), 0.0);
        assert_eq!(s.weight(0.25), 0.25);
        assert_eq!(s.weight(0.99), 0.75);
        assert_eq!(Taper::Hold.weight(0.999), 0.0);
    }

    #[test]
    fn monotone_laws_are_monotone() {
        for t in [
            Taper::Linear,
            Taper::EaseIn,
            Taper::EaseOut,
            Taper::EaseInOut,
            Taper::EASE,
            Taper::Steps(3),
        ] {
            let mut prev = 0.0;
            for i in 0..=1000 {
                let w = t.weight(i as f64 / 1000.0);
                assert!(w >= prev - 1e-12, "{t:?}");
                prev = w;
            }
        }
    }

    #[test]
    fn akima_passes_through_its_nodes_and_is_linear_on_two() {
        let x = [0.0, 1.0, 3.0, 4.0, 7.0];
        let y = [0.0, 2.0, 1.0, 5.0, 4.0];
        let a = Akima::new(&x, &y);
        for (xi, yi) in x.iter().zip(y) {
            assert!((a.eval(*xi) - yi).abs() < 1e-12);
        }
        let line = Akima::new(&[0.0, 10.0], &[1.0, 3.0]);
        assert!((line.eval(2.5) - 1.5).abs() < 1e-12);
        assert_eq!(line.eval(-5.0), 1.0);
        assert_eq!(line.eval(50.0), 3.0);
    }

    fn assert_values(a: &Akima, at: &[f64], expected: &[f64]) {
        for (x, want) in at.iter().zip(expected) {
            let got = a.eval(*x);
            assert!((got - want).abs() < 1e-12, "at {x}: {got} != {want}");
        }
    }

    /// Values from `scipy.interpolate.Akima1DInterpolator(x, y, method="akima")`, scipy 1.17.1.
    #[test]
    fn akima_matches_scipy() {
        let a = Akima::new(&[0.0, 1.0, 3.0, 4.0, 7.0], &[0.0, 2.0, 1.0, 5.0, 4.0]);
        assert_values(
            &a,
            &[0.5, 2.0, 3.5, 5.5, 6.9],
            &[
                1.2678571428571428,
                1.490200348432056,
                2.9192360791532446,
                6.109669811320755,
                4.2426460517120885,
            ],
        );
        // Flat runs on both sides of a node: the degenerate case takes the mean of the two secants.
        let b = Akima::new(
            &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            &[0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0],
        );
        assert_values(&b, &[0.5, 2.5, 3.5, 4.5, 5.5], &[0.0, 0.5, 1.0, 1.0, 0.6875]);
        // Three keys, as a camera move with keys at 0, 120 and 239 has.
        let c = Akima::new(&[0.0, 120.0, 239.0], &[0.0, 108.0, -72.0]);
        assert_values(
            &c,
            &[30.0, 60.0, 180.0, 200.0],
            &[
                54.14180672268907,
                90.18907563025209,
                53.12866322999788,
                18.619024080220328,
            ],
        );
    }

    /// Nearly degenerate: at node 2 both slope differences are 4e-7, under scipy's `1e-9 · max` (max
    /// ≈ 1000), so the slope is scipy's fill `(m₀ + m₃)/2`, which differs from `(m₁ + m₂)/2` by 4e-7.
    /// Values from `scipy.interpolate.Akima1DInterpolator(x, y, method="akima")(at)`, scipy 1.17.1,
    /// numpy 2.4.6 (`pip install scipy` in a venv).
    #[test]
    fn akima_fills_a_degenerate_node_as_scipy_does() {
        let a = Akima::new(
            &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
            &[0.0, 0.0, 4e-7, 1000.0 + 4e-7, 2000.0, 2000.0],
        );
        let at = [0.5, 1.5, 2.25, 2.5, 2.75, 3.5, 4.5];
        let scipy = [
            -2.5000000019999992e-08,
            -62.499999775000006,
            179.68750038125,
            437.5000004,
            726.5625004187499,
            1500.000000275,
            2187.499999875,
        ];
        for (x, want) in at.iter().zip(scipy) {
            let got = a.eval(*x);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "at {x}: {got} != {want}"
            );
        }
    }

    #[test]
    fn smooth_runs_need_three_keys() {
        use Taper::{Linear as L, Smooth as S};
        assert_eq!(smooth_runs(&[L, S, L, S, S, S, L, S, S]), vec![(3, 6), (7, 9)]);
        assert_eq!(smooth_runs(&[S]), vec![]);
    }

    #[test]
    fn akima_keeps_collinear_data_straight() {
        let x = [0.0, 1.0, 2.0, 5.0, 6.0];
        let y: Vec<f64> = x.iter().map(|v| 2.0 * v + 1.0).collect();
        let a = Akima::new(&x, &y);
        for i in 0..=60 {
            let v = i as f64 / 10.0;
            assert!((a.eval(v) - (2.0 * v + 1.0)).abs() < 1e-12);
        }
    }
}
