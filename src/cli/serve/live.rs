//! The scene as the page sees it, kept up to date (scene file + what it reads → the last good sheet,
//! its exposure sheet and the diagnostics of the last check): the files a scene reads are watched, every
//! change checked again at once, and each check published to whoever waits for the next ([`Live::wait`]:
//! the pages' event streams).

use super::xsheet::Xsheet;
use crate::cli::scene::{allowed, emit_diagnostics};
use crate::cli::watch::snapshot;
use inbetween::diag::{self, Diagnostic, Sources};
use inbetween::model::Sheet;
use inbetween::{Checked, FileLoader};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant, SystemTime};

/// The scene served, shared by the watcher and the request threads.
pub struct Live {
    scene: PathBuf,
    quiet: bool,
    state: Mutex<State>,
    changed: Condvar,
    /// Set when the server stops: waiters return.
    pub stop: AtomicBool,
}

/// What the last check published.
#[derive(Clone)]
pub struct State {
    /// One more for each check published.
    pub version: u64,
    /// One more for each sheet that checked: the frames' version.
    pub sheet_version: u64,
    /// The last sheet that checked (kept while the scene has errors).
    pub sheet: Option<Arc<Sheet>>,
    /// The exposure sheet of `sheet`, as JSON.
    pub xsheet: Arc<String>,
    /// The page's view of this state, as JSON (`/status.json` and each event).
    pub status: Arc<String>,
}

/// The status the page is sent: the film of the last good sheet and the last check's diagnostics.
#[derive(serde::Serialize)]
struct Status<'a> {
    version: u64,
    sheet: u64,
    /// The last check found errors (the frames shown are the last good sheet's).
    errors: usize,
    /// The last check's diagnostics when it found errors, as `check` prints them (plain text): every
    /// error and warning. Empty when the scene checks.
    diagnostics: &'a str,
    /// The warnings of a scene that checks, as `check` prints them.
    warnings: &'a str,
    film: Option<Film<'a>>,
}

#[derive(serde::Serialize)]
struct Film<'a> {
    title: &'a str,
    width: u32,
    height: u32,
    rate: f64,
    frames: u32,
    opaque: bool,
}

/// What a check found, before it is published.
pub struct Outcome {
    sheet: Option<(Sheet, String)>,
    diagnostics: String,
    errors: usize,
    files: Vec<PathBuf>,
}

/// Checks the scene: its sheet and exposure sheet, the diagnostics as `check` words them, the files
/// read (the scene first). A scene that cannot be read is one error, said as `check` says it.
pub fn check(scene: &Path, quiet: bool) -> Outcome {
    let checked = match inbetween::check_file_allowing(&FileLoader, scene, allowed()) {
        Ok(checked) => checked,
        Err(message) => {
            if !quiet {
                stderr!("error: {message}");
            }
            return Outcome {
                sheet: None,
                diagnostics: format!("error: {message}\n"),
                errors: 1,
                files: vec![scene.to_path_buf()],
            };
        }
    };
    let Checked {
        sources,
        diagnostics,
        sheet,
        files,
        ..
    } = checked;
    emit_diagnostics(&sources, &diagnostics, quiet);
    let errors = diag::error_count(&diagnostics);
    let text = render(&sources, &diagnostics);
    let sheet = sheet.map(|sheet| {
        let xsheet = serde_json::to_string(&Xsheet::of(&sheet, &sources)).unwrap_or_default();
        (sheet, xsheet)
    });
    Outcome {
        sheet,
        diagnostics: text,
        errors,
        files,
    }
}

/// Diagnostics as `check` prints them without colour.
fn render(sources: &Sources, diagnostics: &[Diagnostic]) -> String {
    sources.render(diagnostics, false)
}

impl Live {
    /// The scene after its first check.
    pub fn new(scene: PathBuf, quiet: bool, first: Outcome) -> (Live, Vec<PathBuf>) {
        let empty = State {
            version: 0,
            sheet_version: 0,
            sheet: None,
            xsheet: Arc::new("null".into()),
            status: Arc::new(String::new()),
        };
        let live = Live {
            scene,
            quiet,
            state: Mutex::new(empty),
            changed: Condvar::new(),
            stop: AtomicBool::new(false),
        };
        let files = live.publish(first);
        (live, files)
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The state now.
    pub fn now(&self) -> State {
        self.lock().clone()
    }

    /// The state once its version is past `seen`, or `None` after `timeout` (or when the server stops).
    pub fn wait(&self, seen: u64, timeout: Duration) -> Option<State> {
        let deadline = Instant::now() + timeout;
        let mut state = self.lock();
        while state.version <= seen {
            let left = deadline.checked_duration_since(Instant::now())?;
            if self.stop.load(Ordering::Relaxed) {
                return None;
            }
            let waited = self.changed.wait_timeout(state, left.min(Duration::from_millis(500)));
            state = waited.unwrap_or_else(PoisonError::into_inner).0;
        }
        Some(state.clone())
    }

    /// Publishes a check and wakes the waiters; the files to watch now.
    fn publish(&self, outcome: Outcome) -> Vec<PathBuf> {
        let mut state = self.lock();
        state.version += 1;
        let ok = outcome.errors == 0;
        if let Some((sheet, xsheet)) = outcome.sheet {
            state.sheet_version += 1;
            state.sheet = Some(Arc::new(sheet));
            state.xsheet = Arc::new(xsheet);
        }
        let film = state.sheet.as_ref().map(|s| Film {
            title: &s.film.title,
            width: s.film.width,
            height: s.film.height,
            rate: s.film.rate,
            frames: s.film.frames,
            opaque: s.film.background.is_some_and(|c| c.a >= 1.0),
        });
        let status = Status {
            version: state.version,
            sheet: state.sheet_version,
            errors: outcome.errors,
            diagnostics: if ok { "" } else { &outcome.diagnostics },
            warnings: if ok { &outcome.diagnostics } else { "" },
            film,
        };
        let status = serde_json::to_string(&status).unwrap_or_default();
        state.status = Arc::new(status);
        drop(state);
        self.changed.notify_all();
        let mut files = outcome.files;
        if !files.contains(&self.scene) {
            files.insert(0, self.scene.clone());
        }
        files
    }

    /// Watches `files` (and then whatever each check read) until the server stops: metadata every
    /// 5 ms, contents when it changes and every quarter second; each change checked again at once. A
    /// check with errors is published only once the files have held still for 60 ms, so an editor's
    /// save in two steps (truncate, write) shows no errors that are not there.
    /// `contents` is what the files held when the first check was published (taken before the URL is
    /// printed, so that no change a page could make after loading it is missed).
    pub fn watch(&self, mut files: Vec<PathBuf>, mut contents: Vec<Option<Vec<u8>>>) {
        let mut stamps = stamps_of(&files);
        let mut ticks = 0u32;
        while !self.stop.load(Ordering::Relaxed) {
            std::thread::sleep(Duration::from_millis(5));
            ticks += 1;
            let now = stamps_of(&files);
            if now == stamps && !ticks.is_multiple_of(50) {
                continue;
            }
            stamps = now;
            let read = snapshot(&files);
            if read == contents {
                continue;
            }
            contents = read;
            let outcome = check(&self.scene, self.quiet);
            if outcome.errors > 0 {
                std::thread::sleep(Duration::from_millis(60));
                if snapshot(&files) != contents {
                    // Still changing: checked again on the next round.
                    contents.clear();
                    continue;
                }
            }
            let read_now = self.publish(outcome);
            if read_now != files {
                files = read_now;
                stamps = stamps_of(&files);
                contents = snapshot(&files);
            }
        }
    }
}

/// Each file's length and modification time, to notice a change without reading it.
type Stamp = Option<(u64, SystemTime)>;

fn stamps_of(files: &[PathBuf]) -> Vec<Stamp> {
    files
        .iter()
        .map(|f| {
            std::fs::metadata(f)
                .ok()
                .and_then(|m| Some((m.len(), m.modified().ok()?)))
        })
        .collect()
}
