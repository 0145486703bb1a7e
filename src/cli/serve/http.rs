//! The server's answers (a request → the page's embedded files, a rendered frame, the exposure sheet,
//! the status or its event stream). HTTP itself is tiny_http's: requests are parsed there, malformed
//! ones answered there, and nothing here reads a path of the disk — a request names one of a fixed set
//! of routes or is not found, so `/../`, `%2e%2e` and absolute paths have nothing to reach. A request
//! whose `Host` is not an address of this server is refused (DNS rebinding).

use super::cache::Frames;
use super::hit::{Hit, hit};
use super::live::{Live, State};
use inbetween::batch::Look;
use inbetween::export::{self, Format, FrameKey, PngCompression, Settings};
use inbetween::model::Sheet;
use inbetween::paint::{self, Pass};
use std::io::{Cursor, Write};
use std::net::IpAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;
use tiny_http::{Header, Method, Request, Response, StatusCode};

/// The page, embedded in the binary: (route, file, content type).
const ASSETS: &[(&str, &str, &str)] = &[
    ("/", include_str!("page/index.html"), "text/html; charset=utf-8"),
    ("/app.js", include_str!("page/app.js"), "text/javascript; charset=utf-8"),
    ("/app.css", include_str!("page/app.css"), "text/css; charset=utf-8"),
];

/// What the page may load: only this server's own files, frames as blobs.
const POLICY: &str = "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; \
    media-src 'self'; connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

/// The smallest `scale` a frame is drawn at.
const MIN_SCALE: f64 = 0.01;

/// The most event streams open at once (each holds a thread).
const MAX_STREAMS: usize = 64;

/// What a click's stroke or fill is shown with besides the page (the language server: in the editor).
pub type Reveal = Box<dyn Fn(&Hit) + Send + Sync>;

/// What every request thread shares.
pub struct Server {
    pub live: Arc<Live>,
    pub frames: Frames,
    /// The port served, which a `Host` must name.
    pub port: u16,
    /// Event streams open now.
    pub streams: AtomicUsize,
    pub reveal: Option<Reveal>,
}

type Answer = Response<Cursor<Vec<u8>>>;

/// `answer` with a header more (the names and values here are ASCII without line breaks, which
/// tiny_http always takes).
fn with(answer: Answer, name: &str, value: &str) -> Answer {
    match Header::from_bytes(name.as_bytes(), value.as_bytes()) {
        Ok(header) => answer.with_header(header),
        Err(()) => answer,
    }
}

fn answer(status: u16, content_type: &str, body: Vec<u8>) -> Answer {
    let answer = Response::from_data(body).with_status_code(StatusCode(status));
    let answer = with(answer, "Content-Type", content_type);
    let answer = with(answer, "Cache-Control", "no-store");
    with(answer, "X-Content-Type-Options", "nosniff")
}

fn text(status: u16, message: &str) -> Answer {
    answer(status, "text/plain; charset=utf-8", format!("{message}\n").into_bytes())
}

/// Whether `host` (a `Host` header) names this server: an IP address or `localhost`, with its port.
/// A name that is not an address could be anyone's, pointed at this machine (DNS rebinding).
pub fn host_allowed(host: &str, port: u16) -> bool {
    let (name, given) = match host.strip_prefix('[') {
        // `[::1]:8000`: an IPv6 address in brackets.
        Some(rest) => match rest.split_once(']') {
            Some((address, "")) => (address, None),
            Some((address, tail)) => match tail.strip_prefix(':') {
                Some(p) => (address, Some(p)),
                None => return false,
            },
            None => return false,
        },
        None => match host.split_once(':') {
            Some((name, p)) => (name, Some(p)),
            None => (host, None),
        },
    };
    let port_ok = match given {
        Some(p) => p.parse::<u16>() == Ok(port),
        None => port == 80,
    };
    port_ok && (name.eq_ignore_ascii_case("localhost") || name.parse::<IpAddr>().is_ok())
}

impl Server {
    /// Answers one request; a client gone before its answer is written is no error of the server's.
    pub fn handle(&self, request: Request) {
        let answer = match self.route(&request) {
            Route::Answer(answer) => answer,
            Route::Events => return self.events(request),
        };
        let _ = request.respond(answer);
    }

    fn route(&self, request: &Request) -> Route {
        if !matches!(request.method(), Method::Get | Method::Head) {
            return Route::Answer(text(405, "only GET and HEAD"));
        }
        let host = request.headers().iter().find(|h| h.field.equiv("Host"));
        if !host.is_some_and(|h| host_allowed(h.value.as_str(), self.port)) {
            return Route::Answer(text(403, "refused: the Host is not an address of this server"));
        }
        let url = request.url();
        let (path, query) = url.split_once('?').unwrap_or((url, ""));
        if let Some((_, file, kind)) = ASSETS.iter().find(|(route, _, _)| *route == path) {
            let page = answer(200, kind, file.as_bytes().to_vec());
            return Route::Answer(with(page, "Content-Security-Policy", POLICY));
        }
        let json = |body: &str| answer(200, "application/json", body.as_bytes().to_vec());
        Route::Answer(match path {
            "/events" => return Route::Events,
            "/status.json" => json(&self.live.now().status),
            "/sheet.json" => json(&self.live.now().xsheet),
            "/stats.json" => json(&serde_json::to_string(&self.frames.stats()).unwrap_or_default()),
            "/hit.json" => self.hit(query),
            "/sound.wav" => self.sound(),
            _ => match path.strip_prefix("/frame/").and_then(|f| f.strip_suffix(".png")) {
                Some(number) => self.frame(number, query),
                None => text(404, "not found"),
            },
        })
    }

    /// Frame `number` as `render` writes it (PNG, fast), with the look the query asks for:
    /// `transparent=1`, `skeletons=1`, `pass=lines` or `pass=surfaces`, and `scale=S` (below 1: drawn
    /// at that size, as a camera that much farther would draw it); or, with `onion=K` (1 to 10), the
    /// INBETWEEN display of the frames `K` steps of `every=N` (default 1) either side of it, whole.
    fn frame(&self, number: &str, query: &str) -> Answer {
        let Some(number) = number
            .parse::<u32>()
            .ok()
            .filter(|_| number.bytes().all(|b| b.is_ascii_digit()))
        else {
            return text(404, "not found");
        };
        let (state, sheet) = match self.sheet_with(number) {
            Ok(found) => found,
            Err(answer) => return answer,
        };
        let mut look = Look::default();
        let (mut onion, mut every, mut scale) = (0u32, 1u32, 1.0f64);
        for pair in query.split('&') {
            match pair.split_once('=').unwrap_or((pair, "")) {
                ("onion", v) => match v.parse::<u32>() {
                    Ok(k) if k <= 10 => onion = k,
                    _ => return text(400, &format!("`onion={v}`: the frames either side, 0 to 10")),
                },
                ("every", v) => match v.parse::<u32>() {
                    Ok(n) if (1..=1000).contains(&n) => every = n,
                    _ => return text(400, &format!("`every={v}`: a step of 1 to 1000 frames")),
                },
                ("scale", v) => match v.parse::<f64>() {
                    Ok(s) if (MIN_SCALE..=1.0).contains(&s) => scale = s,
                    _ => return text(400, &format!("`scale={v}`: the size to draw at, {MIN_SCALE} to 1")),
                },
                ("transparent", v) => look.transparent = v == "1",
                ("skeletons", v) => look.show_skeletons = v == "1",
                ("pass", v) => match Pass::WORDS.iter().find(|(word, _, _)| *word == v) {
                    Some((_, pass, _)) => look.pass = *pass,
                    None => return text(400, &format!("no pass `{v}`")),
                },
                _ => {}
            }
        }
        if onion > 0 {
            return self.onion(&sheet, number, onion, every, state.sheet_version);
        }
        let mut still = look.still(&sheet, number, Format::Png, Settings::default());
        if scale < 1.0 {
            still = still.scaled(&sheet, scale);
        }
        let drawn = self.frames.get(still.key, || {
            let mut bytes = Vec::new();
            still.draw(&sheet, &mut bytes)?;
            Ok(bytes)
        });
        picture(drawn, still.key, state.sheet_version, &format!("frame {number}"))
    }

    /// The film's sound, every `sound` mixed, as `render --sound` writes it (16-bit stereo WAV), for
    /// the page to play with the frames.
    fn sound(&self) -> Answer {
        let Some(sheet) = self.live.now().sheet else {
            return text(503, "the scene has errors: no sound to play yet");
        };
        if sheet.sound.is_none() {
            return text(404, "the film has no sound");
        }
        let mut wav = Vec::new();
        let range = export::frame_samples(&sheet.film, 0, sheet.film.frames);
        match export::write_wav_to(&mut wav, &sheet, range) {
            Ok(()) => answer(200, "audio/wav", wav),
            Err(e) => text(500, &format!("cannot mix the sound: {e}")),
        }
    }

    /// The state now and its sheet, if it has frame `number`; else the answer that says why not.
    fn sheet_with(&self, number: u32) -> Result<(State, Arc<Sheet>), Answer> {
        let state = self.live.now();
        let Some(sheet) = state.sheet.clone() else {
            return Err(text(503, "the scene has errors: no frame to show yet"));
        };
        if number >= sheet.film.frames {
            return Err(text(
                404,
                &format!("the film has frames 0 to {}", sheet.film.frames.saturating_sub(1)),
            ));
        }
        Ok((state, sheet))
    }

    /// `/hit.json?frame=N&x=X&y=Y`: what frame `N` shows at the point (frame pixels) — the stroke or
    /// fill painted there, its cel, drawing and source — or `null`; shown in the editor too when the
    /// language server serves the page.
    fn hit(&self, query: &str) -> Answer {
        let (mut number, mut x, mut y) = (None, None, None);
        for pair in query.split('&') {
            match pair.split_once('=').unwrap_or((pair, "")) {
                ("frame", v) => number = v.parse::<u32>().ok(),
                ("x", v) => x = v.parse::<f64>().ok().filter(|v| v.is_finite()),
                ("y", v) => y = v.parse::<f64>().ok().filter(|v| v.is_finite()),
                _ => {}
            }
        }
        let (Some(number), Some(x), Some(y)) = (number, x, y) else {
            return text(
                400,
                "`/hit.json` takes `frame=N&x=X&y=Y`: a frame and a point in its pixels",
            );
        };
        let (state, sheet) = match self.sheet_with(number) {
            Ok(found) => found,
            Err(answer) => return answer,
        };
        let found = hit(&sheet, &state.sources, number, glam::DVec2::new(x, y));
        if let (Some(found), Some(reveal)) = (&found, &self.reveal) {
            reveal(found);
        }
        answer(200, "application/json", serde_json::to_vec(&found).unwrap_or_default())
    }

    /// The INBETWEEN display around frame `number`: the frames `count` steps of `every` either side
    /// (those inside the film) and it, drawn by `paint::onion` at the film's size, cached by its key.
    fn onion(&self, sheet: &Sheet, number: u32, count: u32, every: u32, version: u64) -> Answer {
        let frames = onion_frames(number, count, every, sheet.film.frames);
        let key = export::onion_key(sheet, &frames);
        let drawn = self.frames.get(key, || {
            let options = paint::OnionOptions {
                frames: frames.clone(),
                cels: None,
                skeletons_only: false,
                boundaries: false,
                offset: glam::DVec2::ZERO,
                trails: false,
            };
            let mut bytes = Vec::new();
            export::encode_png_rgb(&paint::onion(sheet, &options), PngCompression::Fast, &mut bytes)
                .map_err(|e| e.to_string())?;
            Ok(bytes)
        });
        picture(drawn, key, version, &format!("the onion sheet of frame {number}"))
    }

    /// The status as server-sent events: now, then after every check (`status`) and every frame the
    /// editor cues (`seek`, `{"frame":N}`), with a comment every 10 s so a
    /// page gone is noticed. The event stream's head is written here (tiny_http would buffer a body of
    /// unknown length in chunks of 8 KiB, and events must go out as they happen).
    fn events(&self, request: Request) {
        if self.streams.fetch_add(1, Ordering::SeqCst) >= MAX_STREAMS {
            self.streams.fetch_sub(1, Ordering::SeqCst);
            let _ = request.respond(text(503, "too many pages open"));
            return;
        }
        let mut out = request.into_writer();
        let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n\
            X-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n";
        let mut state = self.live.now();
        let mut sent =
            write!(out, "{head}retry: 500\n\nevent: status\ndata: {}\n\n", state.status).and_then(|()| out.flush());
        while sent.is_ok() && !self.live.stop.load(Ordering::Relaxed) {
            sent = match self.live.wait(&state, Duration::from_secs(10)) {
                Some(now) => {
                    let mut events = String::new();
                    if now.version > state.version {
                        events += &format!("event: status\ndata: {}\n\n", now.status);
                    }
                    if now.cue.0 > state.cue.0 {
                        events += &format!("event: seek\ndata: {{\"frame\":{}}}\n\n", now.cue.1);
                    }
                    state = now;
                    out.write_all(events.as_bytes())
                }
                None => out.write_all(b": still here\n\n"),
            }
            .and_then(|()| out.flush());
        }
        self.streams.fetch_sub(1, Ordering::SeqCst);
    }
}

enum Route {
    Answer(Answer),
    Events,
}

/// A drawn PNG as answered, with its key and the version of the sheet it was drawn from; or why it
/// could not be drawn (`what`: which picture).
fn picture(drawn: Result<Arc<Vec<u8>>, String>, key: FrameKey, version: u64, what: &str) -> Answer {
    match drawn {
        Ok(bytes) => {
            let png = with(
                answer(200, "image/png", bytes.to_vec()),
                "X-Frame-Key",
                &key.to_string(),
            );
            with(png, "X-Sheet-Version", &version.to_string())
        }
        Err(e) => text(500, &format!("cannot draw {what}: {e}")),
    }
}

/// The frames of an onion view of frame `number`: `count` steps of `every` either side, inside a film
/// of `frames` frames, ascending.
pub fn onion_frames(number: u32, count: u32, every: u32, frames: u32) -> Vec<u32> {
    let span = i64::from(count) * i64::from(every);
    (-span..=span)
        .step_by(every as usize)
        .map(|d| i64::from(number) + d)
        .filter(|&f| f >= 0 && f < i64::from(frames))
        .map(|f| f as u32)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::host_allowed;

    #[test]
    fn hosts_that_name_this_server() {
        for host in [
            "127.0.0.1:8000",
            "localhost:8000",
            "LOCALHOST:8000",
            "[::1]:8000",
            "192.168.1.5:8000",
        ] {
            assert!(host_allowed(host, 8000), "{host}");
        }
        for host in [
            "evil.example:8000",
            "127.0.0.1:8001",
            "127.0.0.1",
            "localhost.evil.example:8000",
            "",
            ":8000",
            "[::1]",
            "::1",
            "[::1]x",
        ] {
            assert!(!host_allowed(host, 8000), "{host}");
        }
        assert!(host_allowed("127.0.0.1", 80));
        assert!(host_allowed("[::1]", 80));
    }
}
