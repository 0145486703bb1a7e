//! The names of temporary files, and the sweep of those that killed renders left behind.
//!
//! A temporary file is `.NAME.MACHINE-PID-START.N.part`: MACHINE is eight hex digits of a hash of this
//! boot of this machine (the kernel's boot id, the host name and the PID namespace), PID the writer's
//! process id, START the clock tick since boot at which that process started (`/proc/PID/stat`'s 22nd
//! field), N a count of the process's temporary files. A later render of the same pattern removes a
//! temporary file of one of its frames when its MACHINE is this one and `/proc/PID` is absent or started
//! at another tick (the PID was reused): its writer is dead, as after a SIGKILL. A file of another machine
//! (a folder shared over NFS by a farm), another boot or another PID namespace (a container), and any
//! file when `/proc` cannot say, is kept: a live render's temporary file is never removed.

use super::FramePattern;
use sha2::{Digest, Sha256};
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// A process that writes temporary files, as its names say.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PartOwner {
    machine: String,
    pid: u32,
    start: u64,
}

impl PartOwner {
    /// This process, when `/proc` says who it is.
    pub fn this() -> Option<&'static PartOwner> {
        static THIS: OnceLock<Option<PartOwner>> = OnceLock::new();
        THIS.get_or_init(|| PartOwner::of(std::process::id())).as_ref()
    }

    /// A live process of this machine by id (none if it is gone or `/proc` cannot say).
    pub fn of(pid: u32) -> Option<PartOwner> {
        Some(PartOwner {
            machine: machine()?.to_string(),
            pid,
            start: start_of(pid)?,
        })
    }

    /// The temporary file's name for the `n`th file this process writes to `name`.
    pub fn part_name(&self, name: &str, n: u64) -> String {
        format!(".{name}.{}-{}-{}.{n}.part", self.machine, self.pid, self.start)
    }

    /// Whether the process is still running: its id is in `/proc`, started at the same tick.
    fn alive(&self) -> bool {
        start_of(self.pid) == Some(self.start)
    }
}

/// This boot of this machine, in this PID namespace: the hash of what tells them apart.
fn machine() -> Option<&'static str> {
    static MACHINE: OnceLock<Option<String>> = OnceLock::new();
    MACHINE
        .get_or_init(|| {
            let boot = fs::read_to_string("/proc/sys/kernel/random/boot_id").ok()?;
            let host = fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
            let namespace = fs::read_link("/proc/self/ns/pid").unwrap_or_default();
            let mut hash = Sha256::new();
            for part in [boot.trim(), host.trim(), &namespace.to_string_lossy()] {
                hash.update(part.as_bytes());
                hash.update([0]);
            }
            Some(hash.finalize()[..4].iter().map(|b| format!("{b:02x}")).collect())
        })
        .as_deref()
}

/// When a process started, in clock ticks since boot (`/proc/PID/stat`'s 22nd field).
fn start_of(pid: u32) -> Option<u64> {
    let stat = fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name, in parentheses, may hold spaces and parentheses: count after the last.
    let (_, fields) = stat.rsplit_once(')')?;
    fields.split_whitespace().nth(19)?.parse().ok()
}

/// The file name a temporary file stands in for, and who wrote it.
fn parse(file_name: &str) -> Option<(&str, PartOwner)> {
    let inner = file_name.strip_prefix('.')?.strip_suffix(".part")?;
    let (rest, n) = inner.rsplit_once('.')?;
    let (name, owner) = rest.rsplit_once('.')?;
    n.parse::<u64>().ok()?;
    let mut fields = owner.splitn(3, '-');
    let machine = fields
        .next()
        .filter(|m| m.len() == 8 && m.bytes().all(|b| b.is_ascii_hexdigit()))?;
    let owner = PartOwner {
        machine: machine.to_string(),
        pid: fields.next()?.parse().ok()?,
        start: fields.next()?.parse().ok()?,
    };
    Some((name, owner)).filter(|(name, _)| !name.is_empty())
}

/// Removes the temporary files of the pattern's frames (in the folder of its first frame) that dead
/// processes of this machine left; says how many. Whatever cannot be read or removed is left.
pub fn sweep(pattern: &FramePattern) -> usize {
    let Some(me) = PartOwner::this() else {
        return 0;
    };
    let first = pattern.path(0);
    if first == Path::new("-") {
        return 0;
    }
    let dir = first.parent().filter(|d| !d.as_os_str().is_empty());
    let Ok(entries) = fs::read_dir(dir.unwrap_or(Path::new("."))) else {
        return 0;
    };
    let names_a_frame = |name: &str| {
        let path = dir.map_or_else(|| PathBuf::from(name), |d| d.join(name));
        match pattern.is_sequence() {
            true => pattern.frame_of(&path).is_some(),
            false => path == first,
        }
    };
    let mut removed = 0;
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some((name, owner)) = file_name.to_str().and_then(parse) else {
            continue;
        };
        let stale = owner.machine == me.machine && names_a_frame(name) && !owner.alive();
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if stale && is_file && fs::remove_file(entry.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_says_who_wrote_it() {
        let me = PartOwner::this().expect("linux has /proc");
        let name = me.part_name("f_0001.png", 7);
        assert!(name.starts_with(".f_0001.png.") && name.ends_with(".7.part"), "{name}");
        assert_eq!(parse(&name), Some(("f_0001.png", me.clone())));
        assert!(me.alive());
        for other in [
            ".f.png.part",
            ".f.png.1.part",
            ".f.png.zz-1-2.0.part",
            "f.png.abcdef01-1-2.0.part",
        ] {
            assert_eq!(parse(other), None, "{other}");
        }
    }

    #[test]
    fn the_parts_of_dead_writers_of_the_pattern_are_swept_and_no_other() {
        let dir = tempfile::tempdir().unwrap();
        let me = PartOwner::this().unwrap();
        let mut child = std::process::Command::new("sleep").arg("0.1").spawn().unwrap();
        let dead = PartOwner::of(child.id()).unwrap();
        child.wait().unwrap();
        let reused = PartOwner {
            start: me.start + 1,
            ..me.clone()
        };
        let elsewhere = PartOwner {
            machine: "00000000".into(),
            ..dead.clone()
        };
        let gone = [dead.part_name("f_0001.png", 0), reused.part_name("f_0002.png", 3)];
        let kept = [
            me.part_name("f_0003.png", 1),
            elsewhere.part_name("f_0004.png", 0),
            dead.part_name("g_0001.png", 0),
            dead.part_name("f_1.png", 0),
        ];
        for name in gone.iter().chain(&kept) {
            fs::write(dir.path().join(name), b"").unwrap();
        }
        let pattern = FramePattern::parse(&format!("{}/f_####.png", dir.path().display())).unwrap();
        assert_eq!(sweep(&pattern), 2);
        let mut left: Vec<String> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        let mut expected = kept.to_vec();
        expected.sort();
        assert_eq!(left, expected);
    }
}
