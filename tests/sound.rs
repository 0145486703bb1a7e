//! Sound on the dope sheet, end to end through the binary: `render --sound` against a mix computed
//! here from the documented rules (sample for sample, within 1 LSB), lip sync from Papagayo/Moho and
//! Rhubarb files (the drawing and phoneme at every change), `eval --json`'s sounds, and MP4/MOV previews
//! whose sound ffmpeg decodes back in sync, and whose odd sides and transparent background come out in
//! the film's background (needs ffmpeg and ffprobe: skipped where they are missing, except under CI,
//! where `.ci/run` installs them and their absence fails).

use std::path::Path;
use std::process::{Command, Output};

fn inbetween(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

fn ok(o: &Output) {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A WAV file's samples as written: 1 (16-bit), 3 (24-bit) or float (`float`), interleaved.
enum Samples {
    I16(Vec<i16>),
    I24(Vec<i32>),
    F32(Vec<f32>),
}

fn wav(path: &Path, rate: u32, channels: u16, samples: &Samples) {
    let (format, bits, data): (u16, u16, Vec<u8>) = match samples {
        Samples::I16(s) => (1, 16, s.iter().flat_map(|x| x.to_le_bytes()).collect()),
        Samples::I24(s) => (1, 24, s.iter().flat_map(|x| x.to_le_bytes()[..3].to_vec()).collect()),
        Samples::F32(s) => (3, 32, s.iter().flat_map(|x| x.to_le_bytes()).collect()),
    };
    let block = channels * bits / 8;
    let mut b = Vec::new();
    b.extend_from_slice(b"RIFF");
    b.extend_from_slice(&(36 + data.len() as u32).to_le_bytes());
    b.extend_from_slice(b"WAVEfmt ");
    b.extend_from_slice(&16u32.to_le_bytes());
    b.extend_from_slice(&format.to_le_bytes());
    b.extend_from_slice(&channels.to_le_bytes());
    b.extend_from_slice(&rate.to_le_bytes());
    b.extend_from_slice(&(rate * u32::from(block)).to_le_bytes());
    b.extend_from_slice(&block.to_le_bytes());
    b.extend_from_slice(&bits.to_le_bytes());
    b.extend_from_slice(b"data");
    b.extend_from_slice(&(data.len() as u32).to_le_bytes());
    b.extend_from_slice(&data);
    std::fs::write(path, b).unwrap();
}

/// A 16-bit stereo WAV's samples (the header as `render --sound` writes it: 44 bytes).
fn read_wav16(path: &Path) -> (u32, Vec<i16>) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..4], b"RIFF");
    assert_eq!(u16::from_le_bytes([b[22], b[23]]), 2, "stereo");
    assert_eq!(u16::from_le_bytes([b[34], b[35]]), 16, "16-bit");
    let rate = u32::from_le_bytes([b[24], b[25], b[26], b[27]]);
    (
        rate,
        b[44..]
            .chunks_exact(2)
            .map(|c| i16::from_le_bytes([c[0], c[1]]))
            .collect(),
    )
}

/// Seeded noise in -1..1.
fn noise(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 33) as f64 / (1u64 << 31) as f64) * 2.0 - 1.0
}

/// One sound of the independent mix: the file's samples as f32 frames [left, right], its rate, where it
/// starts (film sample), gain and trim.
struct Placed {
    frames: Vec<[f32; 2]>,
    rate: u64,
    start: u64,
    gain: f32,
    trim: (f64, Option<f64>),
}

/// The documented mix: linear interpolation at `s0 + j × from / to`, gains in f32, sounds added in order,
/// `round(x × 32768)` clipped.
fn expected_mix(sounds: &[Placed], to: u64, length: u64) -> Vec<i16> {
    let mut mix = vec![0.0f32; length as usize * 2];
    for s in sounds {
        let s0 = (s.trim.0 * s.rate as f64).round() as u64;
        let end = s.trim.1.map_or(s.frames.len() as u64, |e| {
            ((e * s.rate as f64).round() as u64).min(s.frames.len() as u64)
        });
        let mut j = 0u64;
        loop {
            let i = s0 + j * s.rate / to;
            let rem = (j * s.rate) % to;
            if i >= end || s.start + j >= length {
                break;
            }
            let a = s.frames[i as usize];
            let v = if rem == 0 || i + 1 >= end {
                a
            } else {
                let b = s.frames[i as usize + 1];
                let t = rem as f64 / to as f64;
                [0, 1].map(|c| (f64::from(a[c]) + (f64::from(b[c]) - f64::from(a[c])) * t) as f32)
            };
            let at = (s.start + j) as usize * 2;
            mix[at] += v[0] * s.gain;
            mix[at + 1] += v[1] * s.gain;
            j += 1;
        }
    }
    mix.iter()
        .map(|&x| (f64::from(x) * 32768.0).round().clamp(-32768.0, 32767.0) as i16)
        .collect()
}

#[test]
fn render_sound_is_the_mix_computed_independently_sample_for_sample() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut seed = 7;
    // 16-bit stereo at the film's rate, 0.5 s.
    let a: Vec<i16> = (0..48_000).map(|_| (noise(&mut seed) * 20_000.0) as i16).collect();
    wav(&d.join("a.wav"), 48_000, 2, &Samples::I16(a.clone()));
    // 24-bit mono, 0.4 s.
    let b: Vec<i32> = (0..19_200).map(|_| (noise(&mut seed) * 4_000_000.0) as i32).collect();
    wav(&d.join("b.wav"), 48_000, 1, &Samples::I24(b.clone()));
    // Float stereo at 44.1 kHz (resampled), 0.3 s.
    let c: Vec<f32> = (0..26_460).map(|_| (noise(&mut seed) * 0.5) as f32).collect();
    wav(&d.join("c.wav"), 44_100, 2, &Samples::F32(c.clone()));
    // 16-bit mono at 22.05 kHz (upsampled), 0.5 s.
    let e: Vec<i16> = (0..11_025).map(|_| (noise(&mut seed) * 30_000.0) as i16).collect();
    wav(&d.join("e.wav"), 22_050, 1, &Samples::I16(e.clone()));
    let scene = r#"film "mix" {
  size 32 x 24
  rate 24
  frames 30
  audio 48000
}
sound a from "a.wav" at 0 gain 0.5
sound b from "b.wav" at 5 gain 1.5 trim 0.1..0.3
sound c from "c.wav" at 3 trim 0.05..
sound e from "e.wav" at 12 gain 0.8 trim 0.1..0.35
drawing dot {
  stroke (1, 1) (2, 2)
}
cel c {
  key 0 dot
}
"#;
    std::fs::write(d.join("mix.dope"), scene).unwrap();
    let render = |extra: &[&str]| {
        let mut args = vec!["render", "mix.dope", "-o", "out/f_####.png", "--frames", "0", "-q"];
        args.extend_from_slice(extra);
        inbetween(d, &args)
    };
    let o = render(&["--sound", "out/mix.wav"]);
    ok(&o);
    let (rate, got) = read_wav16(&d.join("out/mix.wav"));
    assert_eq!(rate, 48_000);
    // 30 frames at 24 fps: 1.25 s.
    assert_eq!(got.len(), 60_000 * 2);
    let stereo16 = |s: &[i16]| {
        s.chunks(2)
            .map(|c| [f32::from(c[0]) / 32768.0, f32::from(c[1]) / 32768.0])
            .collect()
    };
    let mono16 = |s: &[i16]| s.iter().map(|&x| [f32::from(x) / 32768.0; 2]).collect();
    let sounds = [
        Placed {
            frames: stereo16(&a),
            rate: 48_000,
            start: 0,
            gain: 0.5,
            trim: (0.0, None),
        },
        Placed {
            frames: b.iter().map(|&x| [x as f32 / 8_388_608.0; 2]).collect(),
            rate: 48_000,
            start: 10_000,
            gain: 1.5,
            trim: (0.1, Some(0.3)),
        },
        Placed {
            frames: c.chunks(2).map(|p| [p[0], p[1]]).collect(),
            rate: 44_100,
            start: 6_000,
            gain: 1.0,
            trim: (0.05, None),
        },
        Placed {
            frames: mono16(&e),
            rate: 22_050,
            start: 24_000,
            gain: 0.8,
            trim: (0.1, Some(0.35)),
        },
    ];
    let expected = expected_mix(&sounds, 48_000, 60_000);
    let worst = got
        .iter()
        .zip(&expected)
        .map(|(g, e)| (i32::from(*g) - i32::from(*e)).abs())
        .max()
        .unwrap();
    assert!(worst <= 1, "the mix differs by {worst} LSB");
    assert!(expected.iter().any(|&x| x != 0), "the mix is not silent");
    // The same file again, byte for byte, with one thread.
    let o = render(&["-j", "1", "--sound", "out/again.wav"]);
    ok(&o);
    assert_eq!(
        std::fs::read(d.join("out/mix.wav")).unwrap(),
        std::fs::read(d.join("out/again.wav")).unwrap()
    );
    // eval lists the sounds, where they lie in the mix.
    let o = inbetween(d, &["eval", "mix.dope", "--frame", "0"]);
    ok(&o);
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let listed = json["sounds"].as_array().unwrap();
    assert_eq!(listed.len(), 4);
    assert_eq!(listed[1]["name"], "b");
    assert_eq!(listed[1]["samples"], serde_json::json!([10_000, 19_600]));
}

#[test]
fn a_film_without_sound_writes_silence_and_a_bad_extension_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("quiet.dope"),
        "film \"q\" {\n  size 8 x 8\n  rate 25\n  frames 5\n  audio 8000\n}\ndrawing a {\n  stroke (0, 0) (1, 1)\n}\ncel c {\n  key 0 a\n}\n",
    )
    .unwrap();
    ok(&inbetween(
        d,
        &["render", "quiet.dope", "-o", "f_#.png", "--sound", "quiet.wav", "-q"],
    ));
    let (rate, samples) = read_wav16(&d.join("quiet.wav"));
    assert_eq!((rate, samples.len()), (8000, 1600 * 2));
    assert!(samples.iter().all(|&s| s == 0));
    let o = inbetween(d, &["render", "quiet.dope", "-o", "g_#.png", "--sound", "quiet.mp3"]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!d.join("g_0.png").exists(), "a refused command writes nothing");
}

const MOUTHS: &str = r#"drawing mouth_rest {
  fill (10, 20) (30, 20) (30, 22) (10, 22) color #622
}
drawing mouth_ai {
  fill (10, 14) (30, 14) (30, 28) (10, 28) color #622
}
drawing mouth_e {
  fill (8, 18) (32, 18) (32, 24) (8, 24) color #622
}
drawing mouth_o {
  fill (14, 14) (26, 14) (26, 28) (14, 28) color #622
}
drawing mouth_mbp {
  fill (10, 21) (30, 21) (30, 21.5) (10, 21.5) color #622
}
"#;

/// The phoneme and drawing-defining area of cel `mouth` at each frame, from `eval --json`.
fn phonemes(dir: &Path, scene: &str, frames: &[u32]) -> Vec<(String, f64)> {
    frames
        .iter()
        .map(|f| {
            let o = inbetween(dir, &["eval", scene, "--frame", &f.to_string()]);
            ok(&o);
            let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
            let cel = &json["cels"][0];
            let pts = cel["fills"][0]["points"].as_array().unwrap();
            let height = pts[2][1].as_f64().unwrap() - pts[0][1].as_f64().unwrap();
            (cel["phoneme"].as_str().unwrap_or("-").to_string(), height)
        })
        .collect()
}

#[test]
fn a_moho_switch_file_keys_the_mapped_drawing_at_every_change() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("line.dat"),
        "MohoSwitch1\n1 rest\n4 AI\n7 MBP\n9 E\n12 O\n15 rest\n",
    )
    .unwrap();
    let scene = format!(
        "film \"l\" {{\n  size 40 x 40\n  frames 20\n}}\n{MOUTHS}cel mouth {{\n  lipsync \"line.dat\" at 2 {{ AI mouth_ai  E mouth_e  O mouth_o  MBP mouth_mbp  rest mouth_rest }}\n}}\n"
    );
    std::fs::write(d.join("l.dope"), scene).unwrap();
    // Moho's frame n is the cel's frame 2 + n - 1; between changes the drawing holds.
    let got = phonemes(d, "l.dope", &[2, 4, 5, 7, 8, 9, 10, 12, 13, 16, 19]);
    let want = [
        ("rest", 2.0),
        ("rest", 2.0),
        ("AI", 14.0),
        ("AI", 14.0),
        ("MBP", 0.5),
        ("MBP", 0.5),
        ("E", 6.0),
        ("E", 6.0),
        ("O", 14.0),
        ("rest", 2.0),
        ("rest", 2.0),
    ];
    for ((g, h), (p, wh)) in got.iter().zip(want) {
        assert_eq!((g.as_str(), *h), (p, wh), "{got:?}");
    }
}

#[test]
fn rhubarb_tsv_and_json_round_seconds_to_frames() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 0.27 s at 24 fps is frame 6.48 → 6; 0.5625 s is 13.5 → 14 (half away from zero).
    std::fs::write(d.join("line.tsv"), "0.00\tX\n0.27\tD\n0.5625\tB\n0.90\tX\n").unwrap();
    std::fs::write(
        d.join("line.json"),
        r#"{"metadata": {"soundFile": "line.wav", "duration": 1.2},
 "mouthCues": [
  { "start": 0.00, "end": 0.27, "value": "X" },
  { "start": 0.27, "end": 0.5625, "value": "D" },
  { "start": 0.5625, "end": 0.90, "value": "B" },
  { "start": 0.90, "end": 1.20, "value": "X" }
 ]}"#,
    )
    .unwrap();
    for file in ["line.tsv", "line.json"] {
        let scene = format!(
            "film \"r\" {{\n  size 40 x 40\n  rate 24\n  frames 30\n}}\n{MOUTHS}cel mouth {{\n  lipsync \"{file}\" at 0 {{ X mouth_rest  D mouth_ai  B mouth_e }}\n}}\n"
        );
        std::fs::write(d.join("r.dope"), scene).unwrap();
        let got = phonemes(d, "r.dope", &[0, 5, 6, 13, 14, 21, 22, 29]);
        let names: Vec<&str> = got.iter().map(|(p, _)| p.as_str()).collect();
        assert_eq!(names, ["X", "X", "D", "D", "B", "B", "X", "X"], "{file}");
        assert_eq!(got[2].1, 14.0, "{file}: D shows mouth_ai");
        assert_eq!(got[4].1, 6.0, "{file}: B shows mouth_e");
    }
}

/// ffmpeg's programs, or `None` to skip (never under CI, where they must be there).
fn ffmpeg() -> Option<()> {
    let found = ["ffmpeg", "ffprobe"].iter().all(|p| {
        Command::new(p)
            .arg("-version")
            .output()
            .is_ok_and(|o| o.status.success())
    });
    if !found {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must have ffmpeg and ffprobe (.ci/run installs them)"
        );
        eprintln!("ffmpeg or ffprobe is missing: skipping the video test");
        return None;
    }
    Some(())
}

/// ffprobe's start time of a stream (`v:0`, `a:0`), in seconds.
fn start_time(path: &Path, stream: &str) -> f64 {
    let o = Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-select_streams",
            stream,
            "-show_entries",
            "stream=start_time",
            "-of",
            "csv=p=0",
        ])
        .arg(path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    text.trim()
        .parse()
        .unwrap_or_else(|_| panic!("ffprobe's start time of {stream}: {text:?}"))
}

#[test]
fn a_video_preview_carries_the_sound_in_sync() {
    if ffmpeg().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A click (a few full-scale samples) at the first sample of frames 3, 10, 24 and 41, at 24 fps.
    let clicks = [3u64, 10, 24, 41];
    let mut s = vec![0i16; 48_000 * 2];
    for f in clicks {
        let at = (f * 2000) as usize;
        for k in 0..4 {
            s[at + k] = 30_000;
        }
    }
    wav(&d.join("clicks.wav"), 48_000, 1, &Samples::I16(s));
    let scene = "film \"c\" {\n  size 64 x 48\n  rate 24\n  frames 48\n}\nsound clicks from \"clicks.wav\" at 0\ndrawing a {\n  stroke (4, 4) (60, 44) width 3\n}\ncel c {\n  key 0 a\n}\n";
    std::fs::write(d.join("c.dope"), scene).unwrap();
    for ext in ["mp4", "mov"] {
        let out = d.join(format!("c.{ext}"));
        ok(&inbetween(d, &["preview", "c.dope", "-o", out.to_str().unwrap(), "-q"]));
        let (v, a) = (start_time(&out, "v:0"), start_time(&out, "a:0"));
        assert!((v - a).abs() < 0.001, "{ext}: video starts at {v} s, audio at {a} s");
        let pcm = Command::new("ffmpeg")
            .args(["-v", "error", "-i"])
            .arg(&out)
            .args(["-map", "0:a:0", "-f", "s16le", "-ac", "1", "-ar", "48000", "-"])
            .output()
            .unwrap();
        assert!(pcm.status.success(), "{}", String::from_utf8_lossy(&pcm.stderr));
        let samples: Vec<i16> = pcm
            .stdout
            .chunks_exact(2)
            .map(|c| i16::from_le_bytes([c[0], c[1]]))
            .collect();
        // Each click's loudest sample within 1 ms (48 samples) of its frame's time.
        for f in clicks {
            let at = (f * 2000) as usize;
            let window = at.saturating_sub(240)..(at + 240).min(samples.len());
            let peak = window.clone().max_by_key(|&i| i32::from(samples[i]).abs()).unwrap();
            assert!(i32::from(samples[peak]).abs() > 8000, "{ext}: no click near frame {f}");
            let off = (peak as f64 - at as f64) / 48.0;
            assert!(off.abs() <= 1.0, "{ext}: the click of frame {f} is {off:.3} ms off");
        }
    }
}

#[test]
fn an_odd_sized_transparent_film_is_padded_and_flattened_white_with_a_warning() {
    if ffmpeg().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = "film \"o\" {\n  size 33 x 17\n  frames 2\n  background none\n}\ndrawing a {\n  fill (0, 0) (8, 0) (8, 8) (0, 8) color #000\n}\ncel c {\n  key 0 a\n}\n";
    std::fs::write(d.join("o.dope"), scene).unwrap();
    let o = inbetween(d, &["preview", "o.dope", "-o", "o.mp4"]);
    ok(&o);
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(
        said.contains("padded to 34x18") && said.contains("shown white"),
        "{said}"
    );
    let rgb = Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(d.join("o.mp4"))
        .args(["-frames:v", "1", "-f", "rawvideo", "-pix_fmt", "rgb24", "-"])
        .output()
        .unwrap();
    assert!(rgb.status.success());
    assert_eq!(rgb.stdout.len(), 34 * 18 * 3, "padded to even sides");
    let pixel = |x: usize, y: usize| &rgb.stdout[(y * 34 + x) * 3..(y * 34 + x) * 3 + 3];
    // The transparent background and the padding column and row are white; the fill stays black.
    for (x, y) in [(20, 10), (33, 5), (20, 17), (33, 17)] {
        assert!(pixel(x, y).iter().all(|&c| c > 235), "({x}, {y}) is {:?}", pixel(x, y));
    }
    assert!(pixel(3, 3).iter().all(|&c| c < 30), "the fill is {:?}", pixel(3, 3));
}

#[test]
fn the_exposure_sheet_shows_the_waveform_and_the_phonemes() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = dir.path().join("x.png");
    let scene = root.join("scenes/lipsync.dope");
    let o = inbetween(
        dir.path(),
        &[
            "sheet",
            scene.to_str().unwrap(),
            "--xsheet",
            "--frames",
            "0..40",
            "-o",
            "x.png",
        ],
    );
    ok(&o);
    let image = image::open(&out).unwrap().to_rgba8();
    // A header row and a row of 14 px per frame; frame, dialogue, one phoneme column and two cels.
    assert_eq!(image.dimensions(), (40 + 96 + 56 + 2 * 88, 18 + 40 * 14));
    let blue_in_row = |frame: u32| {
        let y0 = 18 + frame * 14;
        (y0 + 2..y0 + 12).any(|y| (40..136).any(|x| image.get_pixel(x, y).0 == [52, 92, 160, 255]))
    };
    let wide_in_row = |frame: u32| {
        let y = 18 + frame * 14 + 5;
        (40..136)
            .filter(|&x| image.get_pixel(x, y).0 == [52, 92, 160, 255])
            .count()
    };
    assert!(blue_in_row(8), "the line is spoken at frame 8");
    assert!(wide_in_row(8) > 4 * wide_in_row(18).max(1), "and silent at frame 18");
    // The phoneme column has ink (red) where the phoneme changes (frame 3: E) and none where it holds.
    let red_in_row = |frame: u32| {
        let y0 = 18 + frame * 14;
        (y0 + 1..y0 + 13).any(|y| {
            (136..192).any(|x| {
                let p = image.get_pixel(x, y).0;
                p[0] > 120 && p[1] < 110 && p[2] < 110
            })
        })
    };
    assert!(
        red_in_row(3) && !red_in_row(4),
        "the phoneme is written where it changes"
    );
}
