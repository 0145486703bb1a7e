//! How a scene reads files. The seam is the [`Loader`] (the filesystem, [`FileLoader`], in the CLI;
//! memory, [`MemoryLoader`], in tests), the one way scene files are read; the crate root re-exports
//! all three. Above it, the [`Project`]: the files a scene reads besides itself (`include`, SVG
//! artwork), every path resolved against the file that writes it, kept inside the scene's folder (or a
//! folder allowed with `--allow-path`) with symbolic links resolved, and read through the loader, each
//! file listed once in `files` (what `watch` watches).
//!
//! Why refuse paths out of the folder: a scene may come from someone else, and rendering it must not read
//! the renderer's machine (`include "/etc/passwd"`, `from "../../secrets.svg"`).

use crate::diag::{Diagnostic, FileId, Span};
use crate::syntax::Spanned;
use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

/// Reads the files a scene is made of: the filesystem in the CLI, memory in tests. The one way scene
/// files are read, so a scene that reads other files (`include`, SVG artwork) reads them through here.
pub trait Loader {
    /// The bytes of a file, or why it cannot be read (said as `cannot read `PATH`: WHY`).
    fn load(&self, path: &Path) -> Result<Vec<u8>, String>;
    /// The path with every symbolic link resolved (`..` folded), or why it cannot be found: what tells
    /// whether a path a scene names stays inside its folder, and two names of one file apart.
    fn canonical(&self, path: &Path) -> Result<PathBuf, String>;
}

/// Reads scene files from disk.
#[derive(Debug, Clone, Copy, Default)]
pub struct FileLoader;

impl Loader for FileLoader {
    fn load(&self, path: &Path) -> Result<Vec<u8>, String> {
        std::fs::read(path).map_err(|e| e.to_string())
    }

    fn canonical(&self, path: &Path) -> Result<PathBuf, String> {
        std::fs::canonicalize(path).map_err(|e| e.to_string())
    }
}

/// Scene files held in memory, by path.
#[derive(Debug, Clone, Default)]
pub struct MemoryLoader {
    pub files: HashMap<PathBuf, Vec<u8>>,
}

impl Loader for MemoryLoader {
    fn load(&self, path: &Path) -> Result<Vec<u8>, String> {
        self.files.get(path).cloned().ok_or_else(|| "no such file".to_string())
    }

    /// Memory has no links: the path with `..` folded, if it is a file or a folder of files.
    fn canonical(&self, path: &Path) -> Result<PathBuf, String> {
        let path = normalise(path);
        let found = self.files.keys().any(|f| {
            let f = normalise(f);
            f == path || f.starts_with(&path)
        });
        if found {
            Ok(path)
        } else {
            Err("no such file or folder".to_string())
        }
    }
}

/// The scene's files: where each source lies, which folders paths may reach, what has been read.
pub struct Project<'l> {
    loader: &'l dyn Loader,
    /// The scene's folder as written (for messages) and resolved by the loader.
    scene_dir: PathBuf,
    /// Resolved folders that paths may reach: the scene's folder, then each `--allow-path`.
    roots: Vec<PathBuf>,
    /// The folder of each source file, as written, to resolve the relative paths it names.
    dirs: HashMap<FileId, PathBuf>,
    /// Every file read, the scene first, each once (by its path as shown).
    pub files: Vec<PathBuf>,
    /// The scene file itself, resolved: where an include cycle closes.
    pub scene: PathBuf,
}

/// A path a scene names, found: as shown in messages (relative, as the user wrote it, `..` folded) and
/// as the loader resolved it (symbolic links followed), the key that tells two names of one file apart.
pub struct Located {
    pub shown: PathBuf,
    pub resolved: PathBuf,
}

/// `a/./b/../c` → `a/c` without touching the filesystem; a `..` that would climb above the start is kept.
pub fn normalise(path: &Path) -> PathBuf {
    let mut out: Vec<Component> = Vec::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => match out.last() {
                Some(Component::Normal(_)) => {
                    out.pop();
                }
                Some(Component::RootDir | Component::Prefix(_)) => {}
                _ => out.push(c),
            },
            _ => out.push(c),
        }
    }
    out.iter().collect()
}

/// Whether `path` lies in the folder `root` (both normalised): no `..` left, and `root` a prefix.
fn inside(path: &Path, root: &Path) -> bool {
    !path.components().any(|c| c == Component::ParentDir) && path.starts_with(root)
}

impl<'l> Project<'l> {
    /// A project for the scene at `scene`, whose paths may also reach the folders in `allow`; `Err` says
    /// which folder cannot be resolved.
    pub fn new(loader: &'l dyn Loader, scene: &Path, allow: &[PathBuf]) -> Result<Project<'l>, String> {
        let scene_dir = normalise(scene.parent().unwrap_or(Path::new("")));
        let dir_for_loader = if scene_dir.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            scene_dir.clone()
        };
        let mut roots = vec![loader.canonical(&dir_for_loader).unwrap_or_else(|_| scene_dir.clone())];
        for dir in allow {
            let resolved = loader
                .canonical(dir)
                .map_err(|e| format!("cannot use `--allow-path {}`: {e}", dir.display()))?;
            roots.push(resolved);
        }
        let resolved_scene = loader.canonical(scene).unwrap_or_else(|_| normalise(scene));
        Ok(Project {
            scene: resolved_scene,
            loader,
            scene_dir,
            roots,
            dirs: HashMap::new(),
            files: Vec::new(),
        })
    }

    /// Notes that source `file` was read from `path`, so the paths it names resolve against its folder.
    pub fn add_source(&mut self, file: FileId, path: &Path) {
        self.dirs
            .insert(file, normalise(path.parent().unwrap_or(Path::new(""))));
        self.note(path);
    }

    fn note(&mut self, path: &Path) {
        if !self.files.iter().any(|f| f == path) {
            self.files.push(path.to_path_buf());
        }
    }

    /// Finds the file a path written in the scene names, or the error: a path out of the scene's folder
    /// (refused before the filesystem is asked anything), or a file that cannot be found.
    pub fn locate(&self, written: &Spanned<String>) -> Result<Located, Diagnostic> {
        let span = written.span;
        if written.value.is_empty() {
            return Err(Diagnostic::error(span, "the path is empty").with_label("expected a file name here"));
        }
        let dir = self
            .dirs
            .get(&span.file)
            .cloned()
            .unwrap_or_else(|| self.scene_dir.clone());
        let asked = Path::new(&written.value);
        let absolute = asked.has_root();
        let shown = normalise(&dir.join(asked));
        let lexically_inside = !absolute && inside(&shown, &self.scene_dir);
        let allowed_elsewhere = self.roots.len() > 1;
        if !lexically_inside && !allowed_elsewhere {
            return Err(self.outside(span, &written.value, absolute, false));
        }
        let resolved = self
            .loader
            .canonical(&shown)
            .map_err(|e| cannot_read(span, &shown, &e))?;
        if !self.roots.iter().any(|root| inside(&resolved, root)) {
            return Err(self.outside(span, &written.value, absolute, lexically_inside));
        }
        Ok(Located { shown, resolved })
    }

    /// Reads a located file through the loader, listing it in `files` (also when it cannot be read, so
    /// that `watch` sees it appear).
    pub fn read(&mut self, span: Span, at: &Located) -> Result<Vec<u8>, Diagnostic> {
        self.note(&at.shown);
        self.loader
            .load(&at.shown)
            .map_err(|e| cannot_read(span, &at.shown, &e))
    }

    fn outside(&self, span: Span, written: &str, absolute: bool, by_link: bool) -> Diagnostic {
        let folder = if self.scene_dir.as_os_str().is_empty() {
            "the current folder".to_string()
        } else {
            format!("`{}`", self.scene_dir.display())
        };
        let (message, label) = if by_link {
            (
                format!("the path `{written}` leads out of the scene's folder"),
                format!("a symbolic link on the way leads outside {folder}"),
            )
        } else if absolute {
            (format!("the path `{written}` is absolute"), format!("outside {folder}"))
        } else {
            (
                format!("the path `{written}` leaves the scene's folder"),
                format!("outside {folder}"),
            )
        };
        Diagnostic::error(span, message).with_label(label).with_hint(
            "a scene reads only files in its own folder and below, so that a scene from someone else cannot read your machine; write the path relative to this file, or allow a folder with `--allow-path DIR`",
        )
    }
}

fn cannot_read(span: Span, path: &Path, why: &str) -> Diagnostic {
    Diagnostic::error(span, format!("cannot read `{}`: {why}", path.display())).with_label("this file")
}
