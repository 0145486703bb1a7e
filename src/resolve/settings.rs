//! The project's settings file, [`SETTINGS`] (`inbetween.project`): what the command line would say
//! for every scene of a project, written once at its root — today the folders its scenes may read
//! besides their own (`allow-path`, as `--allow-path`), which the language server cannot be given on
//! a command line.
//!
//! How it is found: from the scene's folder (symbolic links resolved) up, the first folder holding
//! `inbetween.project`; the walk stops at a repository's root (a folder holding `.git`, `.hg`, `.jj`
//! or `.svn`, whose own settings file still counts) and at the root of the filesystem. Never from the
//! scene's text: a scene cannot widen what it may read.
//!
//! The format, one setting a line, `#` starting a comment line:
//! ```text
//! allow-path ../shared-art       # relative to the settings file's folder
//! allow-path "/srv/studio/a library"
//! ```

use super::files::{Loader, normalise, resolve_dir};
use crate::diag::{Diagnostic, FileId, Span};
use std::path::{Path, PathBuf};

/// The settings file's name.
pub const SETTINGS: &str = "inbetween.project";

/// What marks a repository's root, where the walk up stops.
const REPOSITORY_ROOTS: [&str; 4] = [".git", ".hg", ".jj", ".svn"];

/// The settings file that governs the scene at `scene`, if any (see the module docs).
pub fn find(loader: &dyn Loader, scene: &Path) -> Option<PathBuf> {
    let dir = normalise(scene.parent().unwrap_or(Path::new("")));
    let mut dir = resolve_dir(loader, &dir);
    loop {
        let candidate = dir.join(SETTINGS);
        if loader.load(&candidate).is_ok() {
            return Some(candidate);
        }
        if REPOSITORY_ROOTS.iter().any(|r| loader.canonical(&dir.join(r)).is_ok()) {
            return None;
        }
        if !dir.pop() || dir.as_os_str().is_empty() {
            return None;
        }
    }
}

/// The folders a settings file allows, resolved against its folder (`path`), and the errors in it,
/// each at its place in `file` (its text `text`): an unknown setting, a setting without its value, a
/// folder that cannot be found.
pub fn allowed(loader: &dyn Loader, file: FileId, path: &Path, text: &str) -> (Vec<PathBuf>, Vec<Diagnostic>) {
    let base = path.parent().unwrap_or(Path::new(""));
    let mut dirs = Vec::new();
    let mut diags = Vec::new();
    let mut at = 0;
    for line in text.split_inclusive('\n') {
        let start = at;
        at += line.len();
        let body = line.trim_end();
        let key = body.trim_start();
        if key.is_empty() || key.starts_with('#') {
            continue;
        }
        let key_start = start + body.len() - key.len();
        let (key, value) = key.split_once(char::is_whitespace).unwrap_or((key, ""));
        let key_span = Span::new(file, key_start, key_start + key.len());
        if key != "allow-path" {
            diags.push(
                Diagnostic::error(key_span, format!("`{key}` is not a setting"))
                    .with_label("unknown setting")
                    .with_hint("the one setting is `allow-path FOLDER` (a folder scenes may read besides their own)"),
            );
            continue;
        }
        let value_start = start + body.len() - value.trim_start().len();
        let value = value.trim_start();
        let value_span = Span::new(file, value_start, value_start + value.len());
        let folder = match value.strip_prefix('"') {
            Some(quoted) => match quoted.strip_suffix('"') {
                Some(inner) => inner,
                None => {
                    diags.push(
                        Diagnostic::error(value_span, "the folder's closing `\"` is missing")
                            .with_label("a quoted folder ends with `\"`"),
                    );
                    continue;
                }
            },
            None => value,
        };
        if folder.is_empty() {
            diags.push(
                Diagnostic::error(key_span, "`allow-path` needs a folder")
                    .with_label("no folder after it")
                    .with_hint("write `allow-path ../shared-art` (relative to this file's folder)"),
            );
            continue;
        }
        let dir = base.join(folder);
        match loader.canonical(&dir) {
            Ok(resolved) => dirs.push(resolved),
            Err(e) => diags.push(
                Diagnostic::error(value_span, format!("cannot use `allow-path {folder}`: {e}"))
                    .with_label(format!("`{}` cannot be found", normalise(&dir).display())),
            ),
        }
    }
    (dirs, diags)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MemoryLoader;

    fn memory(files: &[&str]) -> MemoryLoader {
        let mut loader = MemoryLoader::default();
        for f in files {
            loader.files.insert(PathBuf::from(f), Vec::new());
        }
        loader
    }

    #[test]
    fn the_nearest_settings_file_up_to_the_repository_root_governs() {
        let loader = memory(&[
            "/p/inbetween.project",
            "/p/shots/a/scene.dope",
            "/p/shots/inbetween.project",
            "/q/.git/HEAD",
            "/q/shots/scene.dope",
            "/inbetween.project",
        ]);
        let found = |scene: &str| find(&loader, Path::new(scene));
        assert_eq!(
            found("/p/shots/a/scene.dope"),
            Some(PathBuf::from("/p/shots/inbetween.project"))
        );
        assert_eq!(found("/p/scene.dope"), Some(PathBuf::from("/p/inbetween.project")));
        // The repository's root ends the walk: the settings above it are another project's.
        assert_eq!(found("/q/shots/scene.dope"), None);
        assert_eq!(found("/r/scene.dope"), Some(PathBuf::from("/inbetween.project")));
    }

    #[test]
    fn allow_paths_are_relative_to_the_file_and_errors_are_placed() {
        let loader = memory(&["/p/art/a.svg", "/srv/lib/b.svg"]);
        let text = "# shared art\nallow-path ../p/art\n  allow-path \"/srv/lib\"\nallow-path\nallow-paths x\nallow-path /nowhere\n";
        let (dirs, diags) = allowed(&loader, FileId(1), Path::new("/q/inbetween.project"), text);
        assert_eq!(dirs, [PathBuf::from("/p/art"), PathBuf::from("/srv/lib")]);
        let said: Vec<(&str, &str)> = diags
            .iter()
            .map(|d| (d.message.as_str(), &text[d.span.start as usize..d.span.end as usize]))
            .collect();
        assert_eq!(
            said,
            [
                ("`allow-path` needs a folder", "allow-path"),
                ("`allow-paths` is not a setting", "allow-paths"),
                ("cannot use `allow-path /nowhere`: no such file or folder", "/nowhere")
            ]
        );
    }
}
