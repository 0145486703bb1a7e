//! The manifest beside a render's frames: each frame file it wrote, with the frame's key (what made
//! it) and the file's SHA-256 (what it holds), so the next render of the pattern skips a frame whose key
//! is unchanged and whose file still hashes to the digest recorded, and draws only what changed.
//!
//! One manifest per render process (per shard), named after the pattern and the shard, so shards of one
//! film on a shared folder never write the same manifest; a render reads every manifest of the pattern
//! (each frame may be recorded by several: any record matching both the key and the file will do). A
//! manifest is written through the one write helper like any file: it is whole or absent.

use super::{ExportError, FrameKey, FramePattern, OUTPUT_VERSION, write_file};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The SHA-256 of bytes, in hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    digest.iter().map(|b| format!("{b:02x}")).collect()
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
    /// The frame's key: what determined the file's bytes.
    pub key: FrameKey,
}

/// A render's record of the frames it wrote.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// `2`; a manifest of another version (version 1 kept scene digests, not keys) is not read.
    pub version: u32,
    /// [`OUTPUT_VERSION`] when it was written. Keys hold it too; a manifest of another output version
    /// is passed over whole rather than key by key.
    pub output: u32,
    pub frames: BTreeMap<u32, Entry>,
}

const VERSION: u32 = 2;

impl Default for Manifest {
    fn default() -> Manifest {
        Manifest {
            version: VERSION,
            output: OUTPUT_VERSION,
            frames: BTreeMap::new(),
        }
    }
}

impl Manifest {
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

    /// Every record of a frame in the manifests of `pattern` (unreadable manifests and ones of another
    /// version or output version are passed over), by frame, in the manifests' name order.
    pub fn read_all(pattern: &FramePattern) -> BTreeMap<u32, Vec<Entry>> {
        let mut out: BTreeMap<u32, Vec<Entry>> = BTreeMap::new();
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
        for m in names.iter().filter_map(|path| Manifest::read(path)) {
            for (frame, entry) in m.frames {
                out.entry(frame).or_default().push(entry);
            }
        }
        out
    }

    /// The manifest at `path`, if it is one of this version and output version.
    pub fn read(path: &Path) -> Option<Manifest> {
        let text = std::fs::read_to_string(path).ok()?;
        serde_json::from_str::<Manifest>(&text)
            .ok()
            .filter(|m| m.version == VERSION && m.output == OUTPUT_VERSION)
    }

    /// Writes the manifest whole (synced first when `fsync`).
    pub fn write(&self, path: &Path, fsync: bool) -> Result<(), ExportError> {
        let text = serde_json::to_string_pretty(self).expect("a manifest serialises");
        write_file(path, text.as_bytes(), fsync)
    }
}

/// The keys a scene's goldens were blessed with, beside them (`GOLDEN/<scene>/keys.json`, written by
/// `verify --update`): a frame that fails against its golden is a scene change when its key differs
/// from the one recorded, and a renderer change when it is the same.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct GoldenKeys {
    /// [`OUTPUT_VERSION`] when the goldens were blessed.
    pub output: u32,
    /// The rasteriser that drew them, by its word: keys of another one say nothing about them.
    pub raster: String,
    pub frames: BTreeMap<u32, FrameKey>,
}

impl GoldenKeys {
    /// The file's name in a scene's golden folder.
    pub const FILE: &'static str = "keys.json";

    pub fn new(raster: &str) -> GoldenKeys {
        GoldenKeys {
            output: OUTPUT_VERSION,
            raster: raster.to_string(),
            frames: BTreeMap::new(),
        }
    }

    /// The keys in `folder`; `None` when there is no file or it cannot be read as one (the goldens are
    /// then judged without keys).
    pub fn read(folder: &Path) -> Option<GoldenKeys> {
        let text = std::fs::read_to_string(folder.join(Self::FILE)).ok()?;
        serde_json::from_str(&text).ok()
    }

    /// Writes the keys into `folder` (created if need be), whole.
    pub fn write(&self, folder: &Path) -> Result<(), ExportError> {
        let mut text = serde_json::to_string_pretty(self).expect("keys serialise");
        text.push('\n');
        super::write_file_creating(&folder.join(Self::FILE), text.as_bytes())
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
    fn records_are_found_by_pattern_and_version() {
        let dir = tempfile::tempdir().unwrap();
        let pattern = FramePattern::parse(&format!("{}/f_####.png", dir.path().display())).unwrap();
        let entry = |key: u8| Entry {
            file: "f_0003.png".into(),
            sha256: sha256_hex(b"x"),
            key: FrameKey([key; 32]),
        };
        let mut m = Manifest::default();
        m.frames.insert(3, entry(1));
        m.write(&Manifest::path(&pattern, Some((0, 2))), false).unwrap();
        let mut other = Manifest::default();
        other.frames.insert(3, entry(2));
        other.write(&Manifest::path(&pattern, Some((1, 2))), false).unwrap();
        let mut old = Manifest {
            output: OUTPUT_VERSION + 1,
            ..Manifest::default()
        };
        old.frames.insert(4, entry(3));
        old.write(&Manifest::path(&pattern, None), false).unwrap();
        let found = Manifest::read_all(&pattern);
        assert_eq!(found.keys().copied().collect::<Vec<_>>(), [3]);
        assert_eq!(found[&3], [entry(1), entry(2)]);
        let other_pattern = FramePattern::parse(&format!("{}/g_####.png", dir.path().display())).unwrap();
        assert!(Manifest::read_all(&other_pattern).is_empty());
    }
}
