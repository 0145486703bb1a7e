//! `sound NAME from "line1.wav" at F [gain G] [trim A..B]`: each file opened through the [`Project`]
//! before names are resolved (so it is confined to the scene's folder and `watch` sees it), then, once
//! the film's length and audio rate are known, decoded with symphonia, resampled to the film's rate and
//! added into one [`Soundtrack`] a packet at a time: no file is held whole, only the mix.
//!
//! The resampler is linear interpolation on exact integer positions: output sample `j` of a sound
//! (counted from its first frame's sample) reads the file at `s0 + j × file rate / film rate`, `s0 =
//! round(trim start × file rate)`, the integer part and remainder computed in whole numbers and the
//! blend `a + (b − a) × remainder / film rate` in f64, so every CPU gives the same samples; at equal
//! rates it copies. Samples are converted to f32 as symphonia does (a 16-bit sample `s` is `s / 32768`),
//! a mono file plays in both channels and a file of more than two gives its first two. Gains multiply
//! in f32 and sounds are added in the scene's order. symphonia is built without its SIMD features, so
//! decoding is the same on every CPU.

use super::Resolver;
use super::files::{Project, ReadSeek};
use crate::diag::{Diagnostic, Span};
use crate::model::sound::{CHANNELS, MAX_GAIN, sample_of_frame};
use crate::model::{Film, SoundInfo, Soundtrack};
use crate::syntax::{Item, SceneAst, SoundAst};
use std::collections::HashMap;
use symphonia::core::audio::SampleBuffer;
use symphonia::core::codecs::{CODEC_TYPE_NULL, Decoder, DecoderOptions};
use symphonia::core::errors::Error as AudioError;
use symphonia::core::formats::{FormatOptions, FormatReader};
use symphonia::core::io::{MediaSource, MediaSourceStream};
use symphonia::core::meta::MetadataOptions;
use symphonia::core::probe::Hint;

/// A sound's file, opened and not yet read: by the span of its `sound` statement.
pub(super) struct Opened {
    reader: Box<dyn ReadSeek>,
    len: Option<u64>,
    /// The path as shown in messages.
    shown: String,
}

/// symphonia reads a [`MediaSource`]; the loader gives any reader that seeks.
struct Source(Box<dyn ReadSeek>, Option<u64>);

impl std::io::Read for Source {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.0.read(buf)
    }
}

impl std::io::Seek for Source {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.0.seek(pos)
    }
}

impl MediaSource for Source {
    fn is_seekable(&self) -> bool {
        true
    }
    fn byte_len(&self) -> Option<u64> {
        self.1
    }
}

/// Opens the file of every `sound` in the scene (errors: paths out of the folder, missing files).
pub(super) fn open_all(project: &mut Project, ast: &SceneAst) -> (HashMap<Span, Opened>, Vec<Diagnostic>) {
    let mut opened = HashMap::new();
    let mut diags = Vec::new();
    for item in &ast.items {
        let Item::Sound(sound) = item else { continue };
        let found = project
            .locate(&sound.path)
            .and_then(|at| Ok((project.open(sound.path.span, &at)?, at.shown)));
        match found {
            Ok(((reader, len), shown)) => {
                let shown = shown.display().to_string();
                opened.insert(sound.span, Opened { reader, len, shown });
            }
            Err(d) => diags.push(d),
        }
    }
    (opened, diags)
}

/// A sound checked and its file probed, ready to be mixed.
struct Placed<'a> {
    ast: &'a SoundAst,
    info: SoundInfo,
    format: Box<dyn FormatReader>,
    decoder: Box<dyn Decoder>,
    track: u32,
    /// The file's samples kept: from, and to (exclusive; `None` where the file's length is unknown).
    kept: (u64, Option<u64>),
}

impl Resolver {
    /// The film's mix (`None` without sounds, or when a sound has errors: reported). `frames_span` is
    /// where the film's length was written.
    pub(super) fn soundtrack(
        &mut self,
        sounds: &[&SoundAst],
        film: &Film,
        frames_span: Option<Span>,
    ) -> Option<Soundtrack> {
        let mut names: HashMap<&str, Span> = HashMap::new();
        let mut placed = Vec::new();
        let mut ok = true;
        for &s in sounds {
            let first = *names.entry(s.name.value.as_str()).or_insert(s.name.span);
            if first != s.name.span {
                self.defined_twice("sound", &s.name, first);
                ok = false;
            }
            match self.place(s, film, frames_span) {
                Some(p) => placed.push(p),
                None => ok = false,
            }
        }
        if !ok || placed.is_empty() {
            return None;
        }
        let length = sample_of_frame(u64::from(film.frames), film.audio, film.rate);
        Some(self.mix(placed, film.audio, length))
    }

    /// A sound's options checked and its file probed (`None`: errors, reported).
    fn place<'a>(&mut self, s: &'a SoundAst, film: &Film, frames_span: Option<Span>) -> Option<Placed<'a>> {
        let mut ok = true;
        if s.at.value >= u64::from(film.frames) {
            let last = film.frames - 1;
            let d = self
                .error(
                    s.at.span,
                    format!(
                        "the sound `{}` starts at frame {}, past the film's end",
                        s.name.value, s.at.value
                    ),
                )
                .label(format!("the film has frames 0 to {last}"));
            if let Some(span) = frames_span {
                d.related.push((span, "the film's length is set here".into()));
            }
            ok = false;
        }
        let gain = self.single(&s.gains, "the sound's `gain`").map_or(1.0, |g| g.value);
        if !(0.0..=MAX_GAIN).contains(&gain) {
            let span = s.gains[0].span;
            self.error(span, format!("a gain of {gain} is out of range"))
                .label(format!("expected 0 to {MAX_GAIN} (a factor of the file's amplitude)"))
                .hint("1 plays the file as it is, 0.5 is about 6 dB quieter, 2 about 6 dB louder");
            ok = false;
        }
        let trim = self.single(&s.trims, "the sound's `trim`").cloned();
        if let Some(t) = &trim
            && t.value.end.is_some_and(|end| end <= t.value.start)
        {
            self.error(t.span, "the trim ends before it starts")
                .label(format!(
                    "{}..{} keeps no sound",
                    t.value.start,
                    t.value.end.unwrap_or_default()
                ))
                .hint("`trim A..B` keeps the file's seconds from A to B");
            ok = false;
        }
        let opened = self.sound_files.remove(&s.span)?;
        let (format, decoder, track) = match probe(opened.reader, opened.len, &opened.shown) {
            Ok(p) => p,
            Err((message, label)) => {
                self.error(s.path.span, message).label(label).hint(
                    "inbetween reads WAV (16- or 24-bit integer or float samples), FLAC, Ogg Vorbis and MP3 files",
                );
                return None;
            }
        };
        let params = decoder.codec_params();
        let source_rate = params.sample_rate.unwrap_or(film.audio).max(1);
        let source_channels = params.channels.map_or(1, |c| c.count()).max(1);
        let file_frames = params.n_frames;
        let (start, end) = trim.as_ref().map_or((0.0, None), |t| (t.value.start, t.value.end));
        let seconds = |t: f64| (t * f64::from(source_rate)).round() as u64;
        let kept_end = match (end.map(seconds), file_frames) {
            (Some(e), Some(n)) => Some(e.min(n)),
            (e, n) => e.or(n),
        };
        let kept = (seconds(start), kept_end);
        if let (Some(t), Some(n)) = (&trim, file_frames)
            && kept.0 >= n
        {
            self.error(t.span, format!("the trim starts after the end of `{}`", opened.shown))
                .label(format!(
                    "it starts at {} s; the file is {:.3} s long",
                    t.value.start,
                    n as f64 / f64::from(source_rate)
                ));
            ok = false;
        }
        let from = sample_of_frame(s.at.value, film.audio, film.rate);
        let info = SoundInfo {
            name: s.name.value.clone(),
            file: opened.shown,
            at: s.at.value as u32,
            gain,
            trim: (start, end),
            source_rate,
            source_channels,
            span: (from, from),
        };
        ok.then_some(Placed {
            ast: s,
            info,
            format,
            decoder,
            track,
            kept,
        })
    }

    /// Every placed sound decoded, resampled and added into one mix `length` samples long.
    fn mix(&mut self, mut placed: Vec<Placed>, rate: u32, length: u64) -> Soundtrack {
        // What the mix covers, as far as the files' headers tell: allocated once where all do.
        let out_len = |p: &Placed| {
            p.kept.1.map(|e| {
                let n = e.saturating_sub(p.kept.0);
                (n * u64::from(rate)).div_ceil(u64::from(p.info.source_rate))
            })
        };
        let start = placed.iter().map(|p| p.info.span.0).min().unwrap_or(0);
        let known_end = placed
            .iter()
            .map(|p| out_len(p).map_or(p.info.span.0, |n| p.info.span.0 + n).min(length))
            .max()
            .unwrap_or(start);
        let mut samples = vec![0.0f32; (known_end - start) as usize * CHANNELS];
        let mut sounds = Vec::new();
        for p in &mut placed {
            let film_from = p.info.span.0;
            let gain = p.info.gain as f32;
            let mut add = |j: u64, v: [f32; 2]| {
                let at = film_from + j;
                if at >= length {
                    return false;
                }
                let i = (at - start) as usize * CHANNELS;
                if i + 1 >= samples.len() {
                    samples.resize(
                        (i + CHANNELS)
                            .max(samples.len() * 2)
                            .min((length - start) as usize * CHANNELS),
                        0.0,
                    );
                }
                samples[i] += v[0] * gain;
                samples[i + 1] += v[1] * gain;
                true
            };
            let result = decode(p, rate, &mut add);
            let (made, cut) = match result {
                Ok(r) => r,
                Err(why) => {
                    self.error(p.ast.path.span, format!("cannot decode `{}`", p.info.file))
                        .label(why);
                    (0, false)
                }
            };
            p.info.span.1 = film_from + made;
            if cut {
                self.sound_too_long(p, rate, length, out_len(p));
            }
            sounds.push(p.info.clone());
        }
        // Where some file's length was unknown the mix grew by doubling: trim what it did not use.
        let end = sounds.iter().map(|s| s.span.1).max().unwrap_or(start).max(start);
        samples.truncate((end - start) as usize * CHANNELS);
        samples.shrink_to_fit();
        Soundtrack {
            rate,
            start,
            samples,
            length,
            sounds,
        }
    }

    fn sound_too_long(&mut self, p: &Placed, rate: u32, length: u64, out_len: Option<u64>) {
        let past = out_len.map(|n| (p.info.span.0 + n).saturating_sub(length));
        let label = match past {
            Some(n) => format!("its last {:.2} s are cut", n as f64 / f64::from(rate)),
            None => "its end is cut".to_string(),
        };
        self.diags.push(
            Diagnostic::warning(
                p.ast.span,
                format!("the sound `{}` runs past the film's end", p.info.name),
            )
            .with_label(label)
            .with_hint("lengthen the film with `frames`, or `trim` the sound"),
        );
    }
}

/// A file's format reader, decoder and the id of its sound track.
type Probed = (Box<dyn FormatReader>, Box<dyn Decoder>, u32);

/// The file's format reader, decoder and track, or why it is not a sound (message, label).
fn probe(reader: Box<dyn ReadSeek>, len: Option<u64>, shown: &str) -> Result<Probed, (String, String)> {
    let stream = MediaSourceStream::new(Box::new(Source(reader, len)), Default::default());
    let mut hint = Hint::new();
    if let Some(ext) = std::path::Path::new(shown).extension().and_then(|e| e.to_str()) {
        hint.with_extension(ext);
    }
    let not_audio = |why: String| (format!("`{shown}` is not a sound file"), why);
    let probed = symphonia::default::get_probe()
        .format(&hint, stream, &FormatOptions::default(), &MetadataOptions::default())
        .map_err(|e| not_audio(format!("no sound format recognised ({})", plain(&e))))?;
    let format = probed.format;
    let track = format
        .tracks()
        .iter()
        .find(|t| t.codec_params.codec != CODEC_TYPE_NULL)
        .ok_or_else(|| not_audio("it holds no sound track".into()))?;
    let decoder = symphonia::default::get_codecs()
        .make(&track.codec_params, &DecoderOptions::default())
        .map_err(|e| not_audio(format!("its sound cannot be decoded ({})", plain(&e))))?;
    let id = track.id;
    Ok((format, decoder, id))
}

fn plain(e: &AudioError) -> String {
    e.to_string()
}

/// Decodes a placed sound, handing each output sample (its index from the sound's start, left and
/// right) to `add`, which says whether to go on (false: the film has ended). Returns the samples made
/// and whether the sound was cut short of its end.
fn decode(p: &mut Placed, rate: u32, add: &mut dyn FnMut(u64, [f32; 2]) -> bool) -> Result<(u64, bool), String> {
    let mut r = Resampler::new(u64::from(p.info.source_rate), u64::from(rate), p.kept);
    let mut buffer: Option<SampleBuffer<f32>> = None;
    loop {
        let packet = match p.format.next_packet() {
            Ok(packet) => packet,
            Err(AudioError::IoError(e)) if e.kind() == std::io::ErrorKind::UnexpectedEof => break,
            Err(AudioError::ResetRequired) => break,
            Err(e) => return Err(plain(&e)),
        };
        if packet.track_id() != p.track {
            continue;
        }
        let decoded = match p.decoder.decode(&packet) {
            Ok(d) => d,
            // A damaged packet is skipped, as players do.
            Err(AudioError::DecodeError(_)) => continue,
            Err(e) => return Err(plain(&e)),
        };
        let spec = *decoded.spec();
        let frames = decoded.capacity() as u64;
        let buf = match &mut buffer {
            Some(b) if b.capacity() >= decoded.capacity() * spec.channels.count() => b,
            _ => buffer.insert(SampleBuffer::new(frames, spec)),
        };
        buf.copy_interleaved_ref(decoded);
        let channels = spec.channels.count().max(1);
        let stereo = buf
            .samples()
            .chunks_exact(channels)
            .map(|c| [c[0], c[1.min(channels - 1)]]);
        if !r.push(stereo, add) {
            return Ok((r.made, true));
        }
        if r.done() {
            break;
        }
    }
    let finished = r.finish(add);
    Ok((r.made, !finished))
}

/// Linear interpolation from one rate to another on exact integer positions (see the module's notes),
/// fed a packet at a time: it keeps only the file's samples that the next output still needs.
struct Resampler {
    from: u64,
    to: u64,
    /// The file's samples kept (from, to).
    kept: (u64, Option<u64>),
    /// The file's samples held, the first being sample `held_at` of the file.
    held: Vec<[f32; 2]>,
    held_at: u64,
    /// The next file sample to arrive.
    next_in: u64,
    /// Output samples made.
    made: u64,
}

impl Resampler {
    fn new(from: u64, to: u64, kept: (u64, Option<u64>)) -> Resampler {
        Resampler {
            from,
            to,
            kept,
            held: Vec::new(),
            held_at: kept.0,
            next_in: 0,
            made: 0,
        }
    }

    /// Where output `j` reads the file: the sample before it and the remainder (of `to`) after it.
    fn position(&self, j: u64) -> (u64, u64) {
        let num = j * self.from;
        (self.kept.0 + num / self.to, num % self.to)
    }

    /// Whether every file sample wanted has arrived.
    fn done(&self) -> bool {
        self.kept.1.is_some_and(|e| self.next_in >= e)
    }

    /// Takes file samples in order and makes every output they complete; false when `add` stopped it.
    fn push(&mut self, samples: impl Iterator<Item = [f32; 2]>, add: &mut dyn FnMut(u64, [f32; 2]) -> bool) -> bool {
        for s in samples {
            let k = self.next_in;
            self.next_in += 1;
            if k >= self.kept.0 && self.kept.1.is_none_or(|e| k < e) {
                self.held.push(s);
            }
        }
        let available = self.held_at + self.held.len() as u64;
        loop {
            let (i, rem) = self.position(self.made);
            let needs = if rem == 0 { i + 1 } else { i + 2 };
            if needs > available {
                break;
            }
            if !self.emit(i, rem, add) {
                return false;
            }
        }
        // Keep from the sample the next output starts at.
        let (i, _) = self.position(self.made);
        let drop = i.saturating_sub(self.held_at).min(self.held.len() as u64) as usize;
        self.held.drain(..drop);
        self.held_at += drop as u64;
        true
    }

    /// The outputs left once the file has ended (the last sample held where the next is missing); false
    /// when `add` stopped it.
    fn finish(&mut self, add: &mut dyn FnMut(u64, [f32; 2]) -> bool) -> bool {
        let available = self.held_at + self.held.len() as u64;
        loop {
            let (i, rem) = self.position(self.made);
            if i >= available {
                return true;
            }
            let rem = if i + 1 >= available { 0 } else { rem };
            if !self.emit(i, rem, add) {
                return false;
            }
        }
    }

    fn emit(&mut self, i: u64, rem: u64, add: &mut dyn FnMut(u64, [f32; 2]) -> bool) -> bool {
        let a = self.held[(i - self.held_at) as usize];
        let v = if rem == 0 {
            a
        } else {
            let b = self.held[(i + 1 - self.held_at) as usize];
            let t = rem as f64 / self.to as f64;
            let blend = |a: f32, b: f32| (f64::from(a) + (f64::from(b) - f64::from(a)) * t) as f32;
            [blend(a[0], b[0]), blend(a[1], b[1])]
        };
        if !add(self.made, v) {
            return false;
        }
        self.made += 1;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn resample(from: u64, to: u64, kept: (u64, Option<u64>), input: &[f32], chunk: usize) -> Vec<f32> {
        let mut r = Resampler::new(from, to, kept);
        let mut out = Vec::new();
        let mut add = |_: u64, v: [f32; 2]| {
            out.push(v[0]);
            true
        };
        for c in input.chunks(chunk) {
            assert!(r.push(c.iter().map(|&x| [x, x]), &mut add));
        }
        assert!(r.finish(&mut add));
        out
    }

    #[test]
    fn equal_rates_copy_and_trim() {
        let input: Vec<f32> = (0..10).map(|i| i as f32).collect();
        assert_eq!(resample(8, 8, (0, None), &input, 3), input);
        assert_eq!(resample(8, 8, (2, Some(5)), &input, 4), vec![2.0, 3.0, 4.0]);
    }

    #[test]
    fn doubling_the_rate_interpolates_halfway_whatever_the_packets() {
        let input: Vec<f32> = (0..4).map(|i| i as f32).collect();
        let expected = vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.0];
        for chunk in 1..5 {
            assert_eq!(resample(4, 8, (0, None), &input, chunk), expected, "packets of {chunk}");
        }
        assert_eq!(
            resample(8, 4, (0, None), &[0.0, 1.0, 2.0, 3.0, 4.0], 2),
            vec![0.0, 2.0, 4.0]
        );
    }
}
