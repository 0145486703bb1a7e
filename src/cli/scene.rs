//! What every command does first and last: load a scene, print its diagnostics, decide the exit code
//! (and, for a command that renders frames, resolve the frames asked for: [`open`]); standard output,
//! which its reader may close ([`say`], [`Log`]); progress bars and plurals.

use super::args::{Deny, Frames, SceneFrames};
use codespan_reporting::term::termcolor::{BufferWriter, ColorChoice};
use inbetween::batch::{self, FrameSet};
use inbetween::export::ExportError;
use inbetween::model::Sheet;
use inbetween::{Checked, FileLoader, diag};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{ErrorKind, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Exit status for a scene with errors.
pub const EXIT_SCENE: u8 = 1;
/// Exit status for bad usage: arguments, unreadable scene file, unusable output pattern.
pub const EXIT_USAGE: u8 = 2;
/// Exit status when frames could not be written.
pub const EXIT_OUTPUT: u8 = 3;
/// Exit status when the reader of standard output closed it (`| head`), with nothing said: 128 +
/// SIGPIPE, what a shell reports of the Unix tools that SIGPIPE ends.
pub const EXIT_CLOSED: u8 = 141;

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

/// Whether warnings fail the command (`--deny-warnings`, `-D warnings`), and how many scenes they
/// failed so far.
static DENY: AtomicBool = AtomicBool::new(false);
static DENIED: AtomicUsize = AtomicUsize::new(0);

/// Makes warnings fail every scene loaded from now on, when `deny` says so.
pub fn deny_warnings(deny: &Deny) {
    DENY.store(deny.denies(), Ordering::Relaxed);
}

/// Whether warnings fail scenes.
pub fn denies_warnings() -> bool {
    DENY.load(Ordering::Relaxed)
}

/// How many scenes loaded so far failed only for their warnings.
pub fn denied() -> usize {
    DENIED.load(Ordering::Relaxed)
}

/// A scene that checked (its diagnostics printed): its sheet, and what it was read from.
pub struct Loaded {
    pub sheet: Sheet,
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
        stderr!("error: {e}");
        EXIT_USAGE
    })?;
    judge(path, &checked, quiet, consequence)?;
    let Checked { sheet, files, .. } = checked;
    // A scene judged without errors has its sheet.
    let sheet = sheet.ok_or(EXIT_SCENE)?;
    Ok(Loaded { sheet, files })
}

/// Prints a checked file's diagnostics (only errors when `quiet`, unless warnings are denied) and,
/// when it has errors (a scene: or no sheet) or denied warnings, says so with `consequence` after it:
/// `Err(EXIT_SCENE)`.
pub fn judge(path: &Path, checked: &Checked, quiet: bool, consequence: &str) -> Result<(), u8> {
    // Denied warnings are shown even when quiet: they are why the command fails.
    print_diagnostics(checked, quiet && !denies_warnings());
    let diagnostics = &checked.diagnostics;
    let errors = diag::error_count(diagnostics);
    if errors > 0 || (checked.sheet.is_none() && !checked.fragment) {
        stderr!("{}: {}{consequence}", path.display(), plural(errors, "error"));
        return Err(EXIT_SCENE);
    }
    if denies_warnings() && !diagnostics.is_empty() {
        DENIED.fetch_add(1, Ordering::Relaxed);
        let warnings = plural(diagnostics.len(), "warning");
        stderr!("{}: {warnings}, denied by --deny-warnings{consequence}", path.display());
        return Err(EXIT_SCENE);
    }
    Ok(())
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
    stderr!("error: {message}");
    ExitCode::from(EXIT_USAGE)
}

/// Output that could not be written, as the command line reports it.
pub trait Failure: std::fmt::Display {
    /// Whether it is standard output (`-`) that its reader closed: not worth a message.
    fn stdout_closed(&self) -> bool {
        false
    }
}

impl Failure for ExportError {
    fn stdout_closed(&self) -> bool {
        ExportError::stdout_closed(self)
    }
}

impl Failure for batch::Error {
    fn stdout_closed(&self) -> bool {
        batch::Error::stdout_closed(self)
    }
}

impl Failure for String {}
impl Failure for std::io::Error {}

/// Reports output that could not be written; quietly [`EXIT_CLOSED`] for standard output (`-`) that
/// its reader closed.
pub fn output_failed(failure: &dyn Failure) -> ExitCode {
    if failure.stdout_closed() {
        return ExitCode::from(EXIT_CLOSED);
    }
    stderr!("error: {failure}");
    ExitCode::from(EXIT_OUTPUT)
}

/// Writes `text` and a newline on standard output, or says why it cannot (`println!` would panic).
pub fn say(text: std::fmt::Arguments<'_>) -> std::io::Result<()> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{text}")?;
    out.flush()
}

/// The exit status of a command whose standard output failed: quietly [`EXIT_CLOSED`] when its
/// reader closed it, else said, [`EXIT_OUTPUT`].
pub fn stdout_failed(e: &std::io::Error) -> u8 {
    if e.kind() == ErrorKind::BrokenPipe {
        return EXIT_CLOSED;
    }
    stderr!("error: cannot write standard output: {e}");
    EXIT_OUTPUT
}

/// Lines on standard output that log work going on (a render's JSON lines, `verify`'s results): where
/// standard output cannot be written, the log ends (said, unless its reader closed it) and the work
/// goes on. Shared by the workers.
pub struct Log {
    open: AtomicBool,
}

impl Log {
    pub const fn new() -> Log {
        Log {
            open: AtomicBool::new(true),
        }
    }

    /// Logs a line, unless the log has ended.
    pub fn line(&self, text: std::fmt::Arguments<'_>) {
        if !self.open.load(Ordering::Relaxed) {
            return;
        }
        if let Err(e) = say(text)
            && self.open.swap(false, Ordering::Relaxed)
            && e.kind() != ErrorKind::BrokenPipe
        {
            stderr!("error: cannot write standard output: {e}; the log ends here");
        }
    }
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

pub use inbetween::diag::plural;
