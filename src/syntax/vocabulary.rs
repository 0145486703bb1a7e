//! The language's keywords, in one table: each word, the grammar rule that parses it, the statements
//! it starts, how the formatter lays it out and how editors colour it. The parser's recovery and error
//! wording, the formatter, the language server's completion and the editor grammars (written by
//! `cargo run --example editor_grammars`) all read this table; the laws have theirs in
//! [`model::taper::LAWS`](crate::model::taper::LAWS). A new keyword is a row here and its `kw_` rule in
//! `grammar/dope.pest` (a test keeps the two equal).

use super::Rule;

/// How editors colour a keyword (the TextMate scopes and Vim groups of `editors/`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// Starts a top-level item that defines the name after it (`cel walk`): the name is a type's.
    Declares,
    /// Starts a top-level item without a name after it (`film`, `camera`, `include`).
    Item,
    /// Timing: a key, a play, where and how often (`key`, `play`, `at`, `times`).
    Timeline,
    /// Any other word of a statement (`stroke`, `width`, `rotate`).
    Other,
}

/// Where the formatter puts a keyword.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Inside its statement's line.
    Inline,
    /// At the start of a line of its own (`root` in a motion).
    Line,
    /// A key statement's line, whose time and name are aligned in columns through the block.
    Key,
    /// A skeleton piece's line (`core`, `plus`, `minus`), padded so the points line up.
    Piece,
}

/// An item written on one line whose options follow it (it ends without a `}`): an option keyword
/// met where an item should start belongs to the item before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OneLine {
    /// `drawing NAME from "file.svg"` and `drawings from "file.svg"`.
    Artwork,
    /// `control NAME from motion MOTION on SKELETON`.
    Motion,
    /// `sound NAME from "file.wav" at F`.
    Sound,
}

impl OneLine {
    /// The item as hints name it.
    pub fn item(self) -> &'static str {
        match self {
            OneLine::Artwork => "`drawing NAME from \"file.svg\"` (and `drawings from`)",
            OneLine::Motion => "`control NAME from motion MOTION on SKELETON`",
            OneLine::Sound => "`sound NAME from \"file.wav\" at F`",
        }
    }
}

/// One keyword of the language.
#[derive(Debug, Clone, Copy)]
pub struct Keyword {
    /// The word.
    pub word: &'static str,
    /// Other spellings the grammar accepts (`colour`).
    pub also: &'static [&'static str],
    /// The grammar's rule for it.
    pub(crate) rule: Rule,
    /// The statement (or item) rules it starts: each a line of its own in formatted text.
    pub(crate) starts: &'static [Rule],
    /// Whether it starts a top-level item (where the parser resumes after a syntax error), and so
    /// whether a block's missing `}` may be why it is out of place.
    pub item: bool,
    pub class: Class,
    pub layout: Layout,
    /// Whether completion offers it (the `x` of `size 640 x 360` it does not).
    pub completes: bool,
    /// The option of a one-line item it begins, and that option's rule (`scale` → `scale_opt`).
    pub(crate) option: Option<(OneLine, Rule)>,
}

impl Keyword {
    const fn new(word: &'static str, rule: Rule, class: Class) -> Keyword {
        Keyword {
            word,
            also: &[],
            rule,
            starts: &[],
            item: false,
            class,
            layout: Layout::Inline,
            completes: true,
            option: None,
        }
    }

    /// A keyword that begins an option of a one-line item.
    const fn option_of(self, item: OneLine, rule: Rule) -> Keyword {
        Keyword {
            option: Some((item, rule)),
            ..self
        }
    }

    /// A keyword that starts these statements.
    const fn starting(self, starts: &'static [Rule]) -> Keyword {
        Keyword { starts, ..self }
    }

    /// A keyword that starts a top-level item.
    const fn item(self, starts: &'static [Rule]) -> Keyword {
        Keyword {
            starts,
            item: true,
            ..self
        }
    }

    const fn laid_out(self, layout: Layout) -> Keyword {
        Keyword { layout, ..self }
    }

    /// Whether it begins a statement or a line of its own in formatted text.
    pub(crate) fn starts_line(&self) -> bool {
        self.layout != Layout::Inline
    }
}

use Class::{Declares, Item, Other, Timeline};

/// Every keyword, in the order completion offers them: top-level items first, then each item's
/// statements. `plus` and `minus` have two rules (a skeleton piece's own lines, and a motion's
/// boundary ratios on their bone's line), so two rows each.
pub const KEYWORDS: [Keyword; 65] = [
    Keyword::new("film", Rule::kw_film, Item).item(&[Rule::film]),
    Keyword::new("include", Rule::kw_include, Item).item(&[Rule::include]),
    Keyword::new("sound", Rule::kw_sound, Declares).item(&[Rule::sound]),
    Keyword::new("drawings", Rule::kw_drawings, Item).item(&[Rule::drawings_from]),
    Keyword::new("drawing", Rule::kw_drawing, Declares).item(&[Rule::drawing]),
    Keyword::new("skeleton", Rule::kw_skeleton, Declares).item(&[Rule::skeleton]),
    Keyword::new("control", Rule::kw_control, Declares).item(&[Rule::control]),
    Keyword::new("motion", Rule::kw_motion, Declares).item(&[Rule::motion]),
    Keyword::new("sequence", Rule::kw_sequence, Declares).item(&[Rule::sequence]),
    Keyword::new("cel", Rule::kw_cel, Declares).item(&[Rule::cel]),
    Keyword::new("camera", Rule::kw_camera, Item).item(&[Rule::camera, Rule::control_camera]),
    Keyword::new("size", Rule::kw_size, Other).starting(&[Rule::size_stmt]),
    Keyword {
        completes: false,
        ..Keyword::new("x", Rule::kw_x, Other)
    },
    Keyword::new("rate", Rule::kw_rate, Other).starting(&[Rule::rate_stmt]),
    Keyword::new("frames", Rule::kw_frames, Other).starting(&[Rule::frames_stmt]),
    Keyword::new("background", Rule::kw_background, Other).starting(&[Rule::background_stmt]),
    Keyword::new("none", Rule::kw_none, Other),
    Keyword::new("transparent", Rule::kw_transparent, Other),
    Keyword::new("verify", Rule::kw_verify, Other).starting(&[Rule::verify_stmt]),
    Keyword::new("audio", Rule::kw_audio, Other).starting(&[Rule::audio_stmt]),
    Keyword::new("gain", Rule::kw_gain, Other).option_of(OneLine::Sound, Rule::sound_gain),
    Keyword::new("trim", Rule::kw_trim, Other).option_of(OneLine::Sound, Rule::sound_trim),
    Keyword::new("from", Rule::kw_from, Other),
    Keyword::new("tolerance", Rule::kw_tolerance, Other).option_of(OneLine::Artwork, Rule::tolerance_opt),
    Keyword::new("scale", Rule::kw_scale, Other).option_of(OneLine::Artwork, Rule::scale_opt),
    Keyword::new("pen", Rule::kw_pen, Other).starting(&[Rule::pen_stmt]),
    Keyword::new("stroke", Rule::kw_stroke, Other).starting(&[Rule::stroke]),
    Keyword::new("closed", Rule::kw_closed, Other),
    Keyword::new("fill", Rule::kw_fill, Other).starting(&[Rule::fill]),
    Keyword::new("width", Rule::kw_width, Other),
    Keyword {
        also: &["colour"],
        ..Keyword::new("color", Rule::kw_color, Other)
    },
    Keyword::new("use", Rule::kw_use, Other).starting(&[Rule::use_stmt]),
    Keyword::new("translate", Rule::kw_translate, Other).option_of(OneLine::Artwork, Rule::translate_opt),
    Keyword::new("core", Rule::kw_core, Other).laid_out(Layout::Piece),
    Keyword::new("plus", Rule::kw_plus, Other).laid_out(Layout::Piece),
    Keyword::new("minus", Rule::kw_minus, Other).laid_out(Layout::Piece),
    Keyword::new("attach", Rule::kw_attach, Other),
    Keyword::new("length", Rule::kw_length, Timeline),
    Keyword::new("level", Rule::kw_level, Timeline),
    Keyword::new("key", Rule::kw_key, Timeline)
        .starting(&[Rule::key_stmt, Rule::control_key, Rule::camera_key, Rule::motion_key])
        .laid_out(Layout::Key),
    Keyword::new("rotate", Rule::kw_rotate, Other),
    Keyword::new("about", Rule::kw_about, Other),
    Keyword::new("hold", Rule::kw_hold, Timeline).starting(&[Rule::hold_stmt]),
    Keyword::new("play", Rule::kw_play, Timeline).starting(&[Rule::play_stmt]),
    Keyword::new("lipsync", Rule::kw_lipsync, Timeline).starting(&[Rule::lipsync_stmt, Rule::phoneme_map]),
    Keyword::new("at", Rule::kw_at, Timeline).option_of(OneLine::Motion, Rule::motion_at),
    Keyword::new("times", Rule::kw_times, Timeline).option_of(OneLine::Motion, Rule::motion_times),
    Keyword::new("pan", Rule::kw_pan, Other),
    Keyword::new("tilt", Rule::kw_tilt, Other),
    Keyword::new("zoom", Rule::kw_zoom, Other),
    Keyword::new("on", Rule::kw_on, Timeline),
    Keyword::new("speed", Rule::kw_speed, Timeline).option_of(OneLine::Motion, Rule::motion_speed),
    Keyword::new("amplitude", Rule::kw_amplitude, Timeline).option_of(OneLine::Motion, Rule::motion_amplitude),
    Keyword::new("mirror", Rule::kw_mirror, Timeline).option_of(OneLine::Motion, Rule::motion_mirror),
    Keyword::new("off", Rule::kw_off, Other),
    Keyword::new("blend", Rule::kw_blend, Other),
    Keyword::new("nodes", Rule::kw_nodes, Other).starting(&[Rule::motion_nodes]),
    Keyword::new("root", Rule::kw_root, Other)
        .laid_out(Layout::Line)
        .option_of(OneLine::Motion, Rule::motion_root_off),
    Keyword::new("bone", Rule::kw_bone, Other).starting(&[Rule::motion_bone]),
    Keyword::new("turn", Rule::kw_turn, Other),
    Keyword::new("stretch", Rule::kw_stretch, Other),
    Keyword::new("joints", Rule::kw_joints, Other),
    Keyword::new("positions", Rule::kw_positions, Other),
    Keyword::new("plus", Rule::kw_side_plus, Other),
    Keyword::new("minus", Rule::kw_side_minus, Other),
];

/// The first row of a word (any spelling), if it is a keyword.
pub fn keyword(word: &str) -> Option<&'static Keyword> {
    KEYWORDS.iter().find(|k| k.word == word || k.also.contains(&word))
}

/// The row of a grammar rule, if it is a keyword's.
pub(crate) fn keyword_of(rule: Rule) -> Option<&'static Keyword> {
    KEYWORDS.iter().find(|k| k.rule == rule)
}

/// The word of a keyword's rule (empty for a rule that is no keyword's).
pub(crate) fn word(rule: Rule) -> &'static str {
    keyword_of(rule).map_or("", |k| k.word)
}

/// Whether a rule's text is one statement (or item): a line of its own in formatted text.
pub(crate) fn is_statement(rule: Rule) -> bool {
    KEYWORDS.iter().any(|k| k.starts.contains(&rule))
}

/// The options of a one-line item, as rules, in table order.
pub(crate) fn options_of(item: OneLine) -> impl Iterator<Item = Rule> {
    KEYWORDS
        .iter()
        .filter_map(move |k| k.option.filter(|(i, _)| *i == item).map(|(_, r)| r))
}

/// The words that start a top-level item.
pub fn item_words() -> impl Iterator<Item = &'static str> {
    KEYWORDS.iter().filter(|k| k.item).map(|k| k.word)
}

/// Each keyword once, by its word, in table order.
pub fn words() -> impl Iterator<Item = &'static Keyword> {
    KEYWORDS
        .iter()
        .enumerate()
        .filter(|(i, k)| !KEYWORDS[..*i].iter().any(|e| e.word == k.word))
        .map(|(_, k)| k)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `kw_NAME = @{ "word" | "other" ~ … }` rules of the grammar: (NAME, spellings).
    fn grammar_keywords() -> Vec<(String, Vec<String>)> {
        let grammar = include_str!("../../grammar/dope.pest");
        grammar
            .lines()
            .filter_map(|line| {
                let (name, body) = line.split_once(" = @{")?;
                let name = name.trim().strip_prefix("kw_")?;
                let head = body.split('~').next().unwrap_or(body);
                let words = head.split('"').skip(1).step_by(2).map(str::to_string).collect();
                Some((name.to_string(), words))
            })
            .collect()
    }

    #[test]
    fn every_keyword_of_the_grammar_is_a_row_and_every_row_a_keyword_of_the_grammar() {
        let grammar = grammar_keywords();
        assert!(grammar.len() > 50, "read the grammar's keywords: {grammar:?}");
        for (name, words) in &grammar {
            let row = KEYWORDS
                .iter()
                .find(|k| format!("{:?}", k.rule) == format!("kw_{name}"))
                .unwrap_or_else(|| panic!("`kw_{name}` has no row in KEYWORDS"));
            let mut spellings = vec![row.word.to_string()];
            spellings.extend(row.also.iter().map(|s| s.to_string()));
            assert_eq!(&spellings, words, "`kw_{name}`");
        }
        assert_eq!(KEYWORDS.len(), grammar.len(), "a row whose rule is not in the grammar");
    }

    #[test]
    fn a_word_and_its_rule_find_the_same_row() {
        for k in words() {
            assert_eq!(keyword(k.word).unwrap().word, k.word);
            assert_eq!(keyword_of(k.rule).unwrap().word, k.word);
            assert_eq!(word(k.rule), k.word);
        }
        assert_eq!(keyword("colour").unwrap().word, "color");
        assert!(keyword("walk").is_none());
    }
}
