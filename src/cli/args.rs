//! Argument groups that several commands share, the parsers of their values, and [`Words`], the value
//! parser of an option that takes one of the library's own values by name.

use clap::Args;
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use inbetween::batch::{FrameSet, FrameSpec};
use inbetween::paint;
use std::borrow::Cow;
use std::ffi::OsStr;
use std::path::PathBuf;

/// The scene a command reads.
#[derive(Args)]
pub struct Scene {
    /// The scene file (.dope)
    pub scene: PathBuf,
}

/// Which frames of the film.
#[derive(Args)]
pub struct Frames {
    /// Frames: `12`, `10..20` (half-open, 10 to 19), `10..=20`, `10..`, `..20`, or a list of these like
    /// `0,12..16,30`; default all
    #[arg(long, value_name = "FRAMES")]
    pub frames: Option<FrameSpec>,
}

impl Frames {
    /// The frames of a film of `total` frames, or a message saying why not.
    pub fn of(&self, total: u32) -> Result<FrameSet, String> {
        match &self.frames {
            Some(spec) => spec.resolve(total),
            None => FrameSet::bounded(None, None, total),
        }
    }
}

/// The scene a command reads and which of its frames: what `scene::open` opens. Flattened
/// after the command's `--output`, which `--help` lists first (the scene is an argument, not an
/// option, so where it is declared does not show).
#[derive(Args)]
pub struct SceneFrames {
    #[command(flatten)]
    pub scene: Scene,
    #[command(flatten)]
    pub frames: Frames,
}

/// Every Nth frame of those asked for, with the key frames always: `onion` and `sheet` thin frames
/// this one way (`--skip`, onion's old name, is still read).
#[derive(Args)]
pub struct Every {
    /// Every Nth frame of the range; key and control frames (and the range's last) always
    #[arg(long, alias = "skip", value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub every: u32,
}

impl Every {
    /// Every Nth of `frames` (in order), the key and control frames of the cels `chosen` (all when
    /// `None`) and the last frame kept whatever N is.
    pub fn of(&self, sheet: &inbetween::model::Sheet, frames: &[u32], chosen: Option<&[usize]>) -> Vec<u32> {
        let keys: std::collections::BTreeSet<u32> = sheet
            .cels
            .iter()
            .enumerate()
            .filter(|(i, _)| chosen.is_none_or(|c| c.contains(i)))
            .flat_map(|(_, c)| {
                c.keys
                    .iter()
                    .map(|k| k.frame)
                    .chain(c.control.iter().flat_map(|ctl| ctl.keys.iter().map(|k| k.frame)))
            })
            .collect();
        let (Some(&first), Some(&last)) = (frames.first(), frames.last()) else {
            return Vec::new();
        };
        frames
            .iter()
            .copied()
            .filter(|f| (f - first) % self.every == 0 || keys.contains(f) || *f == last)
            .collect()
    }
}

/// The workers that draw frames: how many, and with which rasteriser.
#[derive(Args)]
pub struct Workers {
    /// Worker threads (default: all cores); output is byte-identical for any count
    #[arg(short = 'j', long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// The rasteriser: `vello` (vello_cpu, the default; goldens are made with it) or `tiny-skia` (the
    /// reference backend, within the tolerance the README states of vello)
    #[arg(long, value_name = "BACKEND", value_parser = RASTERS, default_value = RASTERS.word(paint::Raster::Vello))]
    pub raster: paint::Raster,
}

impl Workers {
    pub fn threads(&self) -> Option<usize> {
        self.jobs.map(usize::from)
    }
}

/// `--raster`: the backends.
pub const RASTERS: Words<paint::Raster> = Words::of(paint::Raster::WORDS);

/// The words an option takes for a library value, in the order `--help` lists them, each with its line
/// of help there (`None`: listed without one). As a value parser it gives the library's own value, so
/// the command line copies none of the library's enums, and it says a word it does not know as clap
/// says it for an enum of its own (`[possible values: …]`, a word that is not UTF-8 shown lossily).
/// The table is the library's, beside the type (`paint::Raster::WORDS`), or made from one
/// (`export::Format::words`).
#[derive(Clone)]
pub struct Words<T: Clone + 'static>(pub Cow<'static, [paint::Word<T>]>);

impl<T: Clone> Words<T> {
    pub const fn of(table: &'static [paint::Word<T>]) -> Self {
        Words(Cow::Borrowed(table))
    }
}

impl<T: Copy + PartialEq> Words<T> {
    /// The word of `value` (an option's default).
    pub fn word(&self, value: T) -> &'static str {
        paint::word_of(&self.0, &value).expect("every value an option defaults to has a word")
    }
}

impl<T: Clone> Words<T> {
    fn possible(&self) -> impl Iterator<Item = PossibleValue> + '_ {
        self.0
            .iter()
            .map(|&(word, _, help)| PossibleValue::new(word).help(help))
    }
}

impl<T: Copy + Send + Sync + 'static> TypedValueParser for Words<T> {
    type Value = T;

    fn parse_ref(&self, cmd: &clap::Command, arg: Option<&clap::Arg>, value: &OsStr) -> Result<T, clap::Error> {
        let text = value.to_string_lossy();
        let word = PossibleValuesParser::new(self.possible()).parse_ref(cmd, arg, OsStr::new(text.as_ref()))?;
        let ignore_case = arg.is_some_and(clap::Arg::is_ignore_case_set);
        let row = self
            .possible()
            .zip(self.0.iter())
            .find(|(p, _)| p.matches(&word, ignore_case));
        Ok(row.expect("the word is one of the possible values").1.1)
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(self.possible()))
    }
}

/// Quiet output.
#[derive(Args)]
pub struct Quiet {
    /// Print nothing but errors: no warnings, progress bar or summary
    #[arg(short, long)]
    pub quiet: bool,
}

/// Warnings as errors, for CI: `--deny-warnings`, or `-D warnings` as rustc and clippy write it.
#[derive(Args)]
pub struct Deny {
    /// Fail (exit 1) on a scene with warnings as on one with errors; its warnings are shown even with
    /// --quiet
    #[arg(long)]
    pub deny_warnings: bool,
    /// `-D warnings`: the same as --deny-warnings (the only LINT is `warnings`)
    #[arg(short = 'D', value_name = "LINT", value_parser = ["warnings"])]
    pub deny: Option<String>,
}

impl Deny {
    pub fn denies(&self) -> bool {
        self.deny_warnings || self.deny.is_some()
    }
}

/// A subset of cels.
#[derive(Args)]
pub struct Cels {
    /// Only these cels, e.g. `--cels arm,body`
    #[arg(long, value_name = "NAMES")]
    pub cels: Option<String>,
}

impl Cels {
    /// The chosen cels' indices in the sheet (`None`: all), or a message naming an unknown one.
    pub fn of(&self, sheet: &inbetween::model::Sheet) -> Result<Option<Vec<usize>>, String> {
        self.cels.as_deref().map(|names| sheet.cels_named(names)).transpose()
    }
}

pub fn parse_offset(text: &str) -> Result<(f64, f64), String> {
    let (a, b) = text
        .split_once(',')
        .ok_or_else(|| format!("`{text}` is not DX,DY like `6,0`"))?;
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && v.abs() <= 100_000.0)
    };
    match (num(a), num(b)) {
        (Some(x), Some(y)) => Ok((x, y)),
        _ => Err(format!("`{text}` is not DX,DY like `6,0`")),
    }
}

pub fn parse_scale(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v > 0.0 && v <= 4.0 => Ok(v),
        _ => Err(format!("`{text}` is not a scale factor more than 0 and at most 4")),
    }
}

pub fn parse_unit(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if (0.0..=1.0).contains(&v) => Ok(v),
        _ => Err(format!("`{text}` is not a number from 0 to 1")),
    }
}

/// The scenes of a command that reads several: files and globs (`scenes/*.dope`, for shells that do not
/// expand them), taken this one way by every such command (`check`, `fmt`, `verify`).
#[derive(Args)]
pub struct Scenes {
    /// The scene files (.dope); globs like `scenes/*.dope` are expanded
    #[arg(required = true, value_name = "SCENE")]
    pub scenes: Vec<PathBuf>,
}

/// A pattern on the command line that names no file: said like a file that cannot be read.
pub struct NoMatch {
    /// The pattern as given.
    pub pattern: String,
    /// Why it names none: `no file matches `…`` or `bad pattern `…`: …`.
    pub message: String,
}

impl Scenes {
    /// The files named, in the order given: a pattern with `*`, `?` or `[` that is not itself a file
    /// names its matches, sorted. A pattern that names none is an `Err` in its place, so that a
    /// command reports it as it reports an unreadable file, and goes on with the other files.
    pub fn files(&self) -> Vec<Result<PathBuf, NoMatch>> {
        let mut files = Vec::new();
        for path in &self.scenes {
            match path.to_str() {
                Some(pattern) if pattern.contains(['*', '?', '[']) && !path.exists() => files.extend(matches(pattern)),
                _ => files.push(Ok(path.clone())),
            }
        }
        files
    }
}

/// The files a glob matches, sorted, or the one `Err` that says why there are none.
fn matches(pattern: &str) -> Vec<Result<PathBuf, NoMatch>> {
    let no_match = |message: String| {
        vec![Err(NoMatch {
            pattern: pattern.to_string(),
            message,
        })]
    };
    let mut found: Vec<PathBuf> = match glob::glob(pattern) {
        Ok(paths) => paths.filter_map(Result::ok).collect(),
        Err(e) => return no_match(format!("bad pattern `{pattern}`: {e}")),
    };
    if found.is_empty() {
        return no_match(format!("no file matches `{pattern}`"));
    }
    found.sort();
    found.into_iter().map(Ok).collect()
}
