//! The scene as the page sees it, kept up to date (scene text + what it reads → the last good sheet,
//! its exposure sheet and the diagnostics of the last check): the files a scene reads are watched, every
//! change checked again at once, and each check published to whoever waits for the next ([`Live::wait`]:
//! the pages' event streams). The scene's own text is the file's (`inbetween serve`) or an editor's
//! unsaved text pushed by the language server ([`Live::push`]); what it includes and imports is read
//! from the disk either way. The language server also cues a frame ([`Live::cue`]) for the pages to
//! seek to.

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
    /// An editor's text of the scene, with one more for each push; `None`: the file's.
    editor: Option<Mutex<(u64, Arc<String>)>>,
    /// Signalled on each push, so the watcher checks it at once.
    pushed: Condvar,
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
    /// The texts `sheet` was checked from (where a click's stroke is drawn).
    pub sources: Arc<Sources>,
    /// The exposure sheet of `sheet`, as JSON.
    pub xsheet: Arc<String>,
    /// The page's view of this state, as JSON (`/status.json` and each event).
    pub status: Arc<String>,
    /// One more for each frame cued by the editor, and the frame.
    pub cue: (u64, u32),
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
    /// The film has sound (`/sound.wav`).
    sound: bool,
}

/// What a check found, before it is published.
pub struct Outcome {
    sheet: Option<(Sheet, Sources, String)>,
    diagnostics: String,
    errors: usize,
    files: Vec<PathBuf>,
}

/// Checks the scene (`text`, an editor's, or else the file's): its sheet and exposure sheet, the
/// diagnostics as `check` words them, the files read (the scene first). A scene that cannot be read is
/// one error, said as `check` says it.
pub fn check(scene: &Path, text: Option<&str>, quiet: bool) -> Outcome {
    let checked = match text {
        Some(text) => inbetween::check_source_or_fragment(&FileLoader, scene, text, allowed()),
        None => inbetween::check_file_allowing(&FileLoader, scene, allowed()),
    };
    let checked = match checked {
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
        (sheet, sources, xsheet)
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
    /// The scene after its first check; `text`: an editor's text of it, which [`Live::push`] replaces
    /// (else the file's is read).
    pub fn new(scene: PathBuf, text: Option<String>, quiet: bool) -> (Live, Vec<PathBuf>) {
        let first = check(&scene, text.as_deref(), quiet);
        let empty = State {
            version: 0,
            sheet_version: 0,
            sheet: None,
            sources: Arc::new(Sources::new()),
            xsheet: Arc::new("null".into()),
            status: Arc::new(String::new()),
            cue: (0, 0),
        };
        let live = Live {
            scene,
            quiet,
            editor: text.map(|t| Mutex::new((0, Arc::new(t)))),
            pushed: Condvar::new(),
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

    /// The state once its version or its cue is past `seen`'s, or `None` after `timeout` (or when the
    /// server stops).
    pub fn wait(&self, seen: &State, timeout: Duration) -> Option<State> {
        let deadline = Instant::now() + timeout;
        let mut state = self.lock();
        while state.version <= seen.version && state.cue.0 <= seen.cue.0 {
            let left = deadline.checked_duration_since(Instant::now())?;
            if self.stop.load(Ordering::Relaxed) {
                return None;
            }
            let waited = self.changed.wait_timeout(state, left.min(Duration::from_millis(500)));
            state = waited.unwrap_or_else(PoisonError::into_inner).0;
        }
        Some(state.clone())
    }

    /// Replaces the editor's text of the scene (checked by [`Live::watch`] at once); nothing for a
    /// scene read from its file.
    pub fn push(&self, text: String) {
        if let Some(editor) = &self.editor {
            let mut editor = editor.lock().unwrap_or_else(PoisonError::into_inner);
            *editor = (editor.0 + 1, Arc::new(text));
            self.pushed.notify_all();
        }
    }

    /// Waits 5 ms, or less when the editor pushes a text after the `seen`th.
    fn pause(&self, seen: u64) {
        let tick = Duration::from_millis(5);
        match &self.editor {
            Some(editor) => {
                let editor = editor.lock().unwrap_or_else(PoisonError::into_inner);
                let _ = self.pushed.wait_timeout_while(editor, tick, |e| e.0 == seen);
            }
            None => std::thread::sleep(tick),
        }
    }

    /// The editor's text and its push count, if the scene is an editor's.
    fn pushed(&self) -> Option<(u64, Arc<String>)> {
        let editor = self.editor.as_ref()?;
        let editor = editor.lock().unwrap_or_else(PoisonError::into_inner);
        Some((editor.0, Arc::clone(&editor.1)))
    }

    /// What `files` hold now, the scene's text as the editor has it: what [`Live::watch`] starts from.
    pub fn seen(&self, files: &[PathBuf]) -> Vec<Option<Vec<u8>>> {
        self.contents(files, self.pushed().as_ref())
    }

    /// Asks the pages to show frame `frame` (the editor's cursor is on its key).
    pub fn cue(&self, frame: u32) {
        let mut state = self.lock();
        state.cue = (state.cue.0 + 1, frame);
        drop(state);
        self.changed.notify_all();
    }

    /// The files read, with the scene's own text as the editor has it when it is an editor's.
    fn contents(&self, files: &[PathBuf], pushed: Option<&(u64, Arc<String>)>) -> Vec<Option<Vec<u8>>> {
        let mut read = snapshot(files);
        if let Some((_, text)) = pushed
            && let Some(i) = files.iter().position(|f| *f == self.scene)
        {
            read[i] = Some(text.as_bytes().to_vec());
        }
        read
    }

    /// Publishes a check and wakes the waiters; the files to watch now.
    fn publish(&self, outcome: Outcome) -> Vec<PathBuf> {
        let mut state = self.lock();
        state.version += 1;
        let ok = outcome.errors == 0;
        if let Some((sheet, sources, xsheet)) = outcome.sheet {
            state.sheet_version += 1;
            state.sheet = Some(Arc::new(sheet));
            state.sources = Arc::new(sources);
            state.xsheet = Arc::new(xsheet);
        }
        let film = state.sheet.as_ref().map(|s| Film {
            title: &s.film.title,
            width: s.film.width,
            height: s.film.height,
            rate: s.film.rate,
            frames: s.film.frames,
            opaque: s.film.background.is_some_and(|c| c.a >= 1.0),
            sound: s.sound.is_some(),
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

    /// Watches `files` (and then whatever each check read) and the editor's pushes until the server
    /// stops: metadata and pushes every 5 ms, contents when they change and every quarter second; each
    /// change checked again at once. A check with errors is published only once the files have held
    /// still for 60 ms, so an editor's save in two steps (truncate, write), or a word half typed, shows
    /// no errors that are not there. `contents` is what the files held when the first check was
    /// published (taken before the URL is given, so that no change a page could make after loading it
    /// is missed).
    pub fn watch(&self, mut files: Vec<PathBuf>, mut contents: Vec<Option<Vec<u8>>>) {
        let mut stamps = stamps_of(&files);
        let mut pushes = self.pushed().map_or(0, |p| p.0);
        let mut ticks = 0u32;
        while !self.stop.load(Ordering::Relaxed) {
            self.pause(pushes);
            ticks += 1;
            let now = stamps_of(&files);
            let pushed = self.pushed();
            let pushed_now = pushed.as_ref().map_or(0, |p| p.0);
            if now == stamps && pushed_now == pushes && !ticks.is_multiple_of(50) {
                continue;
            }
            (stamps, pushes) = (now, pushed_now);
            let read = self.contents(&files, pushed.as_ref());
            if read == contents {
                continue;
            }
            contents = read;
            let outcome = check(&self.scene, pushed.as_ref().map(|p| p.1.as_str()), self.quiet);
            if outcome.errors > 0 {
                std::thread::sleep(Duration::from_millis(60));
                if self.contents(&files, self.pushed().as_ref()) != contents {
                    // Still changing: checked again on the next round.
                    contents.clear();
                    continue;
                }
            }
            let read_now = self.publish(outcome);
            if read_now != files {
                files = read_now;
                stamps = stamps_of(&files);
                contents = self.contents(&files, pushed.as_ref());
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
