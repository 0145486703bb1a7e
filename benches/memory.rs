//! Peak memory of a whole film: the reference film (`scenes/reference.dope`, 1080p, 240 frames) and the
//! same film ten times as long (2,400 frames, the last pose held), each rendered to PNG by the release
//! binary in a process of its own, which reports its peak resident set (`render --perf`). Frames are
//! streamed to disk, never held, so the peak must not grow with the film's length: the bench prints
//! both peaks and their ratio, and fails when the long film needs more than 10 % more.
//!
//! `cargo bench --bench memory`

use std::path::Path;
use std::process::Command;

/// Renders `scene` to PNG frames in `out` with two threads; its peak memory in MiB, as it reports it.
fn peak_mib(scene: &Path, out: &Path) -> f64 {
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .arg("render")
        .arg(scene)
        .arg("-o")
        .arg(out.join("f_####.png"))
        .args(["-j", "2", "-q", "--perf"])
        .output()
        .expect("the inbetween binary runs");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "the render failed: {stderr}");
    stderr
        .lines()
        .find_map(|l| l.strip_prefix("peak memory "))
        .and_then(|v| v.trim_end_matches(" MiB").parse().ok())
        .unwrap_or_else(|| panic!("no peak memory in: {stderr}"))
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("scenes/reference.dope")).expect("the reference film");
    assert!(text.contains("frames 240"), "the reference film has 240 frames");
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut peaks = Vec::new();
    for (name, frames) in [("short", 240), ("long", 2400)] {
        let scene = dir.path().join(format!("{name}.dope"));
        std::fs::write(&scene, text.replacen("frames 240", &format!("frames {frames}"), 1)).expect("scene written");
        let out = dir.path().join(name);
        let started = std::time::Instant::now();
        let mib = peak_mib(&scene, &out);
        let seconds = started.elapsed().as_secs_f64();
        println!(
            "reference film, {frames} frames to PNG (-j 2): peak {mib:.1} MiB, {seconds:.1} s, {:.0} frames/s",
            f64::from(frames) / seconds
        );
        peaks.push(mib);
        std::fs::remove_dir_all(&out).expect("frames removed");
    }
    let ratio = peaks[1] / peaks[0];
    println!(
        "peak memory, 2,400 frames over 240: {ratio:.3} (flat within 10 %: {})",
        ratio <= 1.10
    );
    assert!(ratio <= 1.10, "the peak grows with the film's length: {ratio:.3}");
}
