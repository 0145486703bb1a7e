//! The film's sound: the mix of its `sound`s ([`Soundtrack`]) and the phonemes of its lip-synced cels
//! ([`LipSync`]). Built by `resolve` (which decodes and mixes), read by `export` (WAV, a video's audio
//! stream), `paint` (the exposure sheet's dialogue column) and `eval`.
//!
//! Timing: frame `F` starts at sample [`sample_of_frame`] `= round(F × audio rate / fps)` (half away
//! from zero), so a 24 fps film at 48 kHz has 2000 samples a frame, and 23.976 fps frames alternate
//! between 2002 and 2003 samples without drifting.

/// The film's sample rate without `audio`.
pub const DEFAULT_AUDIO_RATE: u32 = 48_000;
/// The sample rates `audio` takes, in hertz.
pub const MIN_AUDIO_RATE: u64 = 8_000;
pub const MAX_AUDIO_RATE: u64 = 192_000;
/// The largest `gain` (a linear factor of amplitude: 16 is +24 dB).
pub const MAX_GAIN: f64 = 16.0;
/// The mix is stereo: a mono file plays in both channels, a file of more channels gives its first two.
pub const CHANNELS: usize = 2;

/// The first sample of frame `frame` at `audio_rate` samples and `fps` frames a second:
/// `round(frame × audio_rate / fps)`.
pub fn sample_of_frame(frame: u64, audio_rate: u32, fps: f64) -> u64 {
    (frame as f64 * f64::from(audio_rate) / fps).round() as u64
}

/// The mixed sound of a film that has `sound`s: stereo, 32-bit float, at the film's audio rate. It holds
/// the mix of the samples from the first sound's start to the last sound's end (inside the film) and
/// nothing else: silence before and after is not stored, and no sound's decoded file is kept (each is
/// decoded, resampled and added into the mix a packet at a time). At 48 kHz that is 384 KB a second
/// of sound covered (a ten-minute line: 230 MB); [`Soundtrack::bytes`] says how much.
#[derive(Clone, PartialEq)]
pub struct Soundtrack {
    /// Samples a second.
    pub rate: u32,
    /// The sample (of the film, from frame 0) that `samples` starts at.
    pub start: u64,
    /// Interleaved left, right, from `start`; values nominally in −1..=1 (a loud mix may exceed them
    /// and is clipped when written).
    pub samples: Vec<f32>,
    /// The film's length in samples (`sample_of_frame(frames)`): the mix ends there.
    pub length: u64,
    /// Each `sound`, in the scene's order.
    pub sounds: Vec<SoundInfo>,
}

impl std::fmt::Debug for Soundtrack {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Soundtrack")
            .field("rate", &self.rate)
            .field("start", &self.start)
            .field("samples", &(self.samples.len() / CHANNELS))
            .field("length", &self.length)
            .field("sounds", &self.sounds)
            .finish()
    }
}

/// One `sound` as placed on the film.
#[derive(Debug, Clone, PartialEq)]
pub struct SoundInfo {
    pub name: String,
    /// The file as shown in messages.
    pub file: String,
    /// The frame it starts at.
    pub at: u32,
    pub gain: f64,
    /// Seconds of the file kept: from, and to (`None`: its end).
    pub trim: (f64, Option<f64>),
    /// The file's own sample rate and channels.
    pub source_rate: u32,
    pub source_channels: usize,
    /// Where it lies in the film, in samples of the mix: from, to (exclusive, cut at the film's end).
    pub span: (u64, u64),
}

impl Soundtrack {
    /// The stereo sample `i` of the film (silence outside the stored mix).
    pub fn sample(&self, i: u64) -> [f32; 2] {
        match i.checked_sub(self.start) {
            Some(at) if (at as usize) < self.samples.len() / CHANNELS => {
                let at = at as usize * CHANNELS;
                [self.samples[at], self.samples[at + 1]]
            }
            _ => [0.0, 0.0],
        }
    }

    /// The mix's memory, in bytes.
    pub fn bytes(&self) -> usize {
        self.samples.capacity() * std::mem::size_of::<f32>()
    }

    /// The loudest absolute sample of either channel in samples `from..to` (0 where silent).
    pub fn peak(&self, from: u64, to: u64) -> f32 {
        let first = from.max(self.start);
        let stored = self.start + (self.samples.len() / CHANNELS) as u64;
        let last = to.min(stored);
        if first >= last {
            return 0.0;
        }
        let (a, b) = (
            ((first - self.start) as usize) * CHANNELS,
            ((last - self.start) as usize) * CHANNELS,
        );
        self.samples[a..b].iter().fold(0.0f32, |m, s| m.max(s.abs()))
    }
}

/// A cel's `lipsync`: the phoneme from each change on, by frame of the film.
#[derive(Debug, Clone, PartialEq)]
pub struct LipSync {
    /// The cel's name.
    pub cel: String,
    /// (frame, phoneme) at every change, frames increasing.
    pub marks: Vec<(u32, String)>,
}

impl LipSync {
    /// The phoneme shown at `frame`: that of the last change at or before it.
    pub fn phoneme_at(&self, frame: u32) -> Option<&str> {
        let after = self.marks.partition_point(|(f, _)| *f <= frame);
        after.checked_sub(1).map(|i| self.marks[i].1.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_start_at_rounded_samples() {
        assert_eq!(sample_of_frame(1, 48_000, 24.0), 2000);
        assert_eq!(sample_of_frame(1, 48_000, 23.976), 2002);
        assert_eq!(sample_of_frame(2, 48_000, 23.976), 4004);
        assert_eq!(sample_of_frame(3, 44_100, 30.0), 4410);
    }

    #[test]
    fn the_phoneme_at_a_frame_is_the_last_change_before_it() {
        let l = LipSync {
            cel: "m".into(),
            marks: vec![(2, "rest".into()), (5, "AI".into())],
        };
        assert_eq!(l.phoneme_at(0), None);
        assert_eq!(l.phoneme_at(2), Some("rest"));
        assert_eq!(l.phoneme_at(4), Some("rest"));
        assert_eq!(l.phoneme_at(9), Some("AI"));
    }
}
