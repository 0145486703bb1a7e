//! `inbetween serve` driven over HTTP: its URL and port, a taken port, the Host check and paths that
//! name the disk, malformed requests and clients that go away, frames byte for byte as `render` writes
//! them, the exposure sheet, edits (events, frames drawn again only where their key changed, two pages
//! following), diagnostics as `check` words them, Ctrl-C; then the page in a real browser
//! (`scripts/browser_test.py`, where Chromium, its driver and Selenium are installed).

use serde_json::json;
use std::collections::BTreeSet;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{Shutdown, TcpListener, TcpStream};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_inbetween"))
}

/// Frames 0..24: a key with a law, a hold, a key after it, and a sequence played twice.
const SCENE: &str = "film \"t\" {\n  size 64 x 48\n  rate 12\n  frames 24\n  background #f6f1e7\n}\n\
    drawing a {\n  stroke (8, 8) (40, 30) width 3 color #102030\n}\n\
    drawing b {\n  stroke (20, 8) (56, 40) width 3 color #102030\n}\n\
    sequence bob length 4 {\n  key 0 a\n  key 2 b\n}\n\
    cel c {\n  key 0 a ease-in\n  key 6 b\n  hold 4\n  key 14 a\n  play bob at 16 times 2\n}\n";

/// A server on a free port, killed when dropped.
struct Served {
    child: Child,
    port: u16,
    url: String,
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn serve_in(dir: &Path, extra: &[&str]) -> Served {
    let mut child = bin()
        .current_dir(dir)
        .args(["serve", "scene.dope", "--port", "0", "--quiet"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start inbetween serve");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let url = line.trim().to_string();
    let port = url
        .strip_prefix("http://127.0.0.1:")
        .and_then(|rest| rest.strip_suffix('/'))
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("not the URL of a port: {url:?}"));
    Served { child, port, url }
}

fn project(text: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("scene.dope"), text).unwrap();
    dir
}

/// An answer: status, head (lower-case), body.
struct Answer {
    status: u16,
    head: String,
    body: Vec<u8>,
}

impl Answer {
    fn header(&self, name: &str) -> Option<&str> {
        self.head.lines().find_map(|l| {
            let (n, v) = l.split_once(':')?;
            n.trim().eq_ignore_ascii_case(name).then(|| v.trim())
        })
    }

    fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }
}

/// Sends `request` as it is and reads the answer to the end (every request closes its connection).
fn raw(port: u16, request: &[u8]) -> Answer {
    let mut stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    stream.write_all(request).unwrap();
    // To the end of the body its `Content-Length` gives (a connection kept alive stays open), or of
    // the connection.
    let mut bytes = Vec::new();
    let mut buffer = [0; 1 << 16];
    loop {
        let split = bytes.windows(4).position(|w| w == b"\r\n\r\n").unwrap_or(bytes.len());
        let answer = Answer {
            status: 0,
            head: String::from_utf8_lossy(&bytes[..split]).into_owned(),
            body: bytes.get(split + 4..).unwrap_or_default().to_vec(),
        };
        let length = answer.header("content-length").and_then(|l| l.parse::<usize>().ok());
        let read = match length {
            Some(length) if answer.body.len() >= length => 0,
            _ => stream.read(&mut buffer).unwrap_or(0),
        };
        if read == 0 {
            let status = answer
                .head
                .split_whitespace()
                .nth(1)
                .and_then(|s| s.parse().ok())
                .unwrap_or(0);
            // tiny_http sends a body of 32 KiB or more in chunks.
            let body = if answer.header("transfer-encoding") == Some("chunked") {
                unchunk(&answer.body)
            } else {
                answer.body
            };
            return Answer { status, body, ..answer };
        }
        bytes.extend_from_slice(&buffer[..read]);
    }
}

/// A chunked body's bytes.
fn unchunk(mut body: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    while let Some(end) = body.windows(2).position(|w| w == b"\r\n") {
        let size = std::str::from_utf8(&body[..end]).unwrap().split(';').next().unwrap();
        let size = usize::from_str_radix(size.trim(), 16).unwrap();
        if size == 0 {
            break;
        }
        out.extend_from_slice(&body[end + 2..end + 2 + size]);
        body = &body[end + 2 + size + 2..];
    }
    out
}

fn get_as(port: u16, path: &str, host: &str) -> Answer {
    raw(
        port,
        format!("GET {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n").as_bytes(),
    )
}

fn get(port: u16, path: &str) -> Answer {
    get_as(port, path, &format!("127.0.0.1:{port}"))
}

/// An event stream: each `status` event's JSON.
struct Events {
    lines: BufReader<TcpStream>,
}

impl Events {
    fn open(port: u16) -> Events {
        Events::open_path(port, "/events")
    }

    fn open_path(port: u16, path: &str) -> Events {
        let mut stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
        stream.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
        write!(stream, "GET {path} HTTP/1.1\r\nHost: localhost:{port}\r\n\r\n").unwrap();
        let mut lines = BufReader::new(stream);
        let mut line = String::new();
        lines.read_line(&mut line).unwrap();
        assert!(line.starts_with("HTTP/1.1 200"), "{line}");
        Events { lines }
    }

    /// The next status, within 30 s (comments that keep the stream open are skipped).
    fn next(&mut self) -> serde_json::Value {
        loop {
            let (event, data) = self.next_event();
            if event == "status" {
                return data;
            }
        }
    }

    /// The next event, within 30 s: its name and its data.
    fn next_event(&mut self) -> (String, serde_json::Value) {
        let deadline = Instant::now() + Duration::from_secs(30);
        let mut line = String::new();
        let mut event = String::new();
        loop {
            assert!(Instant::now() < deadline, "no event in 30 s");
            line.clear();
            assert!(self.lines.read_line(&mut line).unwrap() > 0, "the event stream ended");
            if let Some(name) = line.strip_prefix("event: ") {
                event = name.trim().to_string();
            } else if let Some(data) = line.strip_prefix("data: ") {
                return (event, serde_json::from_str(data).unwrap());
            }
        }
    }
}

fn stats(port: u16) -> serde_json::Value {
    serde_json::from_slice(&get(port, "/stats.json").body).unwrap()
}

/// Frame `n` as `render` writes it (with `extra` options).
fn rendered(dir: &Path, n: u32, extra: &[&str]) -> Vec<u8> {
    let out = dir.join(format!("rendered_{n}.png"));
    let o = bin()
        .current_dir(dir)
        .args(["render", "scene.dope", "--frames", &n.to_string(), "-o"])
        .arg(&out)
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(&out).unwrap();
    std::fs::remove_file(&out).unwrap();
    bytes
}

fn key(dir: &Path, n: u32) -> String {
    let o = bin()
        .current_dir(dir)
        .args(["eval", "scene.dope", "--key", "--frame", &n.to_string()])
        .output()
        .unwrap();
    assert!(o.status.success());
    String::from_utf8(o.stdout).unwrap().trim().to_string()
}

#[test]
fn it_prints_its_url_and_port_0_picks_a_free_one() {
    let dir = project(SCENE);
    let served = serve_in(dir.path(), &[]);
    assert_ne!(served.port, 0);
    assert_eq!(served.url, format!("http://127.0.0.1:{}/", served.port));
    let page = get(served.port, "/");
    assert_eq!(page.status, 200);
    assert!(page.text().contains(r#"<canvas id="frame""#), "{}", page.text());
    assert!(page.header("content-security-policy").is_some());
    for (asset, kind) in [("/app.js", "text/javascript"), ("/app.css", "text/css")] {
        let a = get(served.port, asset);
        assert_eq!(a.status, 200, "{asset}");
        assert!(a.header("content-type").unwrap().starts_with(kind), "{asset}");
    }
    let status: serde_json::Value = serde_json::from_slice(&get(served.port, "/status.json").body).unwrap();
    assert_eq!(status["film"]["frames"], 24);
    assert_eq!(status["film"]["width"], 64);
    assert_eq!(status["errors"], 0);
}

#[test]
fn a_taken_port_is_a_clear_error() {
    let dir = project(SCENE);
    let taken = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    let o = bin()
        .current_dir(dir.path())
        .args(["serve", "scene.dope", "--port", &port])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "error: cannot listen on 127.0.0.1:{port}: port {port} is taken"
        )),
        "{stderr}"
    );
    assert!(stderr.contains("--port 0"), "{stderr}");
    assert!(o.stdout.is_empty());
}

#[test]
fn a_scene_that_cannot_be_read_is_bad_usage() {
    let dir = tempfile::tempdir().unwrap();
    let o = bin()
        .current_dir(dir.path())
        .args(["serve", "missing.dope", "--port", "0"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read `missing.dope`"));
}

#[test]
fn no_path_of_the_disk_can_be_asked_for() {
    let dir = project(SCENE);
    std::fs::create_dir(dir.path().join("in")).unwrap();
    std::fs::rename(dir.path().join("scene.dope"), dir.path().join("in/scene.dope")).unwrap();
    std::fs::write(dir.path().join("secret.txt"), "the secret words").unwrap();
    let served = serve_in(&dir.path().join("in"), &[]);
    let secret = dir.path().join("secret.txt").display().to_string();
    for path in [
        "/../secret.txt",
        "/../../secret.txt",
        "/%2e%2e/secret.txt",
        "/%2E%2E%2Fsecret.txt",
        "/..%2fsecret.txt",
        "/frame/../../secret.txt",
        "/frame/%2e%2e%2f%2e%2e%2fsecret.txt",
        "/frame/..%2f..%2fsecret.png",
        "//etc/passwd",
        "/etc/passwd",
        &format!("/{secret}"),
        &secret,
        "/scene.dope",
        "/in/scene.dope",
        "/app.js/../../secret.txt",
        "/frame/1.png/../../../secret.txt",
        "http://127.0.0.1/../secret.txt",
        "C:\\Windows\\win.ini",
        "*",
    ] {
        let a = get(served.port, path);
        assert!(matches!(a.status, 400 | 403 | 404), "{path}: {} {}", a.status, a.text());
        assert!(
            !a.text().contains("the secret words") && !a.text().contains("root:"),
            "{path}"
        );
        assert!(!a.text().contains("film \"t\""), "{path}: the scene's text");
    }
}

#[test]
fn a_request_for_another_host_is_refused() {
    let dir = project(SCENE);
    let served = serve_in(dir.path(), &[]);
    let port = served.port;
    for host in [
        format!("evil.example:{port}"),
        format!("localhost.evil.example:{port}"),
        format!("127.0.0.1:{}", port.wrapping_add(1)),
        "127.0.0.1".to_string(),
        String::new(),
    ] {
        for path in ["/", "/frame/0.png", "/events", "/sheet.json"] {
            let a = get_as(port, path, &host);
            assert!(matches!(a.status, 400 | 403), "{host} {path}: {}", a.status);
            assert!(!a.text().contains("<canvas") && a.header("content-type") != Some("image/png"));
        }
    }
    // No Host at all.
    let a = raw(port, b"GET / HTTP/1.0\r\n\r\n");
    assert!(matches!(a.status, 400 | 403), "{}", a.status);
    for host in [
        format!("localhost:{port}"),
        format!("[::1]:{port}"),
        format!("127.0.0.1:{port}"),
    ] {
        assert_eq!(get_as(port, "/", &host).status, 200, "{host}");
    }
    assert_eq!(
        raw(
            port,
            format!("POST / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Length: 0\r\n\r\n").as_bytes()
        )
        .status,
        405
    );
}

#[test]
fn malformed_requests_and_clients_that_go_away_never_stop_it() {
    let dir = project(SCENE);
    let served = serve_in(dir.path(), &[]);
    let port = served.port;
    let garbage: [&[u8]; 7] = [
        b"\x00\x01\x02\xff\xfe garbage\r\n\r\n",
        b"GET\r\n\r\n",
        b"GET / HTTP/9.9\r\nHost: x\r\n\r\n",
        b"GET / HTTP/1.1\r\nno colon here\r\n\r\n",
        b"GET /frame/3.png HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: -5\r\n\r\n",
        b"GET / HTTP/1.1\r\nHost: \xff\xfe\r\n\r\n",
        b"GET /\xff\xfe HTTP/1.1\r\n\r\n",
    ];
    for bytes in garbage {
        raw(port, bytes);
    }
    let long = format!(
        "GET /{} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n",
        "a".repeat(200_000)
    );
    raw(port, long.as_bytes());
    // Half a request, then gone; a frame asked for and the connection closed before the answer; an
    // event stream closed.
    for request in [
        "GET /frame/5.png HTT",
        "GET /frame/6.png HTTP/1.1\r\nHost: localhost:PORT\r\n\r\n",
    ] {
        let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
        s.write_all(request.replace("PORT", &port.to_string()).as_bytes())
            .unwrap();
        s.shutdown(Shutdown::Both).unwrap();
    }
    for _ in 0..20 {
        let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
        write!(
            s,
            "GET /frame/7.png?skeletons=1 HTTP/1.1\r\nHost: localhost:{port}\r\n\r\n"
        )
        .unwrap();
        let _ = s.read(&mut [0; 10]);
        drop(s);
    }
    drop(Events::open(port));
    std::thread::sleep(Duration::from_millis(200));
    let a = get(port, "/frame/5.png");
    assert_eq!(a.status, 200);
    assert_eq!(&a.body[1..4], b"PNG");
    assert_eq!(get(port, "/frame/24.png").status, 404);
    assert_eq!(get(port, "/frame/-1.png").status, 404);
    assert_eq!(get(port, "/frame/+1.png").status, 404);
    assert_eq!(get(port, "/frame/99999999999999999999.png").status, 404);
    assert_eq!(get(port, "/frame/1.png?pass=nonsense").status, 400);
}

/// Connections accepted together each get a thread at once: tiny_http's pool (vendored, patched:
/// `vendor/tiny_http/PATCHED.md`) used to queue a second connection for the thread woken for the
/// first, which then kept that thread as long as its connection lived, so a request on the second
/// was not read until some other connection closed (the page saw a frame request hang). Bursts of
/// twelve connections, kept open, each sending one request: every one is answered.
#[test]
fn a_burst_of_connections_is_answered_at_once() {
    let dir = project(SCENE);
    let served = serve_in(dir.path(), &[]);
    let port = served.port;
    let request = format!("GET /status.json HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n");
    let mut unanswered = Vec::new();
    for burst in 0..40 {
        let mut streams: Vec<TcpStream> = (0..12)
            .map(|_| TcpStream::connect(("127.0.0.1", port)).unwrap())
            .collect();
        for stream in &mut streams {
            stream.write_all(request.as_bytes()).unwrap();
        }
        for (i, stream) in streams.iter_mut().enumerate() {
            stream.set_read_timeout(Some(Duration::from_secs(3))).unwrap();
            let mut head = [0; 12];
            if stream.read_exact(&mut head).is_err() || &head != b"HTTP/1.1 200" {
                unanswered.push((burst, i));
            }
        }
    }
    assert!(
        unanswered.is_empty(),
        "(burst, connection) not answered within 3 s: {unanswered:?}"
    );
}

#[test]
fn a_frame_is_the_png_render_writes_keyed_as_render_keys_it() {
    let dir = project(SCENE);
    let served = serve_in(dir.path(), &[]);
    for n in [0, 8, 15, 23] {
        let a = get(served.port, &format!("/frame/{n}.png"));
        assert_eq!(a.status, 200);
        assert_eq!(a.header("content-type"), Some("image/png"));
        assert!(
            a.body == rendered(dir.path(), n, &[]),
            "frame {n} differs from render's"
        );
        assert_eq!(a.header("x-frame-key"), Some(key(dir.path(), n).as_str()), "frame {n}");
    }
    let a = get(served.port, "/frame/3.png?transparent=1");
    assert!(a.body == rendered(dir.path(), 3, &["--transparent"]));
    let a = get(served.port, "/frame/3.png?pass=lines&skeletons=1");
    assert!(a.body == rendered(dir.path(), 3, &["--pass", "lines", "--show-skeletons"]));
}

/// `?onion=K&every=N`: the INBETWEEN display of the frames K steps of N either side, the picture
/// `inbetween onion` draws of those frames; a bad count or step is refused.
#[test]
fn a_frame_shown_smaller_is_drawn_at_that_size_as_a_smaller_film_renders() {
    let dir = project(SCENE);
    let served = serve_in(dir.path(), &[]);
    // The scene at half its size: every coordinate and width halved.
    let half = SCENE
        .replace("size 64 x 48", "size 32 x 24")
        .replace("(8, 8) (40, 30) width 3", "(4, 4) (20, 15) width 1.5")
        .replace("(20, 8) (56, 40) width 3", "(10, 4) (28, 20) width 1.5");
    let small = project(&half);
    for n in [0, 3, 8, 17] {
        let answer = get(served.port, &format!("/frame/{n}.png?scale=0.5"));
        assert_eq!(answer.status, 200, "{}", answer.text());
        assert_eq!(answer.body, rendered(small.path(), n, &[]), "frame {n} at half size");
        let whole = get(served.port, &format!("/frame/{n}.png?scale=1"));
        assert_eq!(whole.body, rendered(dir.path(), n, &[]), "frame {n} at 1:1");
        assert_ne!(answer.header("x-frame-key"), whole.header("x-frame-key"));
    }
    for bad in ["0", "1.5", "-1", "nan", "x"] {
        let answer = get(served.port, &format!("/frame/3.png?scale={bad}"));
        assert_eq!(answer.status, 400, "scale={bad}: {}", answer.text());
    }
}

/// A 16-bit mono WAV file of `samples` at `rate`.
fn wav(samples: &[i16], rate: u32) -> Vec<u8> {
    let data = (samples.len() * 2) as u32;
    let mut out = Vec::new();
    out.extend_from_slice(b"RIFF");
    out.extend_from_slice(&(36 + data).to_le_bytes());
    out.extend_from_slice(b"WAVEfmt ");
    for (v, width) in [(16u32, 4), (1, 2), (1, 2), (rate, 4), (rate * 2, 4), (2, 2), (16, 2)] {
        out.extend_from_slice(&v.to_le_bytes()[..width]);
    }
    out.extend_from_slice(b"data");
    out.extend_from_slice(&data.to_le_bytes());
    samples.iter().for_each(|s| out.extend_from_slice(&s.to_le_bytes()));
    out
}

#[test]
fn the_sound_is_served_as_render_mixes_it_with_a_dialogue_column() {
    let scene = "film \"s\" {\n  size 40 x 30\n  rate 12\n  frames 20\n}\n\
        drawing m_a {\n  stroke (5, 5) (20, 20)\n}\ndrawing m_rest {\n  stroke (5, 5) (20, 5)\n}\n\
        sound line from \"line.wav\" at 3\n\
        cel mouth {\n  lipsync \"line.dat\" at 2 { AI m_a  rest m_rest }\n}\n";
    let dir = project(scene);
    let tone: Vec<i16> = (0..24_000)
        .map(|i| ((i as f64 * 0.05).sin() * 12_000.0) as i16)
        .collect();
    std::fs::write(dir.path().join("line.wav"), wav(&tone, 48_000)).unwrap();
    std::fs::write(dir.path().join("line.dat"), "MohoSwitch1\n1 rest\n4 AI\n9 rest\n").unwrap();
    let served = serve_in(dir.path(), &[]);
    let status: serde_json::Value = serde_json::from_slice(&get(served.port, "/status.json").body).unwrap();
    assert_eq!(status["film"]["sound"], true, "{status}");
    let sound = get(served.port, "/sound.wav");
    assert_eq!(sound.status, 200, "{}", sound.text());
    assert_eq!(sound.header("content-type"), Some("audio/wav"));
    let o = bin()
        .current_dir(dir.path())
        .args([
            "render",
            "scene.dope",
            "-o",
            "f_#.png",
            "--frames",
            "0",
            "--sound",
            "mix.wav",
            "-q",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        sound.body == std::fs::read(dir.path().join("mix.wav")).unwrap(),
        "not the mix render writes"
    );
    let sheet: serde_json::Value = serde_json::from_slice(&get(served.port, "/sheet.json").body).unwrap();
    let dialogue = &sheet["dialogue"];
    assert_eq!(
        dialogue["sounds"],
        json!([{"name": "line", "start": 3, "end": 9}]),
        "{dialogue}"
    );
    let peaks = dialogue["peaks"].as_array().unwrap();
    assert_eq!(peaks.len(), 20);
    let loud = |f: usize| peaks[f].as_f64().unwrap();
    assert!(
        loud(2) == 0.0 && loud(9) == 0.0 && (loud(3) - 12_000.0 / 32_768.0).abs() < 0.01,
        "{peaks:?}"
    );
    assert_eq!(
        sheet["phonemes"],
        json!([{"cel": "mouth", "marks": [[2, "rest"], [5, "AI"], [10, "rest"]]}])
    );
    drop(served);
    let quiet = project(SCENE);
    let served = serve_in(quiet.path(), &[]);
    assert_eq!(get(served.port, "/sound.wav").status, 404);
    let status: serde_json::Value = serde_json::from_slice(&get(served.port, "/status.json").body).unwrap();
    assert_eq!(status["film"]["sound"], false);
}

#[test]
fn the_onion_view_is_the_inbetween_display_of_the_frames_around() {
    let dir = project(SCENE);
    let served = serve_in(dir.path(), &[]);
    let a = get(served.port, "/frame/8.png?onion=2&every=2");
    assert_eq!(a.status, 200, "{}", a.text());
    assert_ne!(a.header("x-frame-key"), Some(key(dir.path(), 8).as_str()));
    let out = dir.path().join("onion.png");
    let o = bin()
        .current_dir(dir.path())
        .args(["onion", "scene.dope", "--frames", "4,6,8,10,12", "-q", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let shown = image::load_from_memory(&a.body).unwrap().to_rgb8();
    let drawn = image::open(&out).unwrap().to_rgb8();
    assert_eq!(shown.dimensions(), drawn.dimensions());
    assert!(shown == drawn, "the onion view is the onion sheet of frames 4..12 by 2");
    // At the film's start only the frames inside it are drawn.
    let a = get(served.port, "/frame/0.png?onion=1&every=3");
    assert_eq!(a.status, 200);
    for bad in ["onion=11", "onion=x", "onion=1&every=0"] {
        let a = get(served.port, &format!("/frame/3.png?{bad}"));
        assert_eq!(a.status, 400, "{bad}: {}", a.text());
    }
}

#[test]
fn the_exposure_sheet_shows_keys_holds_and_plays() {
    let dir = project(SCENE);
    let served = serve_in(dir.path(), &[]);
    let sheet: serde_json::Value = serde_json::from_slice(&get(served.port, "/sheet.json").body).unwrap();
    assert_eq!(
        (sheet["frames"].as_u64(), sheet["rate"].as_f64()),
        (Some(24), Some(12.0))
    );
    let cel = &sheet["cels"][0];
    assert_eq!(cel["name"], "c");
    let runs: Vec<String> = cel["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let mut s = format!(
                "{}..{} {} {}",
                r["start"],
                r["end"],
                r["kind"].as_str().unwrap(),
                r["drawing"].as_str().unwrap()
            );
            for field in ["to", "law", "play"] {
                if let Some(v) = r[field].as_str() {
                    s.push_str(&format!(" {field}={v}"));
                }
            }
            s
        })
        .collect();
    assert_eq!(
        runs,
        [
            "0..1 key a law=ease-in",
            "1..6 tween a to=b law=ease-in",
            "6..7 key b law=hold",
            "7..10 hold b",
            "10..11 hold b law=linear",
            "11..14 tween b to=a law=linear",
            "14..15 key a law=linear",
            "15..16 tween a to=a law=linear",
            "16..17 key a law=linear play=bob",
            "17..18 tween a to=b law=linear",
            "18..19 key b law=linear play=bob",
            "19..20 tween b to=a law=linear",
            "20..21 key a law=linear play=bob",
            "21..22 tween a to=b law=linear",
            "22..23 key b play=bob",
            "23..24 rest b",
        ]
    );
}

#[test]
fn an_edit_reaches_every_page_and_draws_again_only_frames_whose_key_changed() {
    let dir = project(SCENE);
    let served = serve_in(dir.path(), &[]);
    let port = served.port;
    let (mut one, mut two) = (Events::open(port), Events::open(port));
    // Event streams, a query or not, take no request thread: the frames below are still answered
    // with more streams open than the server has request threads.
    let _more: Vec<Events> = (0..8)
        .map(|n| Events::open_path(port, &format!("/events?page={n}")))
        .collect();
    let first = one.next();
    assert_eq!((first["version"].as_u64(), first["sheet"].as_u64()), (Some(1), Some(1)));
    assert_eq!(two.next()["version"], 1);
    let keys_of = |port| -> Vec<String> {
        (0..24)
            .map(|n| {
                let a = get(port, &format!("/frame/{n}.png"));
                a.header("x-frame-key").unwrap().to_string()
            })
            .collect()
    };
    let before = keys_of(port);
    let distinct: BTreeSet<&String> = before.iter().collect();
    assert_eq!(
        stats(port)["drawn"].as_u64(),
        Some(distinct.len() as u64),
        "held frames drawn once"
    );
    // Frames 11..16 move: the key at 14 shows `b` turned.
    let edited = SCENE.replace("key 14 a\n", "key 14 b rotate 20\n");
    std::fs::write(dir.path().join("scene.dope"), &edited).unwrap();
    for events in [&mut one, &mut two] {
        let next = events.next();
        assert_eq!(
            (next["version"].as_u64(), next["sheet"].as_u64()),
            (Some(2), Some(2)),
            "{next}"
        );
        assert_eq!(next["errors"], 0);
    }
    let after = keys_of(port);
    let expected: Vec<String> = (0..24).map(|n| key(dir.path(), n)).collect();
    assert_eq!(after, expected, "the keys eval gives for the edited scene");
    let new: BTreeSet<&String> = after.iter().filter(|k| !before.contains(k)).collect();
    assert!(!new.is_empty() && new.len() < 10, "{new:?}");
    let drawn = stats(port)["drawn"].as_u64().unwrap();
    assert_eq!(drawn, (distinct.len() + new.len()) as u64, "only the new keys drawn");
    assert!(get(port, "/frame/14.png").body == rendered(dir.path(), 14, &[]));
}

#[test]
fn a_broken_scene_keeps_the_last_frames_under_the_diagnostics_check_prints() {
    let dir = project(SCENE);
    let served = serve_in(dir.path(), &[]);
    let port = served.port;
    let mut events = Events::open(port);
    events.next();
    let good = get(port, "/frame/2.png").body;
    let broken = SCENE.replace("key 6 b\n", "key 6 nosuch\n");
    std::fs::write(dir.path().join("scene.dope"), &broken).unwrap();
    let status = events.next();
    assert!(status["errors"].as_u64().unwrap() >= 1, "{status}");
    let diagnostics = status["diagnostics"].as_str().unwrap();
    let check = bin()
        .current_dir(dir.path())
        .args(["check", "scene.dope"])
        .output()
        .unwrap();
    let printed = String::from_utf8_lossy(&check.stderr);
    assert!(
        printed.starts_with(diagnostics),
        "check printed:\n{printed}\nthe page has:\n{diagnostics}"
    );
    assert!(diagnostics.contains("scene.dope:"), "{diagnostics}");
    assert!(diagnostics.contains("key 6 nosuch"), "the line: {diagnostics}");
    assert!(diagnostics.contains('^'), "the caret: {diagnostics}");
    assert!(!diagnostics.contains('\u{1b}'), "no colours");
    assert_eq!(status["sheet"], 1, "the frames are the last good sheet's");
    assert!(get(port, "/frame/2.png").body == good);
    std::fs::write(dir.path().join("scene.dope"), SCENE).unwrap();
    let fixed = events.next();
    assert_eq!(
        (fixed["errors"].as_u64(), fixed["diagnostics"].as_str()),
        (Some(0), Some("")),
        "{fixed}"
    );
    assert_eq!(fixed["sheet"], 2);
}

#[test]
fn a_file_the_scene_includes_is_watched() {
    let dir = project(&SCENE.replace(
        "drawing b {\n  stroke (20, 8) (56, 40) width 3 color #102030\n}\n",
        "include \"b.dope\"\n",
    ));
    std::fs::write(
        dir.path().join("b.dope"),
        "drawing b {\n  stroke (20, 8) (56, 40) width 3 color #102030\n}\n",
    )
    .unwrap();
    let served = serve_in(dir.path(), &[]);
    let mut events = Events::open(served.port);
    assert_eq!(events.next()["errors"], 0);
    std::fs::write(
        dir.path().join("b.dope"),
        "drawing b {\n  stroke (20, 8) (50, 44) width 3 color #102030\n}\n",
    )
    .unwrap();
    assert_eq!(events.next()["sheet"], 2);
    assert_eq!(
        get(served.port, "/frame/6.png").header("x-frame-key"),
        Some(key(dir.path(), 6).as_str())
    );
}

#[test]
fn a_click_names_the_stroke_under_it_and_its_line() {
    let dir = project(SCENE);
    let served = serve_in(dir.path(), &[]);
    let hit: serde_json::Value = serde_json::from_slice(&get(served.port, "/hit.json?frame=0&x=24&y=19").body).unwrap();
    let named = (
        &hit["cel"],
        &hit["drawing"],
        &hit["kind"],
        &hit["index"],
        &hit["file"],
        &hit["line"],
        &hit["column"],
    );
    assert_eq!(
        named,
        (
            &json!("c"),
            &json!("a"),
            &json!("stroke"),
            &json!(0),
            &json!("scene.dope"),
            &json!(8),
            &json!(3)
        ),
        "{hit}"
    );
    // Frame 7 holds `b`, whose stroke is at line 11.
    let hit: serde_json::Value = serde_json::from_slice(&get(served.port, "/hit.json?frame=7&x=38&y=24").body).unwrap();
    assert_eq!((&hit["drawing"], &hit["line"]), (&json!("b"), &json!(11)), "{hit}");
    assert_eq!(get(served.port, "/hit.json?frame=0&x=60&y=4").text().trim(), "null");
    for bad in ["/hit.json", "/hit.json?frame=0&x=nan&y=1", "/hit.json?frame=x&x=1&y=1"] {
        let answer = get(served.port, bad);
        assert_eq!(answer.status, 400, "{bad}: {}", answer.text());
    }
    assert_eq!(get(served.port, "/hit.json?frame=99&x=1&y=1").status, 404);
}

#[path = "common/lsp_client.rs"]
mod lsp_client;

/// The port of a preview's URL.
fn port_of(url: &str) -> u16 {
    url.strip_prefix("http://127.0.0.1:")
        .and_then(|rest| rest.strip_suffix('/'))
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("not the URL of a port: {url:?}"))
}

#[test]
fn the_language_server_previews_the_unsaved_text_follows_the_cursor_and_shows_a_click() {
    let dir = project(SCENE);
    let path = dir.path().canonicalize().unwrap().join("scene.dope");
    let uri = format!("file://{}", path.display());
    let mut lsp = lsp_client::Server::start();
    lsp.request(
        "initialize",
        json!({"capabilities": {"window": {"showDocument": {"support": true}}}}),
    );
    lsp.notify("initialized", json!({}));
    // The editor's text, not the file's: 30 frames.
    let unsaved = SCENE.replace("frames 24", "frames 30");
    lsp.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": uri, "languageId": "dope", "version": 1, "text": unsaved}}),
    );
    let preview = json!({"command": "inbetween.preview", "arguments": [uri]});
    let url = lsp.request("workspace/executeCommand", preview.clone());
    let url = url.as_str().expect("the URL").to_string();
    let port = port_of(&url);
    assert_eq!(
        lsp.request("workspace/executeCommand", preview),
        json!(url),
        "one preview a document"
    );
    let status: serde_json::Value = serde_json::from_slice(&get(port, "/status.json").body).unwrap();
    assert_eq!(status["film"]["frames"], 30, "{status}");
    assert_eq!(get(port, "/frame/29.png").status, 200);

    // Typing reaches the page without a save.
    let mut events = Events::open(port);
    events.next();
    let typed = SCENE.replace("frames 24", "frames 36");
    lsp.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 2}, "contentChanges": [{"text": typed}]}),
    );
    assert_eq!(events.next()["film"]["frames"], 36);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), SCENE);

    // The cursor on a key, on its indentation, on a `play`: the pages seek to its frame.
    for (needle, plus, frame) in [("key 14 a", 4, 14), ("key 6 b", 0, 6), ("play bob", 2, 16)] {
        let at = typed.find(needle).unwrap() + plus;
        let line = typed[..at].matches('\n').count();
        let character = at - typed[..at].rfind('\n').map_or(0, |i| i + 1);
        let position = json!({"line": line, "character": character.saturating_sub(usize::from(plus == 0))});
        lsp.notify(
            "inbetween/cursor",
            json!({"textDocument": {"uri": uri}, "position": position}),
        );
        loop {
            let (event, data) = events.next_event();
            if event == "seek" {
                assert_eq!(data["frame"], frame, "{needle}");
                break;
            }
        }
    }

    // A click on a stroke asks the editor to show its statement, selected.
    let hit: serde_json::Value = serde_json::from_slice(&get(port, "/hit.json?frame=0&x=24&y=19").body).unwrap();
    assert_eq!(hit["line"], 8, "{hit}");
    let show = loop {
        let m = lsp.next();
        if m["method"] == "window/showDocument" {
            break m;
        }
    };
    assert_eq!(show["params"]["uri"], json!(uri), "{show}");
    assert_eq!(
        show["params"]["selection"]["start"],
        json!({"line": 7, "character": 2}),
        "{show}"
    );
    lsp.send(json!({"jsonrpc": "2.0", "id": show["id"], "result": {"success": true}}));

    // A bad argument is an error, not a crash; closing the document stops its preview.
    let id = 99;
    lsp.send(json!({"jsonrpc": "2.0", "id": id, "method": "workspace/executeCommand",
        "params": {"command": "inbetween.preview", "arguments": [42]}}));
    let answer = loop {
        let m = lsp.next();
        if m["id"] == json!(id) {
            break m;
        }
    };
    assert!(answer["error"]["message"].as_str().unwrap().contains("URI"), "{answer}");
    lsp.notify("textDocument/didClose", json!({"textDocument": {"uri": uri}}));
    let deadline = Instant::now() + Duration::from_secs(10);
    while TcpStream::connect(("127.0.0.1", port)).is_ok() {
        assert!(
            Instant::now() < deadline,
            "the preview still listens after its document closed"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    lsp.request("shutdown", json!(null));
    lsp.notify("exit", json!(null));
    assert!(lsp.child.wait().unwrap().success());
}

#[test]
fn open_runs_the_browser_named_by_browser_with_the_url() {
    let dir = project(SCENE);
    let said = dir.path().join("opened.txt");
    let script = dir.path().join("browser.sh");
    std::fs::write(
        &script,
        format!(
            "#!/bin/sh\nprintf '%s\\n' \"$@\" > '{}.part'\nmv '{0}.part' '{0}'\n",
            said.display()
        ),
    )
    .unwrap();
    let mut child = bin()
        .current_dir(dir.path())
        .args(["serve", "scene.dope", "--port", "0", "--quiet", "--open"])
        .env("BROWSER", format!("sh {} --new-window %s", script.display()))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut url = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut url)
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    while !said.exists() {
        assert!(Instant::now() < deadline, "the browser was not run");
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    assert_eq!(
        std::fs::read_to_string(&said).unwrap(),
        format!("--new-window\n{}\n", url.trim())
    );
}

/// The resident memory of process `pid`, in bytes.
fn rss(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    let kib = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse::<u64>().ok())
        .expect("VmRSS in /proc/PID/status");
    kib * 1024
}

#[test]
fn memory_stays_flat_over_a_thousand_edits() {
    if !Path::new("/proc/self/status").exists() {
        eprintln!("skipped: needs /proc");
        return;
    }
    let dir = project(SCENE);
    let served = serve_in(dir.path(), &["--cache", "1"]);
    let mut events = Events::open(served.port);
    events.next();
    let mut after_100 = 0;
    for i in 1..=1000u32 {
        // Each edit a new colour: a new sheet, frames of new keys to draw and cache.
        let text = SCENE.replace(
            "color #102030\n}\ndrawing b",
            &format!("color #10{:04x}\n}}\ndrawing b", i),
        );
        std::fs::write(dir.path().join("scene.dope"), text).unwrap();
        loop {
            if events.next()["sheet"].as_u64().unwrap() > u64::from(i) {
                break;
            }
        }
        assert_eq!(get(served.port, &format!("/frame/{}.png", i % 24)).status, 200);
        if i == 100 {
            after_100 = rss(served.child.id());
        }
    }
    let after_1000 = rss(served.child.id());
    eprintln!(
        "serve's memory: {} KiB after 100 edits, {} KiB after 1000",
        after_100 / 1024,
        after_1000 / 1024
    );
    assert!(
        after_1000 <= after_100 * 6 / 5 + (4 << 20),
        "memory grew from {after_100} to {after_1000} bytes over 900 edits"
    );
}

#[test]
fn ctrl_c_stops_it_with_exit_status_130() {
    let dir = project(SCENE);
    let mut served = serve_in(dir.path(), &[]);
    let _events = Events::open(served.port);
    let pid = served.child.id().to_string();
    assert!(Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
    let deadline = Instant::now() + Duration::from_secs(10);
    let status = loop {
        if let Some(status) = served.child.try_wait().unwrap() {
            break status;
        }
        assert!(Instant::now() < deadline, "still running after SIGINT");
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(status.code(), Some(130));
}

#[test]
fn listening_elsewhere_than_loopback_warns() {
    let dir = project(SCENE);
    let mut served = serve_in(dir.path(), &["--host", "0.0.0.0"]);
    let _ = served.child.kill();
    let mut stderr = String::new();
    served.child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
    assert!(stderr.contains("warning: listening on 0.0.0.0"), "{stderr}");
}

/// The page in headless Chromium (scripts/browser_test.py): pixels, seeking, the sheet, live edits and
/// diagnostics. `.ci/run` installs Chromium, its driver and Selenium and runs the script itself; here
/// it runs where they are installed.
#[test]
fn the_page_in_a_real_browser() {
    let have = |program: &str| {
        Command::new("sh")
            .args(["-c", &format!("command -v {program}")])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    let selenium = Command::new("python3")
        .args(["-c", "import selenium"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !(have("chromium") && have("chromedriver") && selenium) {
        eprintln!("skipped: chromium, chromedriver or selenium missing (.ci/run installs them)");
        return;
    }
    let o = Command::new("python3")
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/browser_test.py"))
        .arg(env!("CARGO_BIN_EXE_inbetween"))
        .output()
        .unwrap();
    let log = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.status.success(), "{log}");
    eprintln!("{log}");
}
