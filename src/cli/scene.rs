//! What every command does first and last: load a scene, print its diagnostics, decide the exit code
//! (and, for a command that renders frames, resolve the frames asked for: [`open`]); progress bars and
//! plurals.

use super::args::{Frames, SceneFrames};
use codespan_reporting::term::termcolor::{BufferWriter, ColorChoice};
use inbetween::batch::FrameSet;
use inbetween::model::Sheet;
use inbetween::{Checked, FileLoader, diag};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::OnceLock;

/// Exit status for a scene with errors.
pub const EXIT_SCENE: u8 = 1;
/// Exit status for bad usage: arguments, unreadable scene file, unusable output pattern.
pub const EXIT_USAGE: u8 = 2;
/// Exit status when frames could not be written.
pub const EXIT_OUTPUT: u8 = 3;

/// The folders besides the scene's own that its `include` and `from` may read (`--allow-path`).
static ALLOWED: OnceLock<Vec<PathBuf>> = OnceLock::new();

/// Sets the `--allow-path` folders, once, before any scene is loaded.
pub fn allow_paths(dirs: Vec<PathBuf>) {
    let _ = ALLOWED.set(dirs);
}

/// The `--allow-path` folders.
pub fn allowed() -> &'static [PathBuf] {
    ALLOWED.get().map_or(&[], Vec::as_slice)
}

/// A scene that checked (its diagnostics printed): its sheet, and what it was read from.
pub struct Loaded {
    pub sheet: Sheet,
    /// The texts of its files (what a render's manifest digests).
    pub sources: diag::Sources,
    /// The files read, the scene first: what `watch` watches.
    pub files: Vec<PathBuf>,
}

impl Loaded {
    /// The frames asked for of this scene's film, or the usage error, said.
    pub fn frames(&self, frames: &Frames) -> Result<FrameSet, ExitCode> {
        frames.of(self.sheet.film.frames).map_err(|e| usage(&e))
    }
}

/// The opening of a command that renders frames of a scene: the scene [`load`]ed and the frames asked
/// for of its film, or the exit code already decided (and said).
pub fn open(scene: &SceneFrames, quiet: bool, consequence: &str) -> Result<(Loaded, FrameSet), ExitCode> {
    let loaded = load(&scene.scene.scene, quiet, consequence)?;
    let frames = loaded.frames(&scene.frames)?;
    Ok((loaded, frames))
}

/// A checked scene (diagnostics printed: only errors when `quiet`), or the exit code already decided:
/// usage for an unreadable file, scene errors (with a count, and `consequence` after it) otherwise.
pub fn load(path: &Path, quiet: bool, consequence: &str) -> Result<Loaded, ExitCode> {
    load_status(path, quiet, consequence).map_err(ExitCode::from)
}

/// [`load`], with the exit status as a number (for commands that weigh several files).
pub fn load_status(path: &Path, quiet: bool, consequence: &str) -> Result<Loaded, u8> {
    let checked = inbetween::check_file_allowing(&FileLoader, path, allowed()).map_err(|e| {
        eprintln!("error: {e}");
        EXIT_USAGE
    })?;
    print_diagnostics(&checked, quiet);
    let Checked {
        sources,
        diagnostics,
        sheet,
        files,
        ..
    } = checked;
    let Some(sheet) = sheet else {
        let errors = diag::error_count(&diagnostics);
        eprintln!("{}: {}{consequence}", path.display(), plural(errors, "error"));
        return Err(EXIT_SCENE);
    };
    Ok(Loaded { sheet, sources, files })
}

pub fn print_diagnostics(checked: &Checked, quiet: bool) {
    emit_diagnostics(&checked.sources, &checked.diagnostics, quiet);
}

/// Prints diagnostics on stderr (only errors when `quiet`), coloured on a terminal.
pub fn emit_diagnostics(sources: &diag::Sources, diagnostics: &[diag::Diagnostic], quiet: bool) {
    let shown: Vec<diag::Diagnostic> = diagnostics.iter().filter(|d| !quiet || d.is_error()).cloned().collect();
    if shown.is_empty() {
        return;
    }
    let choice = if std::io::stderr().is_terminal() {
        ColorChoice::Auto
    } else {
        ColorChoice::Never
    };
    // One write for all of them: unbuffered, thousands of diagnostics cost a system call per fragment.
    let writer = BufferWriter::stderr(choice);
    let mut buffer = writer.buffer();
    sources.emit(&mut buffer, &shown);
    let _ = writer.print(&buffer);
}

/// Reports bad usage.
pub fn usage(message: &str) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(EXIT_USAGE)
}

/// Reports output that could not be written.
pub fn output_failed(message: &dyn std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(EXIT_OUTPUT)
}

/// A progress bar on a terminal; hidden when quiet or not on a terminal.
pub fn progress(len: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} frames  {per_sec}  eta {eta}") {
        bar.set_style(style);
    }
    bar
}

pub fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}
