//! `inbetween serve`: the film live in a browser. A page served on loopback (its files embedded:
//! `page/`) draws each frame as `render` writes it, beside the exposure sheet, and follows every change
//! to the scene and the files it reads. The files of this folder import one way: `xsheet` (the
//! exposure sheet's data) ← `live` (the watched scene, published to the pages), `cache` (frame files
//! by key) and `hit` (what a click on a frame names) ← `http` (the answers); this file binds the port and starts the threads ([`Preview`]: for
//! `inbetween serve`, which then waits for a signal, and for the language server, which feeds it the
//! editor's text).

mod cache;
mod hit;
mod http;
mod live;
mod xsheet;

use super::args::{Quiet, Scene};
use super::render::watch_signals;
use super::scene::{EXIT_USAGE, say, stdout_failed, usage};
pub use hit::Hit;
pub use http::Reveal;
use live::Live;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// Serve the film live in a browser: frames, timeline and exposure sheet, updated as the scene changes
#[derive(clap::Args)]
#[command(
    long_about = "Serve a page that shows the film while the scene is written: the frame (fit, 1:1 or a zoom), a \
        timeline (play, scrub, arrow keys, Home/End) and the exposure sheet. The scene and every file it reads \
        are watched: a change shows on the page without reloading it, and a scene with errors keeps the last \
        good frame under the diagnostics. Listens on loopback only unless --host says otherwise. Stop with \
        Ctrl-C (exit status 130).",
    after_help = "Exit status: 130 stopped by Ctrl-C (143 by SIGTERM), 2 bad usage or the port cannot be had.\n\n\
        Examples:\n  inbetween serve scenes/bouncing_ball.dope\n  \
        inbetween serve scenes/reference.dope --port 0 --open"
)]
pub struct Args {
    #[command(flatten)]
    scene: Scene,
    /// The port to listen on; 0 picks a free one (the URL printed says which)
    #[arg(long, value_name = "P", default_value_t = 7424)]
    port: u16,
    /// The address to listen on: loopback by default; any other address lets other machines see the
    /// film (a warning says so)
    #[arg(long, value_name = "ADDR", default_value_t = IpAddr::V4(Ipv4Addr::LOCALHOST))]
    host: IpAddr,
    /// Open the page in the browser: `$BROWSER` where it is set, else the desktop's default
    #[arg(long)]
    open: bool,
    /// The most memory the rendered frames kept for reuse may take, in MiB
    #[arg(long, value_name = "MIB", default_value_t = 256)]
    cache: usize,
    #[command(flatten)]
    quiet: Quiet,
}

/// Threads answering requests (a frame being drawn holds one; event streams have their own).
const REQUEST_THREADS: usize = 6;

pub fn run(args: Args) -> ExitCode {
    let scene = args.scene.scene.clone();
    if let Err(e) = std::fs::metadata(&scene) {
        return usage(&format!("cannot read `{}`: {e}", scene.display()));
    }
    let signal = Arc::new(AtomicUsize::new(0));
    if let Err(e) = watch_signals(&signal) {
        return usage(&format!("cannot watch for Ctrl-C: {e}"));
    }
    let quiet = args.quiet.quiet;
    let serving = Serving {
        host: args.host,
        port: args.port,
        cache: args.cache.saturating_mul(1 << 20),
        quiet,
        reveal: None,
    };
    let preview = match Preview::start(scene.clone(), None, serving) {
        Ok(preview) => preview,
        Err(why) => {
            stderr!("error: {why}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let url = preview.url.clone();
    if !args.host.is_loopback() {
        stderr!(
            "warning: listening on {}: anyone who can reach this machine on port {} can see the film",
            args.host,
            preview.port
        );
    }
    if let Err(e) = say(format_args!("{url}")) {
        return ExitCode::from(stdout_failed(&e));
    }
    if !quiet {
        stderr!("serving {} at {url} (Ctrl-C to stop)", scene.display());
    }
    if args.open {
        open(&url);
    }
    while signal.load(Ordering::Relaxed) == 0 {
        std::thread::sleep(Duration::from_millis(50));
    }
    drop(preview);
    ExitCode::from((128 + signal.load(Ordering::Relaxed).min(127)) as u8)
}

/// How a preview is served.
pub struct Serving {
    pub host: IpAddr,
    /// 0: a free one.
    pub port: u16,
    /// The most bytes the rendered frames kept for reuse may take.
    pub cache: usize,
    pub quiet: bool,
    /// What a click on the canvas does besides naming what is under it in the page (the language
    /// server shows its source in the editor).
    pub reveal: Option<Reveal>,
}

/// A preview being served (by `inbetween serve`, or by the language server for a document): the
/// scene, the listener and its request threads, stopped when dropped.
pub struct Preview {
    /// The page's address.
    pub url: String,
    pub port: u16,
    live: Arc<Live>,
    server: Arc<tiny_http::Server>,
}

impl Preview {
    /// Checks the scene (`text`, an editor's, else the file's), binds the port and starts serving;
    /// why not, in words, when the port cannot be had.
    pub fn start(scene: PathBuf, text: Option<String>, serving: Serving) -> Result<Preview, String> {
        let address = SocketAddr::new(serving.host, serving.port);
        let listener = TcpListener::bind(address).map_err(|e| cannot_listen(address, &e))?;
        let port = listener.local_addr().map_or(serving.port, |a| a.port());
        let server =
            tiny_http::Server::from_listener(listener, None).map_err(|e| format!("cannot serve on {address}: {e}"))?;
        let server = Arc::new(server);
        let (live, files) = Live::new(scene, text, serving.quiet);
        let seen = live.seen(&files);
        let live = Arc::new(live);
        let shared = Arc::new(http::Server {
            live: Arc::clone(&live),
            frames: cache::Frames::new(serving.cache),
            port,
            streams: AtomicUsize::new(0),
            reveal: serving.reveal,
        });
        let url = match serving.host {
            IpAddr::V6(ip) => format!("http://[{ip}]:{port}/"),
            IpAddr::V4(ip) if ip.is_unspecified() => format!("http://127.0.0.1:{port}/"),
            IpAddr::V4(ip) => format!("http://{ip}:{port}/"),
        };
        {
            let live = Arc::clone(&live);
            std::thread::spawn(move || live.watch(files, seen));
        }
        for _ in 0..REQUEST_THREADS {
            let (server, shared) = (Arc::clone(&server), Arc::clone(&shared));
            std::thread::spawn(move || answer(&server, &shared));
        }
        Ok(Preview {
            url,
            port,
            live,
            server,
        })
    }

    /// The editor's text of the scene, changed: the pages show it as soon as it is checked.
    pub fn push(&self, text: String) {
        self.live.push(text);
    }

    /// The pages seek to frame `frame`.
    pub fn cue(&self, frame: u32) {
        self.live.cue(frame);
    }
}

impl Drop for Preview {
    fn drop(&mut self) {
        self.live.stop.store(true, Ordering::Relaxed);
        self.server.unblock();
    }
}

/// Takes requests until the server stops; an event stream goes to a thread of its own.
fn answer(server: &tiny_http::Server, shared: &Arc<http::Server>) {
    while !shared.live.stop.load(Ordering::Relaxed) {
        let request = match server.recv_timeout(Duration::from_millis(200)) {
            Ok(Some(request)) => request,
            Ok(None) => continue,
            Err(_) => break,
        };
        if request.url().split('?').next() == Some("/events") {
            let shared = Arc::clone(shared);
            std::thread::spawn(move || shared.handle(request));
        } else {
            shared.handle(request);
        }
    }
}

/// A port that cannot be had, said with what to do.
fn cannot_listen(address: SocketAddr, e: &std::io::Error) -> String {
    let why = match e.kind() {
        std::io::ErrorKind::AddrInUse => format!(
            "port {} is taken (another server, or another `inbetween serve`?); choose another with --port, \
             or --port 0 for a free one",
            address.port()
        ),
        std::io::ErrorKind::PermissionDenied => {
            format!(
                "not allowed to listen on port {}; choose one above 1023 with --port",
                address.port()
            )
        }
        _ => e.to_string(),
    };
    format!("cannot listen on {address}: {why}")
}

/// Opens `url` in the desktop's browser, or says why not: the first command of `$BROWSER` where it is
/// set (the convention xdg-open and Python's webbrowser follow: commands separated by `:`, `%s` the URL,
/// else the URL after it), else `xdg-open` (`open` on macOS).
fn open(url: &str) {
    let browser = std::env::var("BROWSER").unwrap_or_default();
    let command = browser.split(':').map(str::trim).find(|c| !c.is_empty());
    let (program, args): (String, Vec<String>) = match command {
        Some(command) => {
            let mut words = command.split_whitespace().map(str::to_string);
            let program = words.next().unwrap_or_default();
            let mut args: Vec<String> = words.collect();
            if args.iter().any(|a| a.contains("%s")) {
                args = args.iter().map(|a| a.replace("%s", url)).collect();
            } else {
                args.push(url.to_string());
            }
            (program, args)
        }
        None => {
            let program = if cfg!(target_os = "macos") { "open" } else { "xdg-open" };
            (program.to_string(), vec![url.to_string()])
        }
    };
    let opened = std::process::Command::new(&program)
        .args(&args)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn();
    if let Err(e) = opened {
        stderr!("warning: cannot open a browser ({program}: {e}); open {url}");
    }
}
