//! MP4 and MOV previews: raw frames piped to an `ffmpeg` process (the program can be overridden with the
//! `INBETWEEN_FFMPEG` environment variable) that encodes `yuv420p`. Video has no alpha, so frames are
//! flattened over white (a film with `background none`; an opaque background is unchanged), and an odd
//! side is padded to even with the film's background (white for `none`). The film's sound, when it has
//! one, comes as a second input, a WAV file starting at the first frame's sample, so both streams start
//! at 0: AAC in MP4, 16-bit PCM in MOV.

use std::io::{self, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::thread::JoinHandle;

/// The environment variable naming the ffmpeg program (default `ffmpeg`, found on `PATH`).
pub const FFMPEG_ENV: &str = "INBETWEEN_FFMPEG";

/// The ffmpeg program to run: [`FFMPEG_ENV`]'s value, else `ffmpeg`.
pub(super) fn program() -> String {
    std::env::var(FFMPEG_ENV).unwrap_or_else(|_| "ffmpeg".to_string())
}

/// What ffmpeg is asked to make.
pub(super) struct Video<'a> {
    /// `mp4` or `mov`, and the ffmpeg encoder of its sound.
    pub container: &'a str,
    pub audio_codec: &'a str,
    pub width: u32,
    pub height: u32,
    pub rate: f64,
    /// The colour an odd side is padded with (RGB).
    pub pad: [u8; 3],
    /// The sound, as a WAV file, if the film has one.
    pub audio: Option<&'a Path>,
}

pub(super) struct Ffmpeg {
    program: String,
    child: Child,
    /// `None` once closed (at finish, or after a failed write).
    stdin: Option<ChildStdin>,
    /// Collects ffmpeg's error output (read on a thread so a chatty ffmpeg never blocks on a full pipe).
    stderr: Option<JoinHandle<String>>,
}

impl Ffmpeg {
    pub(super) fn spawn(program: &str, path: &Path, video: &Video) -> Result<Ffmpeg, String> {
        let (num, den) = super::rational_rate(video.rate);
        let [r, g, b] = video.pad;
        let container = video.container;
        let mut command = Command::new(program);
        command
            .args(["-y", "-loglevel", "error", "-f", "rawvideo"])
            // Frames come flattened over white; the fourth byte (alpha) is ignored.
            .args(["-pix_fmt", "rgb0"])
            .args(["-s", &format!("{}x{}", video.width, video.height)])
            .args(["-r", &format!("{num}/{den}")])
            .args(["-i", "-"]);
        match video.audio {
            Some(wav) => {
                command.args(["-f", "wav", "-i"]).arg(wav);
                command.args([
                    "-map",
                    "0:v:0",
                    "-map",
                    "1:a:0",
                    "-c:a",
                    video.audio_codec,
                    "-b:a",
                    "192k",
                ]);
            }
            None => {
                command.arg("-an");
            }
        }
        command
            .args([
                "-vf",
                &format!("pad=ceil(iw/2)*2:ceil(ih/2)*2:color=0x{r:02x}{g:02x}{b:02x}"),
            ])
            .args(["-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", container])
            .arg(path)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = command.spawn().map_err(|e| {
            if e.kind() == io::ErrorKind::NotFound {
                let named = if program == "ffmpeg" {
                    String::new()
                } else {
                    format!(" (`{program}`, from {FFMPEG_ENV})")
                };
                format!(
                    "`ffmpeg`{named} is needed to write `.{container}` previews and is not installed; install it \
                     (or set {FFMPEG_ENV} to the ffmpeg to run), or write a `.gif` or `.apng` preview instead"
                )
            } else {
                format!("cannot run `{program}`: {e}")
            }
        })?;
        let stdin = child.stdin.take();
        let stderr = child.stderr.take().map(|mut pipe| {
            std::thread::spawn(move || {
                let mut text = String::new();
                let _ = io::Read::read_to_string(&mut pipe, &mut text);
                text
            })
        });
        Ok(Ffmpeg {
            program: program.to_string(),
            child,
            stdin,
            stderr,
        })
    }

    pub(super) fn write(&mut self, bytes: &[u8]) -> Result<(), String> {
        let stdin = self.stdin.as_mut().ok_or("ffmpeg's input is closed")?;
        if let Err(e) = stdin.write_all(bytes) {
            // Most likely ffmpeg has exited; its status and messages say why.
            self.stdin = None;
            let why = self.wait()?;
            return Err(why.unwrap_or_else(|| format!("cannot send a frame to `{}`: {e}", self.program)));
        }
        Ok(())
    }

    /// Waits for ffmpeg: `Some(message)` when it failed.
    fn wait(&mut self) -> Result<Option<String>, String> {
        let status = self
            .child
            .wait()
            .map_err(|e| format!("cannot wait for `{}`: {e}", self.program))?;
        let messages = self.stderr.take().and_then(|t| t.join().ok()).unwrap_or_default();
        if status.success() {
            return Ok(None);
        }
        let messages = messages.trim();
        Ok(Some(if messages.is_empty() {
            format!("`{}` failed ({status})", self.program)
        } else {
            format!("`{}` failed ({status}): {messages}", self.program)
        }))
    }

    pub(super) fn finish(mut self) -> Result<(), String> {
        // Closing its input tells ffmpeg the film is over.
        if let Some(mut stdin) = self.stdin.take() {
            let _ = stdin.flush();
        }
        match self.wait()? {
            None => Ok(()),
            Some(why) => Err(why),
        }
    }
}
