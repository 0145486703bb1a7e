//! The one way files are written: into a temporary file in the destination's own folder, created
//! exclusively under a name unique to this process, optionally synced to disk, then renamed into place.
//!
//! So a file is whole or absent whoever else writes the same name (two renders, shards of one film on a
//! shared file system), and a failed write or rename leaves no temporary file behind. An output path that
//! is a symbolic link is written through (the link stays, its target is replaced). A path that names one
//! of this process's open descriptors (`/dev/stdout`, `/dev/fd/N`, `/proc/self/fd/N`), a character device
//! (`/dev/null`) or a pipe (a FIFO) is written directly, as the user asked: there is no file to keep whole,
//! and renaming over the path a descriptor was opened from would hide the frame from its reader. Any other
//! path that is not a regular file (a folder, a socket, a block device) is refused. `-` is standard output.

use super::part::{self, PartOwner};
use super::{ExportError, FramePattern, PngCompression, encode_png};
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use tiny_skia::Pixmap;

/// Temporary files made by this process so far, for unique names.
static STAGED: AtomicU64 = AtomicU64::new(0);

/// What a path stands for.
#[derive(Debug, PartialEq, Eq)]
enum Destination {
    /// A regular file, or a name not taken yet: written beside it and renamed onto it.
    File(PathBuf),
    /// One of this process's open descriptors, by number (`/dev/stdout` is 1), and a path that opens it.
    Descriptor(u32, PathBuf),
    /// A character device or a pipe: written directly.
    Direct(PathBuf),
}

/// The descriptor of this process a path names: `/dev/stdout`, `/dev/stderr`, `/dev/fd/N`,
/// `/proc/self/fd/N` or `/proc/PID/fd/N` with this process's id.
fn descriptor(path: &Path) -> Option<u32> {
    let text = path.to_str()?;
    match text {
        "/dev/stdin" => return Some(0),
        "/dev/stdout" => return Some(1),
        "/dev/stderr" => return Some(2),
        _ => {}
    }
    let own = format!("/proc/{}/fd/", std::process::id());
    ["/dev/fd/", "/proc/self/fd/", "/proc/thread-self/fd/", own.as_str()]
        .iter()
        .find_map(|prefix| text.strip_prefix(prefix))?
        .parse()
        .ok()
}

/// The name a path stands for: the file it is, or the file a symbolic link (chain) points to; a
/// descriptor, device or pipe written directly; else why it cannot be written.
fn destination(path: &Path) -> Result<Destination, ExportError> {
    let mut current = path.to_path_buf();
    // As the kernel does, give up on a chain of more than 40 links (a loop).
    for _ in 0..40 {
        if let Some(fd) = descriptor(&current) {
            // Opened by the process's own table on Linux, whatever the descriptor is (a pipe, a file).
            let opens = PathBuf::from(format!("/proc/{}/fd/{fd}", std::process::id()));
            let opens = if opens.exists() { opens } else { current };
            return Ok(Destination::Descriptor(fd, opens));
        }
        match fs::symlink_metadata(&current) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Destination::File(current)),
            Err(e) => return Err(ExportError::at(path, e)),
            Ok(m) if m.file_type().is_symlink() => {
                let target = fs::read_link(&current).map_err(|e| ExportError::at(path, e))?;
                current = match current.parent() {
                    Some(dir) if target.is_relative() => dir.join(target),
                    _ => target,
                };
            }
            Ok(m) if m.is_file() => return Ok(Destination::File(current)),
            Ok(m) => return special(path, current, m.file_type()),
        }
    }
    Err(ExportError::new(path, "it is a loop of symbolic links"))
}

/// A path that is neither a regular file nor a link: a character device or a pipe is written directly,
/// anything else refused.
fn special(path: &Path, current: PathBuf, kind: fs::FileType) -> Result<Destination, ExportError> {
    use std::os::unix::fs::FileTypeExt;
    if kind.is_char_device() || kind.is_fifo() {
        return Ok(Destination::Direct(current));
    }
    let message = if kind.is_dir() {
        "it is a folder; name a file in it, or write `-` for standard output".to_string()
    } else {
        let what = if kind.is_socket() {
            "a socket"
        } else if kind.is_block_device() {
            "a block device"
        } else {
            "neither a file, a device nor a pipe"
        };
        format!(
            "it is {what}; inbetween writes regular files, character devices such as `/dev/null` and pipes, \
             and replaces nothing else (write `-` for standard output)"
        )
    };
    Err(ExportError::new(path, message))
}

/// A temporary file reserved for a destination: renamed onto it by [`Staged::commit`], removed if
/// dropped first.
#[derive(Debug)]
pub struct Staged {
    /// What the caller asked to write (for messages).
    asked: PathBuf,
    target: PathBuf,
    part: PathBuf,
    fsync: bool,
    done: bool,
    /// A descriptor, device or pipe written in place: `part` is the path itself, nothing is renamed.
    direct: bool,
}

impl Staged {
    /// Reserves `.NAME.MACHINE-PID-START.N.part` (see [`part`]; `.NAME.PID.N.part` where `/proc` cannot
    /// say who this process is) beside the destination of `path` (created empty and exclusively),
    /// and opens it for writing. A descriptor, device or pipe is opened itself, and written in place.
    pub fn create(path: &Path, fsync: bool) -> Result<(Staged, File), ExportError> {
        Staged::create_at(path, destination(path)?, fsync)
    }

    /// [`Staged::create`] for the destination `path` was found to stand for.
    fn create_at(path: &Path, destination: Destination, fsync: bool) -> Result<(Staged, File), ExportError> {
        let target = match destination {
            Destination::File(target) => target,
            Destination::Descriptor(_, opens) | Destination::Direct(opens) => return Staged::direct(path, opens),
        };
        let name = target
            .file_name()
            .ok_or_else(|| ExportError::new(path, "it names no file"))?
            .to_string_lossy()
            .into_owned();
        let dir = target.parent().filter(|d| !d.as_os_str().is_empty());
        loop {
            let n = STAGED.fetch_add(1, Ordering::Relaxed);
            let part_name = match PartOwner::this() {
                Some(me) => me.part_name(&name, n),
                None => format!(".{name}.{}.{n}.part", std::process::id()),
            };
            let part = dir.map_or_else(|| PathBuf::from(&part_name), |d| d.join(&part_name));
            match OpenOptions::new().write(true).create_new(true).open(&part) {
                Ok(file) => {
                    let staged = Staged {
                        asked: path.to_path_buf(),
                        target,
                        part,
                        fsync,
                        done: false,
                        direct: false,
                    };
                    return Ok((staged, file));
                }
                // Left by a process of the same id long gone: take the next number.
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(in_the_way(path, e)),
            }
        }
    }

    /// Opens a descriptor, device or pipe for writing in place (appending, should it be a file a
    /// descriptor was opened on, so what was written through the descriptor stays).
    fn direct(path: &Path, opens: PathBuf) -> Result<(Staged, File), ExportError> {
        let file = OpenOptions::new()
            .append(true)
            .open(&opens)
            .map_err(|e| ExportError::at(path, e))?;
        let staged = Staged {
            asked: path.to_path_buf(),
            target: opens.clone(),
            part: opens,
            fsync: false,
            done: false,
            direct: true,
        };
        Ok((staged, file))
    }

    /// The temporary file's path (for a writer that opens it itself, such as ffmpeg).
    pub fn part(&self) -> &Path {
        &self.part
    }

    /// Syncs the temporary file (when asked) and renames it onto the destination.
    pub fn commit(mut self) -> Result<(), ExportError> {
        if self.direct {
            self.done = true;
            return Ok(());
        }
        if self.fsync {
            File::open(&self.part)
                .and_then(|f| f.sync_all())
                .map_err(|e| ExportError::at(&self.asked, e))?;
        }
        fs::rename(&self.part, &self.target).map_err(|e| ExportError::at(&self.asked, e))?;
        self.done = true;
        if self.fsync {
            // The rename itself is durable once the folder is synced.
            if let Some(dir) = self.target.parent().filter(|d| !d.as_os_str().is_empty()) {
                let _ = File::open(dir).and_then(|d| d.sync_all());
            }
        }
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.done && !self.direct {
            let _ = fs::remove_file(&self.part);
        }
    }
}

/// A file being written: to standard output for `-`, else a [`Staged`] temporary file.
pub struct PartFile {
    out: Out,
}

enum Out {
    /// Standard output, and the path that named it (for messages).
    Stdout(io::Stdout, PathBuf),
    File(Staged, io::BufWriter<File>),
}

impl PartFile {
    /// Starts writing `path` (without syncing).
    pub fn create(path: &Path) -> Result<PartFile, ExportError> {
        PartFile::create_with(path, false)
    }

    /// Starts writing `path`, synced to disk before it is renamed into place when `fsync`.
    /// `-` and a name of descriptor 1 (`/dev/stdout`) write standard output itself.
    pub fn create_with(path: &Path, fsync: bool) -> Result<PartFile, ExportError> {
        let stdout = || PartFile {
            out: Out::Stdout(io::stdout(), path.to_path_buf()),
        };
        if path == Path::new("-") {
            return Ok(stdout());
        }
        let destination = destination(path)?;
        if matches!(destination, Destination::Descriptor(1, _)) {
            return Ok(stdout());
        }
        let (staged, file) = Staged::create_at(path, destination, fsync)?;
        Ok(PartFile {
            out: Out::File(staged, io::BufWriter::new(file)),
        })
    }

    /// Flushes the file and renames it into place.
    pub fn commit(self) -> Result<(), ExportError> {
        match self.out {
            Out::Stdout(mut s, asked) => s.flush().map_err(|e| ExportError::at(&asked, e)),
            Out::File(staged, writer) => {
                let asked = staged.asked.clone();
                drop(
                    writer
                        .into_inner()
                        .map_err(|e| ExportError::at(&asked, e.into_error()))?,
                );
                staged.commit()
            }
        }
    }
}

impl Write for PartFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.out {
            Out::Stdout(s, _) => s.write(buf),
            Out::File(_, w) => w.write(buf),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match &mut self.out {
            Out::Stdout(s, _) => s.flush(),
            Out::File(_, w) => w.flush(),
        }
    }
}

/// Says what stands in the way of a folder or file.
fn in_the_way(path: &Path, e: io::Error) -> ExportError {
    let mut err = ExportError::at(path, e);
    if let Some(blocker) = path.ancestors().skip(1).find(|a| a.is_file()) {
        err.message = format!("the file `{}` is in the way of its folder", blocker.display());
    }
    err
}

/// Creates the folder a file goes into.
pub fn create_folder(path: &Path) -> Result<(), ExportError> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() && path != Path::new("-") => {
            fs::create_dir_all(dir).map_err(|e| in_the_way(path, e))
        }
        _ => Ok(()),
    }
}

/// Creates the folder a pattern writes into, and removes the temporary files of its frames that killed
/// processes left there (see [`part`]: never a live process's).
pub fn prepare(pattern: &FramePattern) -> Result<(), ExportError> {
    create_folder(&pattern.path(0))?;
    part::sweep(pattern);
    Ok(())
}

/// Writes a file whole or not at all (synced first when `fsync`).
pub fn write_file(path: &Path, bytes: &[u8], fsync: bool) -> Result<(), ExportError> {
    let mut file = PartFile::create_with(path, fsync)?;
    file.write_all(bytes).map_err(|e| ExportError::at(path, e))?;
    file.commit()
}

/// Writes a file, creating its folder first.
pub fn write_file_creating(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    create_folder(path)?;
    write_file(path, bytes, false)
}

/// Writes one image as PNG with the smallest encoding (sheets are looked at and kept, not streamed).
pub fn write_image(path: &Path, pixmap: &Pixmap) -> Result<(), ExportError> {
    let mut bytes = Vec::new();
    encode_png(pixmap, PngCompression::Best, &mut bytes).map_err(|e| ExportError::new(path, e.to_string()))?;
    write_file_creating(path, &bytes)
}

/// Removes a file (a stale golden reference).
pub fn remove_file(path: &Path) -> Result<(), ExportError> {
    fs::remove_file(path).map_err(|e| ExportError::at(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_symlink_is_written_through_and_kept() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("real.svg");
        let link = dir.path().join("link.svg");
        fs::write(&target, b"old").unwrap();
        std::os::unix::fs::symlink("real.svg", &link).unwrap();
        write_file(&link, b"new", false).unwrap();
        assert!(
            fs::symlink_metadata(&link).unwrap().file_type().is_symlink(),
            "the link stays"
        );
        assert_eq!(fs::read(&target).unwrap(), b"new", "its target is replaced");
    }

    #[test]
    fn a_folder_or_socket_is_refused_and_nothing_is_left() {
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().join("sub");
        fs::create_dir(&folder).unwrap();
        let e = write_file(&folder, b"x", false).unwrap_err();
        assert!(
            e.to_string().contains("a folder") && e.to_string().contains("`-`"),
            "{e}"
        );
        let socket = dir.path().join("s.png");
        let _listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
        let e = write_file(&socket, b"x", false).unwrap_err();
        assert!(
            e.to_string().contains("a socket") && e.to_string().contains("`-`"),
            "{e}"
        );
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 2, "no temporary file left");
    }

    #[test]
    fn a_device_or_a_descriptor_is_written_directly() {
        write_file(Path::new("/dev/null"), b"x", true).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let link = dir.path().join("null.png");
        std::os::unix::fs::symlink("/dev/null", &link).unwrap();
        write_file(&link, b"x", false).unwrap();
        assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left");
        let pid = std::process::id();
        for (path, fd) in [
            ("/dev/stdout", Some(1)),
            ("/dev/fd/2", Some(2)),
            ("/proc/self/fd/7", Some(7)),
            (&format!("/proc/{pid}/fd/3"), Some(3)),
            (&format!("/proc/{}/fd/3", pid + 1), None),
            ("/dev/fd/x", None),
            ("out/f_0001.png", None),
        ] {
            assert_eq!(descriptor(Path::new(path)), fd, "{path}");
        }
    }

    #[test]
    fn temporary_names_are_unique_and_removed_when_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.png");
        let (a, _) = Staged::create(&path, false).unwrap();
        let (b, _) = Staged::create(&path, false).unwrap();
        assert_ne!(a.part(), b.part());
        drop((a, b));
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_file_in_the_way_of_a_folder_is_named() {
        let dir = tempfile::tempdir().unwrap();
        fs::write(dir.path().join("afile"), b"").unwrap();
        let e = create_folder(&dir.path().join("afile/f_0001.png")).unwrap_err();
        assert!(e.to_string().contains("is in the way of its folder"), "{e}");
    }
}
