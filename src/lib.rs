//! inbetween: a headless batch key-frame film renderer after Burtnyk & Wein (CACM 1976).
//!
//! The pipeline, one module per stage, imports flowing one way (see ARCHITECTURE.md):
//! `syntax` (text → AST) → `resolve` (AST → the resolved [`model::Sheet`], every user error) → per
//! frame, pure and infallible: `frame` (tween, the frame's skeleton, camera, compose: a
//! [`frame::Frame`] in plane order) → `paint` (pixels, hidden-line vectors, overviews) → `export`
//! (every file format; the only writer of files); `verify` judges frames against goldens; `batch`
//! runs frames in parallel. `model` holds the resolved types, `geom` the math computed once per scene,
//! `diag` spans and diagnostics. [`check`] runs syntax and resolve over a scene read through a
//! [`Loader`] (the file seam, `resolve::files`, re-exported here with [`FileLoader`] and
//! [`MemoryLoader`]); `ide` answers an editor's questions about a checked scene (the language server).

pub mod batch;
pub mod diag;
pub mod export;
pub mod frame;
pub mod geom;
pub mod ide;
pub mod model;
pub mod paint;
pub mod resolve;
pub mod syntax;
pub mod verify;

use diag::{Diagnostic, Sources};
use model::Sheet;
pub use resolve::files::{FileLoader, Loader, MemoryLoader};
use std::path::{Path, PathBuf};

/// A scene checked end to end: its sources (to render diagnostics), every diagnostic, the sheet when
/// there were no errors, and every file that was read for it.
pub struct Checked {
    pub sources: Sources,
    pub diagnostics: Vec<Diagnostic>,
    pub sheet: Option<Sheet>,
    /// The scene as parsed: every item that parsed, even when others had syntax errors (the language
    /// server navigates it while a line is half typed).
    pub ast: syntax::SceneAst,
    /// The files read, the scene first: what `watch` watches.
    pub files: Vec<PathBuf>,
    /// The drawings taken from SVG files, with where the scene names them and where they lie in their
    /// file (the language server's definitions), whether or not the scene checks.
    pub artwork: Vec<resolve::ArtworkDrawing>,
    /// Whether the file was checked as a fragment (no `film` header: see [`check_file_or_fragment`]);
    /// a fragment has no sheet.
    pub fragment: bool,
}

/// Reads a scene through `loader` and checks it; `Err` names the file that could not be read and why.
/// A file that is not UTF-8 is a scene error at its first bad byte; a UTF-8 byte-order mark is skipped.
/// Never panics, whatever the bytes.
pub fn check_file(loader: &dyn Loader, path: &Path) -> Result<Checked, String> {
    check_file_allowing(loader, path, &[])
}

/// [`check_file`], where the files the scene names (`include`, SVG artwork) may also lie in the
/// folders `allow` (`--allow-path`), not only in the scene's own folder tree.
pub fn check_file_allowing(loader: &dyn Loader, path: &Path, allow: &[PathBuf]) -> Result<Checked, String> {
    check_path(loader, path, allow, false)
}

/// [`check_file_allowing`], where a file without a `film` header is a fragment that scenes `include`
/// (a set, a motion file): checked on its own, its names defined in it, with no header asked for and
/// nothing unused reported ([`Checked::fragment`]).
pub fn check_file_or_fragment(loader: &dyn Loader, path: &Path, allow: &[PathBuf]) -> Result<Checked, String> {
    check_path(loader, path, allow, true)
}

fn check_path(loader: &dyn Loader, path: &Path, allow: &[PathBuf], fragments: bool) -> Result<Checked, String> {
    let bytes = loader
        .load(path)
        .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let name = path.display().to_string();
    let bytes = bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(&bytes);
    let mut checked = match std::str::from_utf8(bytes) {
        Ok(text) => check_text(loader, path, text, allow, fragments)?,
        Err(e) => not_utf8(&name, bytes, e),
    };
    if !checked.files.contains(&path.to_path_buf()) {
        checked.files.insert(0, path.to_path_buf());
    }
    Ok(checked)
}

/// The diagnostic for a scene that is not UTF-8, pointing at its first bad byte in the text as far as
/// it can be read.
fn not_utf8(name: &str, bytes: &[u8], e: std::str::Utf8Error) -> Checked {
    let at = e.valid_up_to();
    let text = String::from_utf8_lossy(bytes).into_owned();
    let mut sources = Sources::new();
    let file = sources.add(name, text);
    let span = diag::Span::new(file, at, at + 1);
    let diagnostic = Diagnostic::error(span, "the scene is not UTF-8 text")
        .with_label(format!("byte {at} (0x{:02x}) is not UTF-8", bytes[at]))
        .with_hint("save the scene as UTF-8 (names are ASCII; titles and comments may be any UTF-8)");
    Checked {
        sources,
        diagnostics: vec![diagnostic],
        sheet: None,
        ast: syntax::SceneAst::default(),
        files: Vec::new(),
        artwork: Vec::new(),
        fragment: false,
    }
}

/// Parses and resolves scene text that has no file of its own: `include` and `from` find nothing.
/// Never panics, whatever the text.
pub fn check(name: &str, text: &str) -> Checked {
    check_source(&MemoryLoader::default(), Path::new(name), text, &[])
        .unwrap_or_else(|e| unreachable!("a memory loader allows no folders to refuse: {e}"))
}

/// Parses scene text read from `path`, brings in what it includes and imports through `loader`, and
/// resolves it; `Err` when a folder in `allow` cannot be found. Never panics, whatever the text.
pub fn check_source(loader: &dyn Loader, path: &Path, text: &str, allow: &[PathBuf]) -> Result<Checked, String> {
    check_text(loader, path, text, allow, false)
}

/// [`check_source`], where text without a `film` header is checked as a fragment, as
/// [`check_file_or_fragment`] checks a file (for an editor showing an included file).
pub fn check_source_or_fragment(
    loader: &dyn Loader,
    path: &Path,
    text: &str,
    allow: &[PathBuf],
) -> Result<Checked, String> {
    check_text(loader, path, text, allow, true)
}

fn check_text(
    loader: &dyn Loader,
    path: &Path,
    text: &str,
    allow: &[PathBuf],
    fragments: bool,
) -> Result<Checked, String> {
    let mut sources = Sources::new();
    let file = sources.add(path.display().to_string(), text);
    // The project's settings file (`inbetween.project`) adds the folders it allows to `allow`.
    let settings = resolve::settings::find(loader, path).map(|found| {
        let bytes = loader.load(&found).unwrap_or_default();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let id = sources.add(found.display().to_string(), text.as_str());
        let (dirs, diags) = resolve::settings::allowed(loader, id, &found, &text);
        (found, id, dirs, diags)
    });
    let mut allowed = allow.to_vec();
    allowed.extend(settings.iter().flat_map(|(_, _, dirs, _)| dirs.iter().cloned()));
    let mut project = resolve::files::Project::new(loader, path, &allowed)?;
    project.add_source(file, path);
    let mut settings_errors = Vec::new();
    if let Some((found, id, _, diags)) = settings {
        project.add_source(id, &found);
        settings_errors = diags;
    }
    let (ast, mut diagnostics) = syntax::parse_partial(file, text);
    let fragment = fragments && !ast.items.iter().any(|i| matches!(i, syntax::Item::Film(_)));
    let mut sheet = None;
    let mut artwork = Vec::new();
    if diagnostics.is_empty() {
        let resolved = resolve::resolve_file(&mut project, &mut sources, ast.clone(), fragment);
        diagnostics = resolved.diagnostics;
        sheet = resolved.sheet;
        artwork = resolved.artwork;
    }
    if !settings_errors.is_empty() {
        sheet = None;
        diagnostics.splice(0..0, settings_errors);
    }
    Ok(Checked {
        sources,
        diagnostics,
        sheet,
        ast,
        files: project.files,
        artwork,
        fragment,
    })
}
