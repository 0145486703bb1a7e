//! Argument groups that several commands share, and the parsers of their values.

use clap::Args;
use inbetween::batch::{FrameSet, FrameSpec};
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

/// How many workers.
#[derive(Args)]
pub struct Jobs {
    /// Worker threads (default: all cores); output is byte-identical for any count
    #[arg(short = 'j', long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
}

impl Jobs {
    pub fn threads(&self) -> Option<usize> {
        self.jobs.map(usize::from)
    }
}

/// Which rasteriser draws the frames.
#[derive(Args)]
pub struct Raster {
    /// The rasteriser: `vello` (vello_cpu, the default; goldens are made with it) or `tiny-skia` (the
    /// reference backend, within the tolerance the README states of vello)
    #[arg(long, value_enum, value_name = "BACKEND", default_value_t = RasterArg::Vello)]
    pub raster: RasterArg,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RasterArg {
    TinySkia,
    Vello,
}

impl Raster {
    pub fn backend(&self) -> inbetween::paint::Raster {
        match self.raster {
            RasterArg::TinySkia => inbetween::paint::Raster::TinySkia,
            RasterArg::Vello => inbetween::paint::Raster::Vello,
        }
    }
}

/// Quiet output.
#[derive(Args)]
pub struct Quiet {
    /// Print nothing but errors: no warnings, progress bar or summary
    #[arg(short, long)]
    pub quiet: bool,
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

/// Scene paths as given on the command line, globs expanded (`scenes/*.dope`, for shells that do not
/// expand them): a pattern with `*`, `?` or `[` that is not itself a file names its matches, sorted;
/// one that matches nothing is an error.
pub fn expand(patterns: &[String]) -> Result<Vec<PathBuf>, String> {
    let mut paths = Vec::new();
    for pattern in patterns {
        let path = PathBuf::from(pattern);
        if !pattern.contains(['*', '?', '[']) || path.exists() {
            paths.push(path);
            continue;
        }
        let matches = glob::glob(pattern).map_err(|e| format!("bad pattern `{pattern}`: {e}"))?;
        let mut found: Vec<PathBuf> = matches.filter_map(Result::ok).collect();
        if found.is_empty() {
            return Err(format!("no file matches `{pattern}`"));
        }
        found.sort();
        paths.extend(found);
    }
    Ok(paths)
}
