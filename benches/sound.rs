//! What sound costs: a ten-minute 48 kHz stereo line (16-bit WAV, 115 MB) decoded and mixed into the
//! reference film (`scenes/reference.dope`, 1080p, made ten minutes long: 14,400 frames), against
//! rendering that film's frames to PNG — both on one thread. The sound's cost is the scene's check with
//! the `sound` minus the same check without it (the best of three each); the frames' cost is 48 frames
//! spread over the film rendered to PNG files on one thread, scaled to the film's 14,400. Prints both,
//! their ratio (which must stay under 2 %), the mix's memory and the time to write it with `render --sound`.
//!
//! `cargo bench --bench sound`

use inbetween::export::{FramePattern, PngCompression};
use inbetween::{FileLoader, batch, export};
use std::path::Path;
use std::time::{Duration, Instant};

const SECONDS: u32 = 600;
const RATE: u32 = 48_000;
const FRAMES: u32 = SECONDS * 24;
const SAMPLED_FRAMES: u32 = 48;

/// A 16-bit stereo WAV of seeded noise, written a block at a time.
fn write_wav(path: &Path) {
    use std::io::Write;
    let samples = u64::from(SECONDS) * u64::from(RATE);
    let data = (samples * 4) as u32;
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).expect("the WAV file"));
    let mut header = Vec::new();
    header.extend_from_slice(b"RIFF");
    header.extend_from_slice(&(36 + data).to_le_bytes());
    header.extend_from_slice(b"WAVEfmt ");
    for v in [
        16u32.to_le_bytes().to_vec(),
        1u16.to_le_bytes().to_vec(),
        2u16.to_le_bytes().to_vec(),
    ] {
        header.extend_from_slice(&v);
    }
    header.extend_from_slice(&RATE.to_le_bytes());
    header.extend_from_slice(&(RATE * 4).to_le_bytes());
    header.extend_from_slice(&4u16.to_le_bytes());
    header.extend_from_slice(&16u16.to_le_bytes());
    header.extend_from_slice(b"data");
    header.extend_from_slice(&data.to_le_bytes());
    out.write_all(&header).expect("written");
    let mut seed = 1u32;
    let mut block = Vec::with_capacity(1 << 16);
    for _ in 0..samples * 2 {
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        block.extend_from_slice(&(((seed >> 16) as i16) / 4).to_le_bytes());
        if block.len() >= 1 << 16 {
            out.write_all(&block).expect("written");
            block.clear();
        }
    }
    out.write_all(&block).expect("written");
}

/// The best of three checks of `scene`, and its sheet.
fn check(scene: &Path) -> (Duration, inbetween::model::Sheet) {
    let mut best = Duration::MAX;
    let mut sheet = None;
    for _ in 0..3 {
        let start = Instant::now();
        let checked = inbetween::check_file(&FileLoader, scene).expect("the scene is read");
        best = best.min(start.elapsed());
        assert!(
            checked.sheet.is_some(),
            "{}",
            checked.sources.render(&checked.diagnostics, false)
        );
        sheet = checked.sheet;
    }
    (best, sheet.expect("a sheet"))
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("scenes/reference.dope")).expect("the reference film");
    let long = text.replacen("frames 240", &format!("frames {FRAMES}"), 1);
    assert_ne!(long, text, "the reference film has `frames 240`");
    let dir = tempfile::tempdir().expect("a temporary folder");
    write_wav(&dir.path().join("line.wav"));
    let silent = dir.path().join("silent.dope");
    let sounding = dir.path().join("sounding.dope");
    std::fs::write(&silent, &long).expect("written");
    std::fs::write(&sounding, format!("{long}\nsound line from \"line.wav\" at 0\n")).expect("written");

    let (without, sheet) = check(&silent);
    let (with, sounding_sheet) = check(&sounding);
    let sound = with.saturating_sub(without);
    let track = sounding_sheet.sound.as_ref().expect("a mix");

    let step = FRAMES / SAMPLED_FRAMES;
    let frames: Vec<u32> = (0..SAMPLED_FRAMES).map(|i| i * step).collect();
    let out = dir.path().join("frames");
    let pattern = FramePattern::parse(&format!("{}/ref_#####.png", out.display())).expect("pattern");
    let job = batch::Job {
        sheet: &sheet,
        frames: batch::FrameSet::List(frames),
        pattern: &pattern,
        compression: PngCompression::Fast,
        threads: Some(1),
        look: Default::default(),
        farm: Default::default(),
    };
    let start = Instant::now();
    batch::render(&job, &|_| {}).expect("render");
    let sampled = start.elapsed();
    let film = sampled.as_secs_f64() * f64::from(FRAMES) / f64::from(SAMPLED_FRAMES);

    let start = Instant::now();
    export::write_sound(&dir.path().join("mix.wav"), &sounding_sheet).expect("the mix is written");
    let write = start.elapsed();

    let ratio = sound.as_secs_f64() / film * 100.0;
    println!(
        "check without the sound:         {:>9.1} ms",
        without.as_secs_f64() * 1e3
    );
    println!("check with the 10-minute sound:  {:>9.1} ms", with.as_secs_f64() * 1e3);
    println!("decoding and mixing:             {:>9.1} ms", sound.as_secs_f64() * 1e3);
    println!(
        "rendering the film's {FRAMES} frames (1 thread, from {SAMPLED_FRAMES}): {:>9.1} s ({:.1} ms a frame)",
        film,
        sampled.as_secs_f64() * 1e3 / f64::from(SAMPLED_FRAMES)
    );
    println!("sound / frames:                  {ratio:>9.3} %");
    println!(
        "the mix holds {:.1} MB ({} stereo f32 samples); writing it as WAV: {:.1} ms",
        track.bytes() as f64 / 1e6,
        track.samples.len() / 2,
        write.as_secs_f64() * 1e3
    );
    assert!(
        ratio < 2.0,
        "decoding and mixing cost {ratio:.2} % of rendering the frames"
    );
}
