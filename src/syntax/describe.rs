//! pest's errors in people's words: "expected a key frame like `key 12 walk_a`", not "expected key_stmt".

use super::vocabulary::{self, item_words, keyword_of};
use super::{DopeParser, Rule};
use crate::diag::{Diagnostic, FileId, Span, edit_distance};
use crate::model::taper::LAWS;
use pest::Parser;
use pest::error::ErrorVariant;
use pest::error::InputLocation;
use std::borrow::Cow;

pub(super) fn syntax_error(file: FileId, src: &str, at: usize, variant: &ErrorVariant<Rule>) -> Diagnostic {
    let found = found_token(src, at);
    let end = if at >= src.len() { at } else { at + found.len().max(1) };
    let span = Span::new(file, at, end.min(src.len()));
    let expected = match variant {
        ErrorVariant::ParsingError { positives, .. } => {
            let mut words: Vec<Cow<'static, str>> = Vec::new();
            for rule in positives {
                let w = describe(*rule);
                if !words.contains(&w) {
                    words.push(w);
                }
            }
            // The closing brace reads best last: "expected `key`, `hold` or `}`".
            words.sort_by_key(|w| *w == describe(Rule::close));
            words
        }
        ErrorVariant::CustomError { message } => vec![Cow::Owned(message.clone())],
    };
    let expected: Vec<&str> = expected.iter().map(|w| w.as_ref()).collect();
    if expected.contains(&describe(Rule::item_alone).as_ref())
        && let Some(d) = trailing_option(file, src, at, found)
    {
        return d;
    }
    let at_end = at >= src.len();
    let shown = if at_end {
        "the end of the file".to_string()
    } else {
        format!("`{found}`")
    };
    // An unterminated title: the string rule fails at its opening quote.
    if found.starts_with('"') && expected.contains(&describe(Rule::string).as_ref()) {
        return Diagnostic::error(span, "the title is missing its closing `\"`")
            .with_label("this title")
            .with_hint("a title is written on one line: `film \"my film\" { ... }`");
    }
    if found.starts_with('"') && expected.contains(&describe(Rule::path).as_ref()) {
        return Diagnostic::error(span, "the path is missing its closing `\"`")
            .with_label("this path")
            .with_hint("a path is written on one line: `include \"shared/character.dope\"`");
    }
    let message = if expected.is_empty() {
        format!("unexpected {shown}")
    } else {
        format!("expected {}, found {shown}", or_list(&expected))
    };
    let mut d = Diagnostic::error(span, message).with_label(if expected.is_empty() {
        "not understood here".to_string()
    } else {
        format!("expected {}", or_list(&expected))
    });
    let starts_item = item_words().any(|w| w == found);
    if at_end || (starts_item && expected.contains(&describe(Rule::close).as_ref())) {
        d = d.with_hint("the block before may be missing its closing `}`");
    }
    let laws: Vec<&str> = if expected.contains(&describe(Rule::law).as_ref()) {
        LAWS.iter().map(|l| l.word).collect()
    } else {
        Vec::new()
    };
    let items: Vec<&str> = if expected.contains(&describe(Rule::item_alone).as_ref()) {
        item_words().collect()
    } else {
        Vec::new()
    };
    // "Did you mean": only for a misspelt word, never for punctuation or a keyword in the wrong place.
    let word =
        found.len() >= 2 && found.chars().all(|c| c.is_ascii_alphabetic() || c == '-' || c == '_') && !starts_item;
    let keyword = expected
        .iter()
        .filter_map(|w| w.strip_prefix('`').and_then(|w| w.strip_suffix('`')))
        .chain(laws.iter().copied())
        .chain(items.iter().copied())
        .filter(|w| w.len() >= 2 && w.chars().all(|c| c.is_ascii_lowercase() || c == '-'))
        .filter(|w| word && edit_distance(w, found) <= (w.len().min(found.len()) / 2).clamp(1, 2))
        .min_by_key(|w| edit_distance(w, found));
    if !found.is_ascii() {
        d = d.with_hint(
            "names are ASCII letters, digits and `_` (not starting with a digit); titles in quotes may hold any text",
        );
    }
    if found.starts_with('#') && !expected.contains(&describe(Rule::color).as_ref()) {
        d = d.with_hint(
            "a comment starts with `# ` (a hash and a space) or `//`; `#` directly followed by hex digits is a colour",
        );
    }
    if let Some(k) = keyword {
        d = d.with_hint(format!("did you mean `{k}`?"));
    }
    if found == vocabulary::word(Rule::kw_about) && src[..at].trim_end().ends_with(vocabulary::word(Rule::kw_camera)) {
        d = d.with_hint(
            "only a control sequence's camera takes `about` (`control c { … camera about (x, y) { … } }`); the film's camera zooms and turns about the frame's centre",
        );
    }
    // The list of laws helps when a law was meant, not when the word is a misspelt statement (`kee`).
    let meant_statement = keyword.is_some_and(|k| !laws.contains(&k));
    if !at_end && expected.contains(&describe(Rule::law).as_ref()) && !meant_statement {
        d = d.with_hint(format!("the laws are {}", law_list()));
    }
    d
}

/// An option of a one-line item met where an item should start (`drawing a from "f.svg" scale` with
/// no number): the item before took the options it could, so the error is in this one. It is read
/// again alone to say what it lacks, with the item's options listed.
fn trailing_option(file: FileId, src: &str, at: usize, found: &str) -> Option<Diagnostic> {
    let (item, rule) = vocabulary::keyword(found)?.option?;
    let options: Vec<Cow<'static, str>> = vocabulary::options_of(item).map(describe).collect();
    let options: Vec<&str> = options.iter().map(|o| o.as_ref()).collect();
    let hint = format!(
        "the options of {} are {}, on its line",
        item.item(),
        list(&options, "and")
    );
    let Err(err) = DopeParser::parse(rule, &src[at..]) else {
        // A whole option, but no item before it takes it.
        let span = Span::new(file, at, at + found.len());
        return Some(
            Diagnostic::error(
                span,
                format!("`{found}` is an option of {}, written on its line", item.item()),
            )
            .with_label("not on such a line")
            .with_hint(hint),
        );
    };
    let ErrorVariant::ParsingError { positives, .. } = &err.variant else {
        return None;
    };
    let inner = at
        + match err.location {
            InputLocation::Pos(p) => p,
            InputLocation::Span((s, _)) => s,
        };
    let mut wanted: Vec<Cow<'static, str>> = Vec::new();
    for w in positives.iter().map(|r| describe(*r)) {
        if !wanted.contains(&w) {
            wanted.push(w);
        }
    }
    let wanted: Vec<&str> = wanted.iter().map(|w| w.as_ref()).collect();
    let wanted = or_list(&wanted);
    let next = found_token(src, inner);
    // What is missing at the end of the line is shown after the option, not on the next line.
    let same_line = inner < src.len() && !src[at..inner].contains('\n');
    let d = if same_line {
        let span = Span::new(file, inner, (inner + next.len().max(1)).min(src.len()));
        Diagnostic::error(span, format!("expected {wanted} after `{found}`, found `{next}`"))
            .with_label(format!("expected {wanted}"))
    } else {
        let span = Span::new(file, at, at + found.len());
        Diagnostic::error(span, format!("expected {wanted} after `{found}`"))
            .with_label(format!("expected {wanted} after this, on its line"))
    };
    Some(d.with_hint(hint))
}

/// The word or character at a position, for quoting in an error.
fn found_token(src: &str, at: usize) -> &str {
    if at >= src.len() {
        return "";
    }
    let rest = &src[at..];
    let word = rest
        .char_indices()
        .find(|&(_, c)| !(c.is_alphanumeric() || c == '_' || c == '-' || c == '.' || c == '#'))
        .map_or(rest.len(), |(i, _)| i);
    if word == 0 {
        return &rest[..rest.chars().next().map_or(0, char::len_utf8)];
    }
    let mut end = word.min(40);
    while !rest.is_char_boundary(end) {
        end -= 1;
    }
    &rest[..end]
}

fn or_list(words: &[&str]) -> String {
    list(words, "or")
}

/// `a, b and c` (`conjunction` "and"), `a or b`.
fn list(words: &[&str], conjunction: &str) -> String {
    match words {
        [] => String::new(),
        [one] => one.to_string(),
        [init @ .., last] => format!("{} {conjunction} {}", init.join(", "), last),
    }
}

/// Human wording of each rule that can appear in "expected ...": a keyword as its word (from the
/// vocabulary), any other rule as written here (keep in step with `grammar/dope.pest`).
fn describe(rule: Rule) -> Cow<'static, str> {
    if let Some(k) = keyword_of(rule) {
        return Cow::Owned(format!("`{}`", k.word));
    }
    Cow::Borrowed(match rule {
        Rule::film => "a `film \"title\" { ... }` header",
        Rule::drawing => "a `drawing name { ... }`",
        Rule::sequence => "a `sequence name { ... }`",
        Rule::cel => "a `cel name { ... }`",
        Rule::camera => "a `camera { ... }`",
        Rule::EOI => "the end of the file",
        Rule::ident => "a name like `arm_up`",
        Rule::number => "a number",
        Rule::integer => "a whole number",
        Rule::string => "a title in double quotes",
        Rule::path => "a path in double quotes like `\"art/arm.svg\"`",
        Rule::include => "an `include \"file.dope\"`",
        Rule::sound => "a `sound NAME from \"file.wav\" at FRAME`",
        Rule::sound_gain => "`gain G`",
        Rule::sound_trim => "`trim START..END`",
        Rule::trim_range => "seconds like `0.5..2.25`",
        Rule::seconds => "a number of seconds",
        Rule::audio_stmt => "`audio HZ`",
        Rule::lipsync_stmt => "a `lipsync \"file.dat\" at FRAME { PHONEME drawing ... }`",
        Rule::phoneme_map => "a phoneme and its drawing like `AI mouth_ai`",
        Rule::drawings_from => "a `drawings from \"file.svg\"`",
        Rule::artwork => "`from \"file.svg\"`",
        Rule::tolerance_opt => "`tolerance PX`",
        Rule::motion_at => "`at FRAME`",
        Rule::motion_times => "`times N`",
        Rule::motion_speed => "`speed S`",
        Rule::motion_amplitude => "`amplitude A`",
        Rule::motion_mirror => "`mirror`",
        Rule::scale_opt => "`scale S`",
        Rule::translate_opt => "`translate (dx, dy)`",
        Rule::color => "a colour like `#c84` or `#f6f1e7`",
        Rule::point => "a point like `(120, 40)`",
        Rule::size_stmt => "`size W x H`",
        Rule::rate_stmt => "`rate FPS`",
        Rule::frames_stmt => "`frames N`",
        Rule::background_stmt => "`background #rrggbb`",
        Rule::verify_stmt => "`verify FRAME...`",
        Rule::pen_stmt => "`pen width W color #rgb`",
        Rule::stroke => "a `stroke (x, y) (x, y) ...`",
        Rule::closed => "`closed`",
        Rule::fill => "a `fill (x, y) (x, y) (x, y) ...`",
        Rule::width_attr => "`width W`",
        Rule::color_attr => "`color #rgb`",
        Rule::use_stmt => "`use drawing_name`",
        Rule::key_stmt => "a key frame like `key 12 arm_up`",
        Rule::rel_time => "a frame count like `+12`",
        Rule::rotate => "`rotate DEGREES [about (x, y)]`",
        Rule::hold_stmt => "`hold N`",
        Rule::play_stmt => "`play sequence_name`",
        Rule::law | Rule::law_word | Rule::law_cubic | Rule::law_steps | Rule::law_hold => "an interpolation law",
        Rule::camera_key => "a camera key like `key 24 pan 100 zoom 1.5`",
        Rule::cam_pan => "`pan X`",
        Rule::cam_tilt => "`tilt Y`",
        Rule::cam_zoom => "`zoom Z`",
        Rule::cam_rotate => "`rotate DEGREES`",
        Rule::item_alone => "a `film`, `drawing`, `skeleton`, `control`, `motion`, `sequence`, `cel` or `camera` block",
        Rule::skeleton => "a `skeleton name { core ... plus ... minus ... }`",
        Rule::control => "a `control name { key F pose ... }`",
        Rule::skeleton_piece => "a skeleton piece `core (x, y)... plus (x, y)... minus (x, y)...`",
        Rule::control_key => "a control frame like `key 12 arm_pose`",
        Rule::inline_skeleton => "a pose `{ core ... plus ... minus ... }`",
        Rule::key_skeleton => "`skeleton name`",
        Rule::cel_level => "`level N`",
        Rule::cel_skeleton => "`skeleton name`",
        Rule::cel_control => "`control name`",
        Rule::interpolation => "`joints` or `positions`",
        Rule::control_camera => "a `camera { key ... }` on the skeleton",
        Rule::piece_attach => "`attach P.N` (node CN of piece P)",
        Rule::node_ref => "a node like `1.2` (piece 1, node C2)",
        Rule::motion_blend => "`blend MOTION MOTION T`",
        Rule::motion_root_off => "`root off`",
        Rule::motion_count => "a node count like `4` or `3 attach 1.2`",
        Rule::open => "`{`",
        Rule::lparen => "`(`",
        Rule::rparen => "`)`",
        Rule::comma => "`,`",
        Rule::close => "`}`",
        _ => "more",
    })
}

/// The laws as the hint lists them, each with its parameters (`steps(n)`); aliases left out.
fn law_list() -> String {
    let laws: Vec<String> = LAWS
        .iter()
        .filter(|l| !l.alias)
        .map(|l| format!("`{}{}`", l.word, l.params()))
        .collect();
    list(&laws.iter().map(String::as_str).collect::<Vec<_>>(), "and")
}

/// A long number shortened for quoting: its first digits and an ellipsis.
pub(super) fn abbreviate(text: &str) -> String {
    if text.len() > 24 {
        format!("{}… ({} digits)", &text[..16], text.len())
    } else {
        text.to_string()
    }
}
