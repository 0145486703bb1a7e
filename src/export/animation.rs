//! Frames in order → an animated preview (GIF, APNG) streamed to a writer, or piped to ffmpeg (MP4/MOV,
//! in `ffmpeg`).
//!
//! The paper's ANIMATE display: the sequence cycling at the cine rate. Frames are pushed one at a time
//! and encoded as they come, so memory holds one frame whatever the film's length.
//!
//! - **GIF** loops forever. Delays are whole centiseconds, accumulated exactly (frame `i` lasts
//!   `round((i+1)·100/rate) − round(i·100/rate)`), so the loop's total duration is right even when one
//!   frame is not a whole number of centiseconds. Colours are quantised per frame by the gif crate:
//!   frames of at most 256 colours are exact, others go through NeuQuant at speed [`GIF_SPEED`], which
//!   is deterministic (no randomness, no threads), so the same frames give the same bytes. GIF keeps
//!   1-bit transparency only: fully transparent pixels stay transparent, any other alpha becomes opaque.
//! - **APNG** (`.apng`, or an animated `.png`) loops forever; each frame lasts exactly one frame at the
//!   rate (`1/24`, or `1001/24000` for 23.976), straight 8-bit RGBA, lossless.
//! - **MP4 / MOV** pipe raw frames to an `ffmpeg` process (the program can be overridden with the
//!   `INBETWEEN_FFMPEG` environment variable) that encodes `yuv420p`. Video has no alpha, so frames are
//!   flattened over white (only a transparent background changes: `background none` shows white), and
//!   an odd side is padded to even with the film's background (white for `none`); both say so in
//!   [`Preview::warnings`]. The film's sound goes with them (see `ffmpeg`): the samples of the frames
//!   shown, from `round(first × audio rate / fps)`, so sound and picture start together. GIF and APNG
//!   carry no sound.

use super::ffmpeg::{self, Ffmpeg, Video};
use super::png::straight_rgba;
use super::{PreviewFormat, Staged};
use crate::model::{Rgba, Sheet};
use std::io::{self, Write};
use std::path::Path;
use std::sync::{Arc, Mutex};
use tiny_skia::Pixmap;

/// NeuQuant's speed for GIF frames of more than 256 colours (1 = best and slowest, 30 = fastest): 10 is
/// the gif crate's suggested balance.
pub const GIF_SPEED: i32 = 10;

/// An animated preview being written: [`Preview::create`], then [`Preview::push`] every frame in order,
/// then [`Preview::finish`].
pub struct Preview {
    reel: Reel,
    /// Frames pushed so far.
    pushed: u32,
    /// `None` once finished.
    encoder: Option<Encoder>,
    /// For a preview written to a file ([`Preview::create`]): its temporary file.
    file: Option<Staged>,
    /// The sound given to ffmpeg: a temporary WAV file, removed when the preview is dropped.
    sound: Option<Staged>,
    /// What the preview changed of the film, said once (padding, flattening, sound left out).
    warnings: Vec<String>,
    /// A frame flattened over white, for ffmpeg (reused).
    flat: Vec<u8>,
}

/// The film a preview shows: its frames' size, their rate, and how many were promised at the start.
#[derive(Debug, Clone, Copy)]
struct Reel {
    width: u32,
    height: u32,
    rate: f64,
    frames: u32,
}

impl Reel {
    /// Why no preview can be made of this reel, where none can.
    fn check(&self) -> Result<(), String> {
        let (width, height, rate) = (self.width, self.height, self.rate);
        if width == 0 || height == 0 {
            return Err(format!("cannot animate {width}x{height} frames"));
        }
        if !(rate.is_finite() && rate > 0.0) {
            return Err(format!("cannot animate at {rate} frames per second"));
        }
        if self.frames == 0 {
            return Err("cannot animate a film of no frames".to_string());
        }
        Ok(())
    }
}

enum Encoder {
    Gif {
        /// `None` only while finishing.
        encoder: Option<image::codecs::gif::GifEncoder<Sink>>,
        /// The same writer as the encoder's, to flush it and see its errors after the encoder is gone.
        sink: Sink,
    },
    Apng {
        writer: png::Writer<Box<dyn Write + Send>>,
        /// Straight RGBA of the frame being written, reused.
        rgba: Vec<u8>,
    },
    Ffmpeg(Ffmpeg),
}

impl Encoder {
    /// A GIF of `reel` written to `out`, looping forever.
    fn gif(out: Box<dyn Write + Send>, reel: Reel) -> Result<Encoder, String> {
        let (width, height) = (reel.width, reel.height);
        if width > u32::from(u16::MAX) || height > u32::from(u16::MAX) {
            return Err(format!(
                "a GIF is at most 65535x65535 pixels; the frames are {width}x{height} (scale them down)"
            ));
        }
        let sink = Sink(Arc::new(Mutex::new(SinkState { out, error: None })));
        let mut encoder = image::codecs::gif::GifEncoder::new_with_speed(sink.clone(), GIF_SPEED);
        encoder
            .set_repeat(image::codecs::gif::Repeat::Infinite)
            .map_err(|e| e.to_string())?;
        Ok(Encoder::Gif {
            encoder: Some(encoder),
            sink,
        })
    }

    /// An animated PNG of `reel` written to `out`, looping forever: its header, promising every frame.
    fn apng(out: Box<dyn Write + Send>, reel: Reel) -> Result<Encoder, String> {
        let (num, den) = frame_delay(reel.rate);
        let mut encoder = png::Encoder::new(out, reel.width, reel.height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Balanced);
        let png_err = |e: png::EncodingError| e.to_string();
        encoder.set_animated(reel.frames, 0).map_err(png_err)?;
        encoder.set_frame_delay(num, den).map_err(png_err)?;
        let writer = encoder.write_header().map_err(png_err)?;
        Ok(Encoder::Apng {
            writer,
            rgba: Vec::with_capacity(reel.width as usize * reel.height as usize * 4),
        })
    }
}

impl Preview {
    /// Starts a preview of `count` frames of `sheet` from frame `first`, each `width` x `height`, at the
    /// film's rate, written to `path` through a temporary file (ffmpeg's output too), renamed into place
    /// when [`Preview::finish`] succeeds and removed otherwise, so a failed preview leaves nothing. MP4
    /// and MOV are encoded by the program [`ffmpeg::FFMPEG_ENV`] names (`ffmpeg` by default), with the
    /// film's sound from the first frame's sample to the sample after the last's.
    pub fn create(
        format: PreviewFormat,
        path: &Path,
        (width, height): (u32, u32),
        sheet: &Sheet,
        (first, count): (u32, u32),
    ) -> Result<Preview, String> {
        super::create_folder(path).map_err(|e| e.to_string())?;
        let reel = Reel {
            width,
            height,
            rate: sheet.film.rate,
            frames: count,
        };
        let mut warnings = Vec::new();
        let mut sound = None;
        let video = match format {
            PreviewFormat::Ffmpeg { container, audio } => {
                let background = sheet.film.background;
                let pad = over_white(background.unwrap_or(Rgba { a: 0.0, ..Rgba::WHITE }));
                if background.is_none_or(|b| b.a < 1.0) {
                    warnings.push(format!(
                        "a `.{container}` has no transparency: the film's transparent background is shown white"
                    ));
                }
                if width % 2 == 1 || height % 2 == 1 {
                    warnings.push(format!(
                        "a `.{container}` has even sides: the {width}x{height} frames are padded to {}x{} with the film's background",
                        width.div_ceil(2) * 2,
                        height.div_ceil(2) * 2
                    ));
                }
                if sheet.sound.is_some() {
                    sound = Some(sound_file(path, sheet, (first, count))?);
                }
                Some((container, audio, pad))
            }
            _ => {
                if sheet.sound.is_some() {
                    warnings.push("a GIF or APNG has no sound: the film's sound is left out".to_string());
                }
                None
            }
        };
        let (staged, file) = Staged::create(path, false).map_err(|e| e.to_string())?;
        let out: Box<dyn Write + Send> = match format {
            PreviewFormat::Ffmpeg { .. } => Box::new(io::sink()),
            _ => Box::new(io::BufWriter::new(file)),
        };
        let mut preview = match video {
            Some((container, audio_codec, pad)) => {
                let video = Video {
                    container,
                    audio_codec,
                    width,
                    height,
                    rate: reel.rate,
                    pad,
                    audio: sound.as_ref().map(Staged::part),
                };
                reel.check()?;
                Preview::with(
                    reel,
                    Encoder::Ffmpeg(Ffmpeg::spawn(&ffmpeg::program(), staged.part(), &video)?),
                )
            }
            None => Preview::start(format, out, staged.part(), reel, &ffmpeg::program())?,
        };
        preview.file = Some(staged);
        preview.sound = sound;
        preview.warnings = warnings;
        Ok(preview)
    }

    fn with(reel: Reel, encoder: Encoder) -> Preview {
        Preview {
            reel,
            pushed: 0,
            encoder: Some(encoder),
            file: None,
            sound: None,
            warnings: Vec::new(),
            flat: Vec::new(),
        }
    }

    /// What the preview changed of the film, to be said to the user.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Starts a preview of `reel`, its GIF or APNG bytes streamed to `out` (a `BufWriter` is advisable),
    /// or its MP4 or MOV written to `path` by the ffmpeg `program`.
    fn start(
        format: PreviewFormat,
        out: Box<dyn Write + Send>,
        path: &Path,
        reel: Reel,
        program: &str,
    ) -> Result<Preview, String> {
        reel.check()?;
        let encoder = match format {
            PreviewFormat::Gif => Encoder::gif(out, reel)?,
            PreviewFormat::Apng => Encoder::apng(out, reel)?,
            PreviewFormat::Ffmpeg { container, audio } => {
                let video = Video {
                    container,
                    audio_codec: audio,
                    width: reel.width,
                    height: reel.height,
                    rate: reel.rate,
                    pad: [255; 3],
                    audio: None,
                };
                Encoder::Ffmpeg(Ffmpeg::spawn(program, path, &video)?)
            }
        };
        Ok(Preview::with(reel, encoder))
    }

    /// Encodes the next frame: `width` x `height`, premultiplied (as tiny-skia renders).
    pub fn push(&mut self, frame: &Pixmap) -> Result<(), String> {
        let (width, height, frames) = (self.reel.width, self.reel.height, self.reel.frames);
        if frame.width() != width || frame.height() != height {
            return Err(format!(
                "frame {} is {}x{}; the preview is {}x{}",
                self.pushed,
                frame.width(),
                frame.height(),
                width,
                height
            ));
        }
        if self.pushed == frames {
            return Err(format!("the preview was started for {frames} frames; this is one more"));
        }
        let index = self.pushed;
        match self.encoder.as_mut().ok_or("the preview is finished")? {
            Encoder::Gif { encoder, .. } => {
                let mut rgba = Vec::with_capacity(frame.data().len());
                straight_rgba(frame, &mut rgba);
                let buffer = image::RgbaImage::from_raw(width, height, rgba).ok_or("frame buffer of the wrong size")?;
                let delay = image::Delay::from_numer_denom_ms(10 * gif_delay_cs(index, self.reel.rate), 1);
                let encoder = encoder.as_mut().ok_or("the GIF encoder is gone")?;
                encoder
                    .encode_frame(image::Frame::from_parts(buffer, 0, 0, delay))
                    .map_err(|e| e.to_string())?;
            }
            Encoder::Apng { writer, rgba } => {
                straight_rgba(frame, rgba);
                writer.write_image_data(rgba).map_err(|e| e.to_string())?;
            }
            Encoder::Ffmpeg(ffmpeg) => {
                // Premultiplied colour over white: c + (255 − alpha), exact.
                self.flat.clear();
                self.flat.extend(frame.data().chunks_exact(4).flat_map(|p| {
                    let under = 255 - p[3];
                    [
                        p[0].saturating_add(under),
                        p[1].saturating_add(under),
                        p[2].saturating_add(under),
                        255,
                    ]
                }));
                ffmpeg.write(&self.flat)?
            }
        }
        self.pushed += 1;
        Ok(())
    }

    /// Ends the preview: writes the trailer and flushes (GIF, APNG), or closes ffmpeg's input and waits for
    /// it, reporting its failure.
    pub fn finish(mut self) -> Result<(), String> {
        let result = self.finish_encoder();
        match (result, self.file.take()) {
            (Ok(()), Some(staged)) => staged.commit().map_err(|e| e.to_string()),
            // Dropping the staged file removes it.
            (result, _) => result,
        }
    }

    fn finish_encoder(&mut self) -> Result<(), String> {
        let (frames, pushed) = (self.reel.frames, self.pushed);
        let short = pushed != frames;
        let shortfall = || format!("the preview was started for {frames} frames but got {pushed}");
        match self.encoder.take().ok_or("the preview is finished")? {
            Encoder::Gif { mut encoder, sink } => {
                // Dropping the encoder writes the GIF trailer (errors land in the sink).
                drop(encoder.take());
                let mut state = sink.0.lock().unwrap_or_else(|p| p.into_inner());
                if let Some(e) = state.error.take() {
                    return Err(e.to_string());
                }
                state.out.flush().map_err(|e| e.to_string())?;
                if short {
                    return Err(shortfall());
                }
                Ok(())
            }
            Encoder::Apng { writer, .. } => {
                if short {
                    // The APNG header promised `frames` frames; what was written is not a valid file.
                    return Err(shortfall());
                }
                writer.finish().map_err(|e| e.to_string())
            }
            Encoder::Ffmpeg(ffmpeg) => {
                let result = ffmpeg.finish();
                if result.is_ok() && short {
                    return Err(shortfall());
                }
                result
            }
        }
    }
}

/// A colour over white, as 8-bit RGB.
fn over_white(c: Rgba) -> [u8; 3] {
    let a = c.a.clamp(0.0, 1.0);
    [c.r, c.g, c.b].map(|v| ((v.clamp(0.0, 1.0) * a + (1.0 - a)) * 255.0).round() as u8)
}

/// The film's sound for frames `first..first + count`, written to a temporary WAV file beside `path`
/// (through the one write helper; removed when dropped).
fn sound_file(path: &Path, sheet: &Sheet, (first, count): (u32, u32)) -> Result<Staged, String> {
    let mut name = path.as_os_str().to_owned();
    name.push(".");
    name.push(super::SOUND_EXTENSION);
    let (staged, file) = Staged::create(Path::new(&name), false).map_err(|e| e.to_string())?;
    let mut out = io::BufWriter::new(file);
    let range = super::frame_samples(&sheet.film, first, first + count);
    super::write_wav_to(&mut out, sheet, range).map_err(|e| e.to_string())?;
    out.flush().map_err(|e| e.to_string())?;
    Ok(staged)
}

/// The duration of GIF frame `index` in centiseconds: exact accumulation of `100/rate`, so frame `i`
/// ends at `round((i+1)·100/rate)` cs.
fn gif_delay_cs(index: u32, rate: f64) -> u32 {
    let end = |i: u32| (f64::from(i) * 100.0 / rate).round();
    // A GIF delay is 16 bits; the encoder saturates there.
    (end(index + 1) - end(index)).clamp(0.0, f64::from(u16::MAX)) as u32
}

/// One frame's duration in seconds as APNG's `(numerator, denominator)`: the rate's rational inverted and
/// reduced, or, where that does not fit 16 bits, its last continued-fraction convergent that does.
fn frame_delay(rate: f64) -> (u16, u16) {
    let (rate_num, rate_den) = super::rational_rate(rate);
    let (num, den) = (rate_den, rate_num.max(1));
    let max = u64::from(u16::MAX);
    // Convergents h/k of num/den: exact at the end, the best approximations of their size on the way.
    let (mut a, mut b) = (num, den);
    let (mut h, mut h1, mut k, mut k1) = (1u64, 0u64, 0u64, 1u64);
    let mut best = (0u64, 1u64);
    while b != 0 {
        let q = a / b;
        let (h2, k2) = (
            q.saturating_mul(h).saturating_add(h1),
            q.saturating_mul(k).saturating_add(k1),
        );
        if h2 > max || k2 > max {
            break;
        }
        (h1, h, k1, k) = (h, h2, k, k2);
        best = (h, k);
        (a, b) = (b, a % b);
    }
    if best.0 == 0 {
        // Shorter than 1/65535 s: the shortest delay there is.
        best = (1, max);
    }
    (best.0 as u16, best.1 as u16)
}

/// The caller's writer shared between the GIF encoder and the preview, so that the trailer the encoder
/// writes when dropped can still be flushed and its errors reported.
#[derive(Clone)]
struct Sink(Arc<Mutex<SinkState>>);

struct SinkState {
    out: Box<dyn Write + Send>,
    /// The first write error; later writes fail without touching `out`.
    error: Option<io::Error>,
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let mut state = self.0.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(e) = &state.error {
            return Err(io::Error::new(e.kind(), e.to_string()));
        }
        state.out.write(buf).inspect_err(|e| {
            if e.kind() != io::ErrorKind::Interrupted {
                let copy = io::Error::new(e.kind(), e.to_string());
                state.error = Some(copy);
            }
        })
    }

    fn flush(&mut self) -> io::Result<()> {
        let mut state = self.0.lock().unwrap_or_else(|p| p.into_inner());
        state.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::AnimationDecoder;
    use std::io::Cursor;
    use tiny_skia::{Color, PremultipliedColorU8};

    /// A writer whose bytes the test can read after the preview is done with it.
    #[derive(Clone, Default)]
    struct Shared(Arc<Mutex<Vec<u8>>>);

    impl Write for Shared {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    fn solid(w: u32, h: u32, c: Color) -> Pixmap {
        let mut p = Pixmap::new(w, h).unwrap();
        p.fill(c);
        p
    }

    fn film(n: u32) -> Vec<Pixmap> {
        (0..n)
            .map(|i| solid(8, 6, Color::from_rgba8((i * 50) as u8, 100, 200 - (i * 40) as u8, 255)))
            .collect()
    }

    fn reel(width: u32, height: u32, rate: f64, frames: u32) -> Reel {
        Reel {
            width,
            height,
            rate,
            frames,
        }
    }

    /// A preview of `reel` (GIF or APNG) written to `out`.
    fn start(format: PreviewFormat, out: Box<dyn Write + Send>, reel: Reel) -> Result<Preview, String> {
        Preview::start(format, out, Path::new("unused"), reel, "ffmpeg")
    }

    fn encode(format: PreviewFormat, rate: f64, frames: &[Pixmap]) -> Vec<u8> {
        let bytes = Shared::default();
        let (w, h) = (frames[0].width(), frames[0].height());
        let reel = reel(w, h, rate, frames.len() as u32);
        let mut p = start(format, Box::new(bytes.clone()), reel).unwrap();
        for f in frames {
            p.push(f).unwrap();
        }
        p.finish().unwrap();
        std::mem::take(&mut *bytes.0.lock().unwrap())
    }

    #[test]
    fn gif_loops_with_exactly_accumulated_delays() {
        let frames = film(5);
        let bytes = encode(PreviewFormat::Gif, 24.0, &frames);
        // The NETSCAPE2.0 application extension with a loop count of 0: forever.
        let loops = b"NETSCAPE2.0\x03\x01\x00\x00";
        assert!(bytes.windows(loops.len()).any(|w| w == loops), "loops forever");
        let decoded = image::codecs::gif::GifDecoder::new(Cursor::new(&bytes))
            .unwrap()
            .into_frames()
            .collect_frames()
            .unwrap();
        assert_eq!(decoded.len(), 5);
        let delays: Vec<u32> = decoded
            .iter()
            .map(|f| {
                let (n, d) = f.delay().numer_denom_ms();
                assert_eq!(n % d, 0);
                n / d
            })
            .collect();
        // 100/24 cs per frame: ends at 4.17, 8.33, 12.5, 16.67, 20.83 → 4, 8, 13, 17, 21.
        assert_eq!(delays, [40, 40, 50, 40, 40]);
        assert_eq!(
            delays.iter().sum::<u32>(),
            210,
            "5 frames at 24 fps, to the centisecond"
        );
        // Few colours: the palette is exact.
        for (f, src) in decoded.iter().zip(&frames) {
            let c = src.pixels()[0];
            assert_eq!(f.buffer().get_pixel(3, 2).0, [c.red(), c.green(), c.blue(), 255]);
        }
        // Deterministic: the same frames, the same bytes.
        assert_eq!(encode(PreviewFormat::Gif, 24.0, &frames), bytes);
    }

    #[test]
    fn gif_of_many_colours_is_deterministic() {
        let frames: Vec<Pixmap> = (0..2)
            .map(|k| {
                let mut p = Pixmap::new(32, 32).unwrap();
                for (i, px) in p.pixels_mut().iter_mut().enumerate() {
                    let (x, y) = ((i % 32) as u8, (i / 32) as u8);
                    *px = PremultipliedColorU8::from_rgba(x * 8, y * 8, (x ^ y) * 8 + k, 255).unwrap();
                }
                p
            })
            .collect();
        assert_eq!(
            encode(PreviewFormat::Gif, 12.0, &frames),
            encode(PreviewFormat::Gif, 12.0, &frames)
        );
    }

    #[test]
    fn gif_delays_accumulate_for_any_rate() {
        for rate in [24.0, 25.0, 30.0, 24000.0 / 1001.0, 12.5, 7.0] {
            let n = 100;
            let total: u32 = (0..n).map(|i| gif_delay_cs(i, rate)).sum();
            assert_eq!(f64::from(total), (f64::from(n) * 100.0 / rate).round(), "rate {rate}");
        }
        assert_eq!(gif_delay_cs(0, 25.0), 4);
    }

    #[test]
    fn apng_loops_with_the_exact_frame_delay() {
        let mut frames = film(5);
        // A half-transparent pixel: premultiplied in, straight out.
        frames[2].pixels_mut()[0] = PremultipliedColorU8::from_rgba(50, 25, 0, 100).unwrap();
        let bytes = encode(PreviewFormat::Apng, 24000.0 / 1001.0, &frames);
        let mut reader = png::Decoder::new(Cursor::new(&bytes)).read_info().unwrap();
        let actl = reader.info().animation_control.unwrap();
        assert_eq!((actl.num_frames, actl.num_plays), (5, 0));
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        for (i, src) in frames.iter().enumerate() {
            reader.next_frame(&mut buf).unwrap();
            let fctl = reader.info().frame_control.unwrap();
            assert_eq!((fctl.delay_num, fctl.delay_den), (1001, 24000), "frame {i}");
            let mut expected = Vec::new();
            straight_rgba(src, &mut expected);
            assert_eq!(&buf[..expected.len()], expected, "frame {i}");
        }
        let mut third = Vec::new();
        straight_rgba(&frames[2], &mut third);
        assert_eq!(&third[..4], [128, 64, 0, 100]);
        assert!(reader.next_frame(&mut buf).is_err(), "exactly 5 frames");
    }

    #[test]
    fn apng_delays_are_the_rates_rational() {
        assert_eq!(frame_delay(24.0), (1, 24));
        assert_eq!(frame_delay(25.0), (1, 25));
        assert_eq!(frame_delay(24000.0 / 1001.0), (1001, 24000));
        assert_eq!(frame_delay(30000.0 / 1001.0), (1001, 30000));
        assert_eq!(frame_delay(12.5), (2, 25));
        let (n, d) = frame_delay(100.123);
        assert!((f64::from(n) / f64::from(d) - 1.0 / 100.123).abs() < 1e-9, "{n}/{d}");
        assert_eq!(frame_delay(0.5), (2, 1));
        assert_eq!(frame_delay(1e6), (1, 65535));
    }

    #[test]
    fn frames_must_match_the_preview() {
        let frames = film(2);
        let apng = || start(PreviewFormat::Apng, Box::new(io::sink()), reel(8, 6, 24.0, 1));
        let mut p = apng().unwrap();
        assert!(p.push(&solid(4, 4, Color::BLACK)).unwrap_err().contains("4x4"));
        p.push(&frames[0]).unwrap();
        assert!(p.push(&frames[1]).unwrap_err().contains("one more"));
        p.finish().unwrap();
        let p = apng().unwrap();
        assert!(p.finish().unwrap_err().contains("got 0"));
        assert!(start(PreviewFormat::Gif, Box::new(io::sink()), reel(8, 6, 0.0, 1)).is_err());
        assert!(start(PreviewFormat::Gif, Box::new(io::sink()), reel(8, 6, 24.0, 0)).is_err());
    }

    #[test]
    fn write_errors_are_reported() {
        struct Broken;
        impl Write for Broken {
            fn write(&mut self, _: &[u8]) -> io::Result<usize> {
                Err(io::Error::other("disk full"))
            }
            fn flush(&mut self) -> io::Result<()> {
                Ok(())
            }
        }
        let frames = film(1);
        for format in [PreviewFormat::Gif, PreviewFormat::Apng] {
            let result = start(format, Box::new(Broken), reel(8, 6, 24.0, 1))
                .and_then(|mut p| p.push(&frames[0]).and_then(|()| p.finish()));
            assert!(result.unwrap_err().contains("disk full"));
        }
    }

    #[test]
    fn missing_ffmpeg_says_so() {
        let format = PreviewFormat::Ffmpeg {
            container: "mp4",
            audio: "aac",
        };
        let program = "inbetween-no-such-ffmpeg-program";
        let err = Preview::start(
            format,
            Box::new(io::sink()),
            Path::new("out.mp4"),
            reel(8, 6, 24.0, 1),
            program,
        )
        .err()
        .unwrap();
        assert!(err.contains("`ffmpeg`") && err.contains("not installed"), "{err}");
        assert!(
            err.contains("`.mp4`") && err.contains("`.gif`") && err.contains("`.apng`"),
            "{err}"
        );
        assert!(err.contains(program) && err.contains(ffmpeg::FFMPEG_ENV), "{err}");
    }

    #[cfg(unix)]
    #[test]
    fn ffmpeg_failure_is_reported() {
        // `false` stands in for an ffmpeg that fails: whether the frame is refused or finish sees the
        // status, the error names the program and its exit status.
        let format = PreviewFormat::Ffmpeg {
            container: "mp4",
            audio: "aac",
        };
        let frames = film(1);
        let result = Preview::start(
            format,
            Box::new(io::sink()),
            Path::new("x.mp4"),
            reel(8, 6, 24.0, 1),
            "false",
        )
        .and_then(|mut p| p.push(&frames[0]).and_then(|()| p.finish()));
        let err = result.unwrap_err();
        assert!(err.contains("`false` failed") && err.contains('1'), "{err}");
    }

    #[test]
    fn preview_is_send() {
        fn send<T: Send>() {}
        send::<Preview>();
    }
}
