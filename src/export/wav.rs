//! The film's sound as a WAV file (`render --sound out.wav`, and the audio a video preview is given):
//! 16-bit PCM, stereo, at the film's audio rate. A sample `x` of the mix is written as
//! `round(x × 32768)` clipped to −32768..=32767, so a 16-bit file mixed at gain 1 comes back as it was.
//! Written a block at a time through the one write helper: nothing but the mix is held.

use super::{ExportError, PartFile};
use crate::model::Soundtrack;
use crate::model::sound::{CHANNELS, sample_of_frame};
use crate::model::{Film, Sheet};
use std::io::Write;
use std::path::Path;

/// The extension `--sound` takes.
pub const SOUND_EXTENSION: &str = "wav";

/// Bytes a stereo 16-bit sample takes.
const BLOCK: u64 = 2 * CHANNELS as u64;

/// The samples of frames `from..to` of the film: first and past the last.
pub fn frame_samples(film: &Film, from: u32, to: u32) -> (u64, u64) {
    let at = |f: u32| sample_of_frame(u64::from(f), film.audio, film.rate);
    (at(from), at(to))
}

/// One mix sample as 16 bits.
pub fn quantise(x: f32) -> i16 {
    (f64::from(x) * 32768.0).round().clamp(-32768.0, 32767.0) as i16
}

/// The WAV bytes of samples `from..to` of the sheet's mix (silence where it has none).
pub fn write_wav_to(out: &mut dyn Write, sheet: &Sheet, (from, to): (u64, u64)) -> std::io::Result<()> {
    let count = to.saturating_sub(from);
    let data = count * BLOCK;
    let data32 = u32::try_from(data)
        .ok()
        .filter(|d| *d <= u32::MAX - 36)
        .ok_or_else(|| std::io::Error::other("the sound is longer than a WAV file holds (4 GiB)"))?;
    let rate = sheet.film.audio;
    let mut header = Vec::with_capacity(44);
    header.extend_from_slice(b"RIFF");
    header.extend_from_slice(&(36 + data32).to_le_bytes());
    header.extend_from_slice(b"WAVEfmt ");
    header.extend_from_slice(&16u32.to_le_bytes());
    header.extend_from_slice(&1u16.to_le_bytes()); // PCM
    header.extend_from_slice(&(CHANNELS as u16).to_le_bytes());
    header.extend_from_slice(&rate.to_le_bytes());
    header.extend_from_slice(&(rate * BLOCK as u32).to_le_bytes());
    header.extend_from_slice(&(BLOCK as u16).to_le_bytes());
    header.extend_from_slice(&16u16.to_le_bytes());
    header.extend_from_slice(b"data");
    header.extend_from_slice(&data32.to_le_bytes());
    out.write_all(&header)?;
    let silent = Soundtrack {
        rate,
        start: 0,
        samples: Vec::new(),
        length: 0,
        sounds: Vec::new(),
    };
    let track = sheet.sound.as_deref().unwrap_or(&silent);
    let mut block = Vec::with_capacity(64 * 1024);
    for i in from..to {
        for s in track.sample(i) {
            block.extend_from_slice(&quantise(s).to_le_bytes());
        }
        if block.len() >= 60 * 1024 {
            out.write_all(&block)?;
            block.clear();
        }
    }
    out.write_all(&block)
}

/// Whether `path` names a sound file (`.wav`, or `-` for standard output).
pub fn names_sound(path: &Path) -> bool {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    path == Path::new("-") || ext.as_deref() == Some(SOUND_EXTENSION)
}

/// Writes the film's whole mix to `path` (`-`: standard output), whole or not at all.
pub fn write_sound(path: &Path, sheet: &Sheet) -> Result<(), ExportError> {
    if !names_sound(path) {
        return Err(ExportError::new(
            path,
            format!("the sound is written as a `.{SOUND_EXTENSION}` file"),
        ));
    }
    super::create_folder(path)?;
    let mut file = PartFile::create(path)?;
    let range = frame_samples(&sheet.film, 0, sheet.film.frames);
    write_wav_to(&mut file, sheet, range).map_err(|e| ExportError::at(path, e))?;
    file.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sixteen_bit_sample_comes_back_as_it_was() {
        for s in [i16::MIN, -12345, -1, 0, 1, 32767] {
            assert_eq!(quantise(f32::from(s) / 32768.0), s);
        }
        assert_eq!(quantise(2.0), 32767);
        assert_eq!(quantise(-2.0), -32768);
    }
}
