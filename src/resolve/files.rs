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
    /// The file opened to be read in pieces (a sound, decoded a packet at a time, so a long one is
    /// never held whole), with its length in bytes when known. By default, [`Loader::load`]'s bytes.
    fn open(&self, path: &Path) -> Result<(Box<dyn ReadSeek>, Option<u64>), String> {
        let bytes = self.load(path)?;
        let len = bytes.len() as u64;
        Ok((Box::new(std::io::Cursor::new(bytes)), Some(len)))
    }
}

/// A file being read in pieces: what [`Loader::open`] gives.
pub trait ReadSeek: std::io::Read + std::io::Seek + Send + Sync {}
impl<T: std::io::Read + std::io::Seek + Send + Sync> ReadSeek for T {}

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

    fn open(&self, path: &Path) -> Result<(Box<dyn ReadSeek>, Option<u64>), String> {
        let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
        let len = file.metadata().ok().map(|m| m.len());
        Ok((Box::new(file), len))
    }
}

/// Scene files held in memory, by path.
#[derive(Debug, Clone, Default)]
pub struct MemoryLoader {
    pub files: HashMap<PathBuf, Vec<u8>>,
}

impl Loader for MemoryLoader {
    /// The file at the path, or at the path with `..` folded (`shots/sub/../scene.dope`).
    fn load(&self, path: &Path) -> Result<Vec<u8>, String> {
        self.files
            .get(path)
            .or_else(|| self.files.get(&normalise(path)))
            .cloned()
            .ok_or_else(|| "no such file".to_string())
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
    /// The folder of each source file as the loader resolved it: where a path it names is confined,
    /// whatever the spelling of the path the scene was named by (`../scene.dope`, `sub/../scene.dope`).
    resolved_dirs: HashMap<FileId, PathBuf>,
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

/// Whether `path` lies in the folder `root` (both normalised): `root` a prefix, and no `..` left after
/// it (a relative root may begin with `..`, as memory's folders do: `../art/a.svg` lies in `..`).
fn inside(path: &Path, root: &Path) -> bool {
    path.strip_prefix(root)
        .is_ok_and(|rest| !rest.components().any(|c| c == Component::ParentDir))
}

/// The folder as the loader resolves it (the empty folder is the current one), or as written when it
/// cannot be resolved.
pub(super) fn resolve_dir(loader: &dyn Loader, dir: &Path) -> PathBuf {
    let for_loader = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    loader.canonical(for_loader).unwrap_or_else(|_| dir.to_path_buf())
}

impl<'l> Project<'l> {
    /// A project for the scene at `scene`, whose paths may also reach the folders in `allow`; `Err` says
    /// which folder cannot be resolved.
    pub fn new(loader: &'l dyn Loader, scene: &Path, allow: &[PathBuf]) -> Result<Project<'l>, String> {
        let scene_dir = normalise(scene.parent().unwrap_or(Path::new("")));
        let mut roots = vec![resolve_dir(loader, &scene_dir)];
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
            resolved_dirs: HashMap::new(),
            files: Vec::new(),
        })
    }

    /// Notes that source `file` was read from `path`, so the paths it names resolve against its folder.
    pub fn add_source(&mut self, file: FileId, path: &Path) {
        let dir = normalise(path.parent().unwrap_or(Path::new("")));
        self.resolved_dirs.insert(file, resolve_dir(self.loader, &dir));
        self.dirs.insert(file, dir);
        self.note(path);
    }

    fn note(&mut self, path: &Path) {
        if !self.files.iter().any(|f| f == path) {
            self.files.push(path.to_path_buf());
        }
    }

    /// Finds the file a path written in the scene names, or the error: a path out of the scene's folder
    /// (refused before the filesystem is asked anything about it), or a file that cannot be found. Both
    /// are decided on resolved folders, so a scene named `../scene.dope` reads what it reads when named
    /// from its own folder.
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
        let resolved_dir = self.resolved_dirs.get(&span.file).unwrap_or(&self.roots[0]);
        let lexically_inside = !absolute && inside(&normalise(&resolved_dir.join(asked)), &self.roots[0]);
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
        let bytes = self
            .loader
            .load(&at.shown)
            .map_err(|e| cannot_read(span, &at.shown, &e))?;
        Ok(bytes)
    }

    /// Opens a located file through the loader to be read in pieces, listing it in `files` like
    /// [`Project::read`].
    pub fn open(&mut self, span: Span, at: &Located) -> Result<(Box<dyn ReadSeek>, Option<u64>), Diagnostic> {
        self.note(&at.shown);
        self.loader
            .open(&at.shown)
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

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str =
        "film \"t\" {\n  size 64 x 48\n  frames 2\n}\ninclude \"parts/a.dope\"\ncel c {\n  key 0 a\n}\n";

    /// A project in memory: the scene at `shots/scene.dope`, including `shots/parts/a.dope`.
    fn memory() -> MemoryLoader {
        let mut loader = MemoryLoader::default();
        loader.files.insert("shots/scene.dope".into(), SCENE.into());
        loader.files.insert(
            "shots/parts/a.dope".into(),
            b"drawing a {\n  stroke (0, 0) (9, 9)\n}\n".to_vec(),
        );
        loader.files.insert("shots/sub/.keep".into(), Vec::new());
        loader
    }

    /// A scene named through `..` (the current folder below it) or `sub/..` reads the files it reads
    /// when named plainly: confinement is decided on the resolved folder, not on the spelling.
    #[test]
    fn a_scene_named_through_dotdot_reads_its_own_folder() {
        let plain = memory();
        let mut above = MemoryLoader::default();
        for (path, bytes) in &plain.files {
            // Seen from `shots/sub`: `shots/x` is `../x`.
            above
                .files
                .insert(Path::new("..").join(path.strip_prefix("shots").unwrap()), bytes.clone());
        }
        for (loader, scene) in [
            (&plain, "shots/scene.dope"),
            (&plain, "shots/sub/../scene.dope"),
            (&plain, "shots/./sub/../scene.dope"),
            (&above, "../scene.dope"),
            (&above, "../sub/../scene.dope"),
        ] {
            let checked = crate::check_file(loader, Path::new(scene)).unwrap();
            assert!(
                checked.diagnostics.is_empty() && checked.sheet.is_some(),
                "{scene}: {}",
                checked.sources.render(&checked.diagnostics, false)
            );
            assert_eq!(checked.files.len(), 2, "{scene}: {:?}", checked.files);
        }
    }

    /// A path that climbs out of a scene named through `..` is still refused, before it is looked for.
    #[test]
    fn a_path_out_of_a_scene_named_through_dotdot_is_refused() {
        let mut loader = MemoryLoader::default();
        loader.files.insert(
            "../scene.dope".into(),
            b"film \"t\" {\n  size 8 x 8\n}\ninclude \"../secret.dope\"\n".to_vec(),
        );
        loader.files.insert(
            "../../secret.dope".into(),
            b"drawing a {\n  stroke (0, 0) (1, 1)\n}\n".to_vec(),
        );
        let checked = crate::check_file(&loader, Path::new("../scene.dope")).unwrap();
        let rendered = checked.sources.render(&checked.diagnostics, false);
        assert!(rendered.contains("leaves the scene's folder"), "{rendered}");
        assert_eq!(checked.files, [PathBuf::from("../scene.dope")]);
    }

    #[test]
    fn inside_takes_roots_that_climb() {
        assert!(inside(Path::new("../art/a.svg"), Path::new("..")));
        assert!(!inside(Path::new("../../a.svg"), Path::new("..")));
        assert!(!inside(Path::new("../a.svg"), Path::new("")));
        assert!(inside(Path::new("/p/a.svg"), Path::new("/p")));
        assert!(!inside(Path::new("/pa.svg"), Path::new("/p")));
    }
}
