//! The manifest beside a render's frames: which frame files this scene and these options made, with
//! each file's SHA-256, so `render --resume` knows which frames are whole and can be skipped.
//!
//! One manifest per render process (per shard), named after the pattern and the shard, so shards of one
//! film on a shared folder never write the same manifest; resuming reads every manifest of the pattern.
//! A manifest is written through the one write helper like any file: it is whole or absent.

use super::{ExportError, FramePattern, write_file};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The SHA-256 of bytes, in hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// The digest a manifest keeps of a scene: the texts it was parsed from (the scene, its includes and
/// motion files) and the bytes of every other file it read (`contents`, as `Checked::contents` keeps
/// them, read once when the scene was checked: SVG artwork is no text of the scene's, yet its drawings
/// come from it), each part's length before it so that two scenes never run together into one.
pub fn scene_digest<'a>(
    texts: impl IntoIterator<Item = &'a str>,
    contents: impl IntoIterator<Item = &'a [u8]>,
) -> String {
    fn part(hasher: &mut Sha256, bytes: &[u8]) {
        hasher.update((bytes.len() as u64).to_le_bytes());
        hasher.update(bytes);
    }
    let mut hasher = Sha256::new();
    for text in texts {
        part(&mut hasher, text.as_bytes());
    }
    for bytes in contents {
        part(&mut hasher, bytes);
    }
    hasher.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// The SHA-256 of a file's contents, in hex.
pub fn file_sha256(path: &Path) -> std::io::Result<String> {
    let mut file = std::fs::File::open(path)?;
    let mut hasher = Sha256::new();
    std::io::copy(&mut file, &mut hasher)?;
    Ok(hasher.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

/// One frame file as written.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Entry {
    pub file: PathBuf,
    pub sha256: String,
}

/// A render's record of the frames it wrote.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// `1`; a manifest of another version is not read.
    pub version: u32,
    /// The SHA-256 of the scene's text (and of every file it read).
    pub scene: String,
    /// Everything besides the scene that changes the bytes of a frame, in words.
    pub options: String,
    pub frames: BTreeMap<u32, Entry>,
}

const VERSION: u32 = 1;

impl Manifest {
    pub fn new(scene: String, options: String) -> Manifest {
        Manifest {
            version: VERSION,
            scene,
            options,
            frames: BTreeMap::new(),
        }
    }

    /// Where the manifest of `pattern` (and shard `index` of `count`) lives: beside the frames, named
    /// after the pattern.
    pub fn path(pattern: &FramePattern, shard: Option<(u32, u32)>) -> PathBuf {
        let base = manifest_prefix(pattern);
        let name = match shard {
            Some((i, n)) => format!("{base}shard-{i}-of-{n}.json"),
            None => format!("{base}json"),
        };
        pattern.path(0).with_file_name(name)
    }

    /// Every frame that manifests of `pattern` record for this scene and options (other manifests,
    /// unreadable ones and ones of another version are passed over).
    pub fn read_all(pattern: &FramePattern, scene: &str, options: &str) -> BTreeMap<u32, Entry> {
        let mut out = BTreeMap::new();
        let first = pattern.path(0);
        let dir = match first.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let prefix = manifest_prefix(pattern);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            return out;
        };
        let mut names: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with(&prefix) && n.ends_with(".json"))
            })
            .collect();
        names.sort();
        for path in names {
            let Ok(text) = std::fs::read_to_string(&path) else {
                continue;
            };
            let Ok(m) = serde_json::from_str::<Manifest>(&text) else {
                continue;
            };
            if m.version == VERSION && m.scene == scene && m.options == options {
                out.extend(m.frames);
            }
        }
        out
    }

    /// Writes the manifest whole (synced first when `fsync`).
    pub fn write(&self, path: &Path, fsync: bool) -> Result<(), ExportError> {
        let text = serde_json::to_string_pretty(self).expect("a manifest serialises");
        write_file(path, text.as_bytes(), fsync)
    }
}

/// `.NAME.manifest.` for a pattern whose file name is `NAME` (placeholders kept, `#`s as written).
fn manifest_prefix(pattern: &FramePattern) -> String {
    format!(".{}.manifest.", pattern.file_name_pattern())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manifests_are_found_by_pattern_scene_and_options() {
        let dir = tempfile::tempdir().unwrap();
        let pattern = FramePattern::parse(&format!("{}/f_####.png", dir.path().display())).unwrap();
        let mut m = Manifest::new("s".into(), "o".into());
        m.frames.insert(
            3,
            Entry {
                file: "f_0003.png".into(),
                sha256: sha256_hex(b"x"),
            },
        );
        m.write(&Manifest::path(&pattern, Some((0, 2))), false).unwrap();
        let mut other = Manifest::new("s".into(), "other options".into());
        other.frames.insert(4, m.frames[&3].clone());
        other.write(&Manifest::path(&pattern, Some((1, 2))), false).unwrap();
        let found = Manifest::read_all(&pattern, "s", "o");
        assert_eq!(found.keys().copied().collect::<Vec<_>>(), [3]);
        assert!(Manifest::read_all(&pattern, "another scene", "o").is_empty());
    }
}
