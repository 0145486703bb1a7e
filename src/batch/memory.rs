//! Memory: how much a worker holds for a frame (the estimate, [`Look::frame_bytes`]), how much this
//! process may use and has used (read from Linux's `/proc` and the cgroup, or `INBETWEEN_MEMORY`), and
//! the workers that fit the one in the other.

use super::job::Job;
use super::look::Look;
use crate::export;
use crate::model::Sheet;

/// The environment variable that tells the memory a render may use, in bytes with an optional K, M or
/// G (`512M`), instead of the cgroup's limit or the machine's available memory.
pub const MEMORY_ENV: &str = "INBETWEEN_MEMORY";

impl Look {
    /// About how many bytes one worker holds while it renders and encodes a frame of `sheet` to
    /// `format` with this look: the raster (4 bytes a pixel) and its encode buffer (2 more) for PNG and
    /// SVG; for EXR one raster at a time (4 bytes a pixel) and, per layer (the composite, and with
    /// `--layers` the two passes and each cel), its runs (8 bytes a run, at most one a pixel) and its
    /// RGBA channels in the file (2 or 4 bytes each, uncompressed at worst), for the layers chosen. The peak measured at 8192 x
    /// 8192 for PNG lies just under it (~265 MB, estimate 403 MB). A film's EXR frames hold far less,
    /// their runs spanning tens of pixels: the reference film with `--layers` peaks at 20 MiB (31 with
    /// `--float`) for one worker against an estimate of 198 MiB (293). Geometry is small beside it.
    pub fn frame_bytes(&self, sheet: &Sheet, format: export::Format) -> u64 {
        let pixels = u64::from(sheet.film.width) * u64::from(sheet.film.height);
        match format {
            export::Format::Exr => {
                let layers = self.layers.count() as u64;
                let channel = if self.float { 4 } else { 2 };
                pixels * (4 + layers * (8 + 4 * channel))
            }
            _ => pixels * 6,
        }
    }
}

/// Fewer workers when every worker's frame would not fit in the memory available (nine tenths of it,
/// for everything else), with the line that says so; an error naming the estimate when not even one
/// frame fits. `None`: the workers asked for fit (or the memory cannot be read).
pub fn fit_workers(job: &Job<'_>) -> Result<Option<(usize, String)>, String> {
    let Some(available) = memory_available() else {
        return Ok(None);
    };
    let budget = available / 10 * 9;
    let per_frame = job.look.frame_bytes(job.sheet, job.pattern.format).max(1);
    let asked = job
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from))
        .min(job.frames.len().max(1));
    let fit = usize::try_from(budget / per_frame).unwrap_or(usize::MAX);
    if fit == 0 {
        return Err(format!(
            "a frame needs about {} to render and encode, more than the {} available; render fewer layers, a smaller size or half floats",
            megabytes(per_frame),
            megabytes(available)
        ));
    }
    if fit >= asked {
        return Ok(None);
    }
    Ok(Some((
        fit,
        format!(
            "rendering with {fit} of {asked} threads so that the frames in flight fit in the {} available (about {} a frame)",
            megabytes(available),
            megabytes(per_frame)
        ),
    )))
}

/// The memory this process may use: the cgroup's limit or the machine's available memory, whichever
/// is less (Linux), or [`MEMORY_ENV`] when set; `None` when neither can be read.
pub fn memory_available() -> Option<u64> {
    if let Ok(text) = std::env::var(MEMORY_ENV) {
        return parse_bytes(&text);
    }
    let cgroup = std::fs::read_to_string("/sys/fs/cgroup/memory.max")
        .ok()
        .and_then(|t| t.trim().parse::<u64>().ok());
    let meminfo = proc_bytes("/proc/meminfo", "MemAvailable:");
    match (cgroup, meminfo) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// The process's peak resident set (Linux's `VmHWM`), in bytes; `None` where it cannot be read.
pub fn peak_memory() -> Option<u64> {
    proc_bytes("/proc/self/status", "VmHWM:")
}

/// The `KEY   N kB` line of a /proc file, in bytes; `None` where it cannot be read.
fn proc_bytes(path: &str, key: &str) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    let kib = text.lines().find_map(|l| l.strip_prefix(key))?;
    kib.trim()
        .trim_end_matches("kB")
        .trim()
        .parse::<u64>()
        .ok()
        .map(|k| k * 1024)
}

/// Bytes as [`MEMORY_ENV`] writes them: digits and an optional unit (`K`, `M`, `G`, with or without
/// `B` or `iB`, any case; powers of 1024).
fn parse_bytes(text: &str) -> Option<u64> {
    let text = text.trim();
    let (digits, unit) = match text.char_indices().find(|(_, c)| !c.is_ascii_digit()) {
        Some((i, _)) => text.split_at(i),
        None => (text, ""),
    };
    let n: u64 = digits.parse().ok()?;
    let scale = match unit.trim().to_ascii_uppercase().as_str() {
        "" | "B" => 1,
        "K" | "KB" | "KIB" => 1 << 10,
        "M" | "MB" | "MIB" => 1 << 20,
        "G" | "GB" | "GIB" => 1 << 30,
        _ => return None,
    };
    n.checked_mul(scale)
}

/// Bytes in words, in decimal units: `1.2 GB`, `403 MB`, `12 KB`.
fn megabytes(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.0} MB", b / 1e6)
    } else {
        format!("{:.0} KB", b / 1e3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_is_read_in_bytes_with_an_optional_unit() {
        assert_eq!(parse_bytes("4096"), Some(4096));
        assert_eq!(parse_bytes(" 512M "), Some(512 << 20));
        assert_eq!(parse_bytes("2 GiB"), Some(2 << 30));
        assert_eq!(parse_bytes("1kb"), Some(1024));
        assert_eq!(parse_bytes("12T"), None);
        assert_eq!(parse_bytes("M"), None);
        assert_eq!(megabytes(403_000_000), "403 MB");
        assert_eq!(megabytes(1_200_000_000), "1.2 GB");
        assert_eq!(megabytes(12_000), "12 KB");
    }
}
