//! The sheet and a set of frames → files, rendered in parallel. The only module that knows rayon.
//!
//! Each frame is a pure function of `(sheet, frame number)`: compose, rasterise, encode, write, then
//! dropped, so memory holds one frame per worker whatever the film's length, and the bytes of every file
//! are the same for any number of threads.

use crate::export::{self, ExportError, FramePattern, Preview, Settings};
use crate::frame::{self, Options};
use crate::model::Sheet;
use crate::paint::{self, Pass};
pub use crate::verify::VerifyJob;
use crate::verify::{self, FrameResult, Verdict};
use rayon::prelude::*;
use std::fmt;
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};
pub use tiny_skia::Pixmap;

/// Frames to work on: a range or a list, ascending without repeats.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FrameSet {
    Range(Range<u32>),
    List(Vec<u32>),
}

impl From<Range<u32>> for FrameSet {
    fn from(range: Range<u32>) -> Self {
        FrameSet::Range(range)
    }
}

impl FrameSet {
    /// A range as the command line writes it (`10..20`, `10..`, `..20`), open ends filled from a film of
    /// `total` frames; an empty range or one past the film is an error.
    pub fn bounded(start: Option<u32>, end: Option<u32>, total: u32) -> Result<FrameSet, String> {
        let (start, end) = (start.unwrap_or(0), end.unwrap_or(total));
        if start >= end {
            return Err(format!("the frame range {start}..{end} is empty"));
        }
        if end > total {
            return Err(format!(
                "the frame range {start}..{end} reaches past the film, which has frames 0..{total}"
            ));
        }
        Ok(FrameSet::Range(start..end))
    }

    pub fn len(&self) -> usize {
        match self {
            FrameSet::Range(r) => r.len(),
            FrameSet::List(l) => l.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The frames in order.
    pub fn frames(&self) -> Vec<u32> {
        match self {
            FrameSet::Range(r) => r.clone().collect(),
            FrameSet::List(l) => l.clone(),
        }
    }

    /// The first frame past the end of the film (of `total` frames), if any.
    pub fn past(&self, total: u32) -> Option<u32> {
        match self {
            FrameSet::Range(r) => (r.end > total).then(|| r.start.max(total)),
            FrameSet::List(l) => l.iter().copied().find(|&f| f >= total),
        }
    }
}

/// Frames as the command line writes them: `12`, `10..20` (half-open), `10..=20`, `10..`, `..20`, and
/// lists of these, `0,12..16,30`. Open ends are filled from the film when resolved.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameSpec {
    /// Each part: whether it was one frame, its start and its (exclusive) end.
    parts: Vec<(bool, Option<u32>, Option<u32>)>,
}

impl std::str::FromStr for FrameSpec {
    type Err = String;

    fn from_str(text: &str) -> Result<FrameSpec, String> {
        let num = |s: &str| {
            s.trim()
                .parse::<u32>()
                .map_err(|_| format!("`{}` is not a frame number", s.trim()))
        };
        let opt = |s: &str| {
            if s.trim().is_empty() {
                Ok(None)
            } else {
                num(s).map(Some)
            }
        };
        let mut parts = Vec::new();
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            parts.push(if let Some((a, b)) = part.split_once("..=") {
                let end = num(b)?.checked_add(1).ok_or("frame number too large")?;
                (false, opt(a)?, Some(end))
            } else if let Some((a, b)) = part.split_once("..") {
                (false, opt(a)?, opt(b)?)
            } else {
                let n = num(part)?;
                (true, Some(n), Some(n.checked_add(1).ok_or("frame number too large")?))
            });
        }
        if parts.is_empty() {
            return Err("no frames listed".into());
        }
        Ok(FrameSpec { parts })
    }
}

impl FrameSpec {
    /// The frames of a film of `total` frames: every part must be non-empty and inside the film.
    pub fn resolve(&self, total: u32) -> Result<FrameSet, String> {
        let mut sets = Vec::new();
        for &(single, start, end) in &self.parts {
            let start_frame = start.unwrap_or(0);
            if single && start_frame >= total {
                return Err(format!(
                    "frame {start_frame} is past the film's last frame, {}",
                    total.saturating_sub(1)
                ));
            }
            sets.push(FrameSet::bounded(start, end, total)?);
        }
        if let [FrameSet::Range(r)] = sets.as_slice() {
            return Ok(FrameSet::Range(r.clone()));
        }
        let mut frames: Vec<u32> = sets.iter().flat_map(FrameSet::frames).collect();
        frames.sort_unstable();
        frames.dedup();
        Ok(FrameSet::List(frames))
    }
}

/// One of `count` shards of a film's frames (0-based `index`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The environment variable that gives `--shard auto` the shard count where the scheduler does not
/// (a Kubernetes Indexed Job sets only `JOB_COMPLETION_INDEX`).
pub const SHARD_COUNT_ENV: &str = "INBETWEEN_SHARD_COUNT";

/// `--shard` as written: `I/N`, `auto` or `auto/N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardSpec {
    Fixed(Shard),
    /// From the scheduler's environment; the count given or from the scheduler.
    Auto(Option<u32>),
}

impl std::str::FromStr for ShardSpec {
    type Err = String;

    fn from_str(text: &str) -> Result<ShardSpec, String> {
        let bad = || format!("`{text}` is not a shard: write I/N (0-based, e.g. `0/4`), `auto` or `auto/N`");
        let (i, n) = match text.split_once('/') {
            Some((i, n)) => (i.trim(), Some(n.trim())),
            None => (text.trim(), None),
        };
        let count = n.map(|n| n.parse::<u32>().map_err(|_| bad())).transpose()?;
        if count == Some(0) {
            return Err(format!("`{text}`: a film is split into at least 1 shard"));
        }
        if i == "auto" {
            return Ok(ShardSpec::Auto(count));
        }
        let index = i.parse::<u32>().map_err(|_| bad())?;
        let count = count.ok_or_else(bad)?;
        Shard { index, count }.checked().map(ShardSpec::Fixed)
    }
}

impl Shard {
    fn checked(self) -> Result<Shard, String> {
        if self.index < self.count {
            Ok(self)
        } else {
            Err(format!(
                "shard {} of {} does not exist: shards are numbered 0 to {}",
                self.index,
                self.count,
                self.count - 1
            ))
        }
    }
}

impl ShardSpec {
    /// The shard, reading the scheduler's variables through `env` for `auto`: a Slurm job array
    /// (`SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_MIN`, `SLURM_ARRAY_TASK_STEP`, `SLURM_ARRAY_TASK_COUNT`)
    /// or a Kubernetes Indexed Job (`JOB_COMPLETION_INDEX`, with the count from `auto/N` or
    /// [`SHARD_COUNT_ENV`]).
    pub fn resolve(self, env: &dyn Fn(&str) -> Option<String>) -> Result<Shard, String> {
        let count_given = match self {
            ShardSpec::Fixed(shard) => return Ok(shard),
            ShardSpec::Auto(count) => count,
        };
        let number = |name: &str| -> Result<Option<u32>, String> {
            env(name)
                .map(|v| {
                    v.trim()
                        .parse::<u32>()
                        .map_err(|_| format!("`{name}` is `{v}`, not a number"))
                })
                .transpose()
        };
        if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
            let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let step = number("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
            let count = match (count_given, number("SLURM_ARRAY_TASK_COUNT")?) {
                (Some(n), _) | (None, Some(n)) => n,
                (None, None) => return Err(
                    "Slurm set `SLURM_ARRAY_TASK_ID` but no `SLURM_ARRAY_TASK_COUNT`; give the count: `--shard auto/N`"
                        .into(),
                ),
            };
            let index = id
                .checked_sub(min)
                .ok_or("`SLURM_ARRAY_TASK_ID` is below `SLURM_ARRAY_TASK_MIN`")?
                / step;
            return Shard { index, count }.checked();
        }
        if let Some(index) = number("JOB_COMPLETION_INDEX")? {
            let count = match (count_given, number(SHARD_COUNT_ENV)?) {
                (Some(n), _) | (None, Some(n)) => n,
                (None, None) => {
                    return Err(format!(
                        "a Kubernetes Indexed Job sets only `JOB_COMPLETION_INDEX`; give the shard count (the Job's `completions`) as `--shard auto/N` or in `{SHARD_COUNT_ENV}`"
                    ));
                }
            };
            return Shard { index, count }.checked();
        }
        Err(format!(
            "`--shard auto` found no scheduler: it reads a Slurm job array (`SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_COUNT`) or a Kubernetes Indexed Job (`JOB_COMPLETION_INDEX`, with `--shard auto/N` or `{SHARD_COUNT_ENV}`); outside one, write `--shard I/N`"
        ))
    }
}

impl FrameSet {
    /// The shard's block: the frames cut into `count` contiguous blocks whose sizes differ by at most one.
    pub fn shard(&self, shard: Shard) -> FrameSet {
        let frames = self.frames();
        let (n, len) = (u64::from(shard.count), frames.len() as u64);
        let at = |i: u64| (i * len / n) as usize;
        let block = &frames[at(u64::from(shard.index))..at(u64::from(shard.index) + 1)];
        FrameSet::List(block.to_vec())
    }
}

/// Why a batch did not finish.
#[derive(Debug)]
pub enum Error {
    /// The frames asked for are not all in the film.
    Frames(String),
    /// A file could not be written.
    Export(ExportError),
    /// The system refused worker threads.
    Threads(String),
    /// Stopped by [`Farm::stop`]: what was done until then.
    Interrupted(Stats),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Frames(message) => f.write_str(message),
            Error::Export(e) => e.fmt(f),
            Error::Threads(message) => write!(f, "cannot start worker threads: {message}"),
            Error::Interrupted(stats) => write!(f, "interrupted after {} frames", stats.frames),
        }
    }
}

impl From<ExportError> for Error {
    fn from(e: ExportError) -> Self {
        Error::Export(e)
    }
}

fn check_frames(frames: &FrameSet, sheet: &Sheet) -> Result<(), Error> {
    match frames.past(sheet.film.frames) {
        Some(f) => Err(Error::Frames(format!(
            "frame {f} is past the film, which has frames 0..{}",
            sheet.film.frames
        ))),
        None => Ok(()),
    }
}

/// What to render and how.
#[derive(Debug, Clone)]
pub struct Job<'a> {
    pub sheet: &'a Sheet,
    pub frames: FrameSet,
    pub pattern: &'a FramePattern,
    pub compression: export::PngCompression,
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// Which pass, which cels, what background, overlays.
    pub look: Look,
    /// How the render runs on a farm: its shard, manifest, resuming, syncing, stopping.
    pub farm: Farm<'a>,
}

/// What a render farm needs beyond the frames: all off by default.
#[derive(Clone, Copy, Default)]
pub struct Farm<'a> {
    /// The shard this render is (for the manifest's name and the logs); its frames are already in
    /// `Job::frames`.
    pub shard: Option<Shard>,
    /// The scene's digest ([`export::manifest::sha256_hex`] of its files): with it, a manifest of the
    /// frames written is kept beside them.
    pub scene: Option<&'a str>,
    /// Skip frames the manifests record as whole for this scene and these options.
    pub resume: bool,
    /// Sync every file to disk before it is renamed into place (network file systems).
    pub fsync: bool,
    /// Asked before each frame starts: true stops the render (frames in flight finish).
    pub stop: Option<&'a (dyn Fn() -> bool + Sync)>,
}

impl std::fmt::Debug for Farm<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Farm")
            .field("shard", &self.shard)
            .field("scene", &self.scene)
            .field("resume", &self.resume)
            .field("fsync", &self.fsync)
            .field("stop", &self.stop.is_some())
            .finish()
    }
}

/// A frame file as it lands.
#[derive(Debug, Clone, Copy)]
pub struct Written<'p> {
    pub frame: u32,
    pub path: &'p std::path::Path,
    pub bytes: usize,
    /// From the frame's start to its file in place.
    pub elapsed: Duration,
}

/// How frames look beyond the scene itself: the render options of the command line.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Look {
    pub pass: Pass,
    /// Only these cels (indices into `Sheet::cels`); `None` is every cel.
    pub cels: Option<Vec<usize>>,
    /// Cels outside `cels` still hide those below them (`--no-occlusion` turns this off).
    pub no_occlusion: bool,
    /// Render on a transparent background instead of the film's.
    pub transparent: bool,
    /// Draw skeleton-bound cels' skeletons over the frames.
    pub show_skeletons: bool,
    /// EXR: also write the lines and surfaces passes and one layer per cel.
    pub layers: bool,
    /// EXR: 32-bit floats instead of half floats.
    pub float: bool,
    /// EXR: the compression.
    pub exr_compression: export::ExrCompression,
    /// Which rasteriser draws the pixels.
    pub raster: paint::Raster,
}

impl Look {
    /// About how many bytes one worker holds while it renders and encodes a frame of `sheet` to
    /// `format` with this look: the raster (4 bytes a pixel) and its encode buffer (2 more) for PNG and
    /// SVG; for EXR one raster at a time (4 bytes a pixel) and, per layer (the composite, and with
    /// `--layers` the two passes and each cel), its runs (8 bytes a run, at most one a pixel) and its
    /// RGBA channels in the file (2 or 4 bytes each, uncompressed at worst). The peak measured at 8192 x
    /// 8192 for PNG lies just under it (~265 MB, estimate 403 MB). A film's EXR frames hold far less,
    /// their runs spanning tens of pixels: the reference film with `--layers` peaks at 20 MiB (31 with
    /// `--float`) for one worker against an estimate of 198 MiB (293). Geometry is small beside it.
    pub fn frame_bytes(&self, sheet: &Sheet, format: export::Format) -> u64 {
        let pixels = u64::from(sheet.film.width) * u64::from(sheet.film.height);
        match format {
            export::Format::Exr => {
                let layers = if self.layers { 3 + sheet.cels.len() as u64 } else { 1 };
                let channel = if self.float { 4 } else { 2 };
                pixels * (4 + layers * (8 + 4 * channel))
            }
            _ => pixels * 6,
        }
    }

    /// The frame composed with this look.
    fn frame(&self, sheet: &Sheet, number: u32) -> frame::Frame {
        let options = Options {
            cull: true,
            skeletons: self.show_skeletons,
            only: self.cels.as_deref(),
            occlusion: !self.no_occlusion,
        };
        let mut frame = frame::frame_with(sheet, number, options);
        if self.transparent {
            frame.background = None;
        }
        frame
    }
}

/// One frame's pixels with a look applied.
pub fn frame_pixmap_with(sheet: &Sheet, number: u32, look: &Look) -> Pixmap {
    paint::raster_with(&look.frame(sheet, number), look.pass, look.raster)
}

/// Renders one frame to pixels with a rasteriser, without writing anything.
pub fn frame_pixmap(sheet: &Sheet, number: u32, raster: paint::Raster) -> Pixmap {
    paint::raster_with(&frame::frame(sheet, number), Pass::Composite, raster)
}

/// Time spent in each stage, summed over all workers.
#[derive(Debug, Clone, Copy, Default)]
pub struct StageTimes {
    /// tween, camera and compose.
    pub evaluate: Duration,
    pub raster: Duration,
    pub encode: Duration,
    pub write: Duration,
}

/// What a render did.
#[derive(Debug, Clone, Copy)]
pub struct Stats {
    /// Frames rendered and written.
    pub frames: u32,
    /// Frames skipped because they were already whole (`--resume`).
    pub skipped: u32,
    pub elapsed: Duration,
    pub stages: StageTimes,
    pub threads: usize,
}

impl Stats {
    pub fn frames_per_second(&self) -> f64 {
        f64::from(self.frames) / self.elapsed.as_secs_f64().max(1e-9)
    }
}

#[derive(Default)]
struct Timers([AtomicU64; 4]);

impl Timers {
    fn add(&self, stage: usize, since: Instant) -> Instant {
        let now = Instant::now();
        self.0[stage].fetch_add((now - since).as_nanos() as u64, Ordering::Relaxed);
        now
    }

    fn get(&self, stage: usize) -> Duration {
        Duration::from_nanos(self.0[stage].load(Ordering::Relaxed))
    }
}

/// The worker pool of a batch: `threads` workers, or one per core.
fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, Error> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| Error::Threads(e.to_string()))
}

/// Everything besides the scene that changes a frame's bytes, in words (a manifest's `options`).
fn options_of(job: &Job<'_>) -> String {
    let l = &job.look;
    format!(
        "format {:?}, pass {:?}, cels {:?}, occlusion {}, transparent {}, skeletons {}, layers {}, float {}, png {:?}, exr {:?}, raster {:?}",
        job.pattern.format,
        l.pass,
        l.cels,
        !l.no_occlusion,
        l.transparent,
        l.show_skeletons,
        l.layers,
        l.float,
        job.compression,
        l.exr_compression,
        // Always said: the default changed from tiny-skia to vello, and frames recorded by manifests
        // written before (which said nothing for tiny-skia) must not be kept as vello's.
        l.raster
    )
}

/// The frames to skip on resume: those the manifests record for this scene and options whose file is
/// there with the recorded SHA-256 (hashed in parallel, not decoded).
fn whole_frames(
    job: &Job<'_>,
    scene: &str,
    options: &str,
    pool: &rayon::ThreadPool,
) -> std::collections::BTreeMap<u32, export::manifest::Entry> {
    let recorded = export::manifest::Manifest::read_all(job.pattern, scene, options);
    let wanted: Vec<(u32, export::manifest::Entry)> = job
        .frames
        .frames()
        .into_iter()
        .filter_map(|f| recorded.get(&f).map(|e| (f, e.clone())))
        .collect();
    pool.install(|| {
        wanted
            .into_par_iter()
            .filter(|(f, e)| {
                let path = job.pattern.path(*f);
                path.file_name() == Some(e.file.as_os_str())
                    && export::manifest::file_sha256(&path).is_ok_and(|h| h == e.sha256)
            })
            .collect()
    })
}

/// Renders and writes every frame of the job; `on_frame` is called (from any worker) as each file lands.
/// Frames start in order, one per free worker, so an interrupted render leaves (nearly) a prefix of the
/// film. Stops at the first write error, or when [`Farm::stop`] says so.
pub fn render(job: &Job<'_>, on_frame: &(dyn Fn(&Written<'_>) + Sync)) -> Result<Stats, Error> {
    check_frames(&job.frames, job.sheet)?;
    let start = Instant::now();
    export::prepare(job.pattern)?;
    let pool = pool(job.threads)?;
    let timers = Timers::default();
    let settings = Settings {
        png: job.compression,
        layers: job.look.layers,
        float: job.look.float,
        exr: job.look.exr_compression,
        raster: job.look.raster,
    };
    let format = job.pattern.format;
    let options = options_of(job);
    let skip = match (job.farm.scene, job.farm.resume) {
        (Some(scene), true) => whole_frames(job, scene, &options, &pool),
        _ => Default::default(),
    };
    let frames: Vec<u32> = job
        .frames
        .frames()
        .into_iter()
        .filter(|f| !skip.contains_key(f))
        .collect();
    let manifest = job.farm.scene.map(|scene| {
        let mut m = export::manifest::Manifest::new(scene.to_string(), options.clone());
        m.frames.extend(skip.clone());
        std::sync::Mutex::new((m, Instant::now()))
    });
    let manifest_path = export::manifest::Manifest::path(job.pattern, job.farm.shard.map(|s| (s.index, s.count)));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let rendered = AtomicU64::new(0);
    let stopped = std::sync::atomic::AtomicBool::new(false);
    let failure: std::sync::Mutex<Option<ExportError>> = std::sync::Mutex::new(None);
    let work = |bytes: &mut Vec<u8>| -> Result<(), ExportError> {
        loop {
            if failure.lock().is_ok_and(|f| f.is_some()) {
                return Ok(());
            }
            if job.farm.stop.is_some_and(|stop| stop()) {
                stopped.store(true, Ordering::Relaxed);
                return Ok(());
            }
            let Some(&number) = frames.get(next.fetch_add(1, Ordering::Relaxed)) else {
                return Ok(());
            };
            let began = Instant::now();
            let frame = job.look.frame(job.sheet, number);
            let t = timers.add(0, began);
            let path = job.pattern.path(number);
            let images = format.render(job.sheet, &frame, job.look.pass, &settings);
            let t = timers.add(1, t);
            format
                .encode((job.sheet, &frame, job.look.pass), &images, &settings, bytes)
                .map_err(|message| ExportError {
                    path: path.clone(),
                    message,
                })?;
            if let export::Rendered::Pixels(pixmap) = images {
                paint::recycle(pixmap);
            }
            let t = timers.add(2, t);
            // A placeholder may be in a folder name (`shot_##/frame.png`): each frame makes its own.
            export::create_folder(&path)?;
            export::write_file(&path, bytes, job.farm.fsync)?;
            timers.add(3, t);
            rendered.fetch_add(1, Ordering::Relaxed);
            if let Some(manifest) = &manifest {
                let entry = export::manifest::Entry {
                    file: path.file_name().map(std::path::PathBuf::from).unwrap_or_default(),
                    sha256: export::manifest::sha256_hex(bytes),
                };
                let mut guard = manifest.lock().unwrap_or_else(|p| p.into_inner());
                guard.0.frames.insert(number, entry);
                // Kept current every second, so a killed render loses at most a second of records.
                if guard.1.elapsed() >= Duration::from_secs(1) {
                    guard.1 = Instant::now();
                    guard.0.write(&manifest_path, job.farm.fsync)?;
                }
            }
            on_frame(&Written {
                frame: number,
                path: &path,
                bytes: bytes.len(),
                elapsed: began.elapsed(),
            });
        }
    };
    pool.broadcast(|_| {
        let mut bytes = Vec::new();
        if let Err(e) = work(&mut bytes) {
            let mut f = failure.lock().unwrap_or_else(|p| p.into_inner());
            f.get_or_insert(e);
        }
    });
    if let Some(manifest) = manifest {
        let (m, _) = manifest.into_inner().unwrap_or_else(|p| p.into_inner());
        let written = m.write(&manifest_path, job.farm.fsync);
        // A frame's own failure says more than the manifest's (both fail on a full disk).
        if failure.lock().is_ok_and(|f| f.is_none()) {
            written?;
        }
    }
    if let Some(e) = failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(Error::Export(e));
    }
    let stats = Stats {
        frames: rendered.load(Ordering::Relaxed) as u32,
        skipped: skip.len() as u32,
        elapsed: start.elapsed(),
        stages: StageTimes {
            evaluate: timers.get(0),
            raster: timers.get(1),
            encode: timers.get(2),
            write: timers.get(3),
        },
        threads: pool.current_num_threads(),
    };
    if stopped.load(Ordering::Relaxed) {
        return Err(Error::Interrupted(stats));
    }
    Ok(stats)
}

/// Frame files of the job's pattern in its folder that lie past the end of the film (left by an older,
/// longer render): their frame numbers, ascending.
pub fn frames_past_the_film(job: &Job<'_>) -> Vec<u32> {
    let first = job.pattern.path(0);
    let dir = match first.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Vec::new();
    };
    let in_dir = first.parent().is_some_and(|d| !d.as_os_str().is_empty());
    let mut past: Vec<u32> = entries
        .filter_map(Result::ok)
        .filter_map(|e| {
            let name = e.file_name();
            let path = if in_dir {
                dir.join(&name)
            } else {
                std::path::PathBuf::from(&name)
            };
            job.pattern.frame_of(&path)
        })
        .filter(|&f| f >= job.sheet.film.frames)
        .collect();
    past.sort_unstable();
    past
}

/// Renders the job's frames in parallel and judges each against its golden, writing diff images of
/// failing frames (and goldens, with `update`). Results come in frame order, stale goldens last.
pub fn verify(job: &VerifyJob<'_>) -> Result<Vec<FrameResult>, Error> {
    check_frames(&FrameSet::List(job.frames.clone()), job.sheet)?;
    let mut results: Vec<FrameResult> = pool(job.threads)?.install(|| {
        job.frames
            .par_iter()
            .map(|&frame| verify::check_frame(job, frame, &frame_pixmap(job.sheet, frame, job.raster)))
            .collect::<Result<Vec<_>, ExportError>>()
    })?;
    if job.frames_from_scene {
        for path in verify::stale_goldens(job.golden, job.scene, &job.frames) {
            let verdict = if job.update {
                export::remove_file(&path)?;
                Verdict::Removed
            } else {
                Verdict::Stale
            };
            results.push(FrameResult {
                scene: job.scene.to_string(),
                frame: None,
                golden: path,
                verdict,
                images: None,
            });
        }
    }
    Ok(results)
}

/// Renders frames in order into an animated preview: frames are rendered in parallel a batch at a time
/// and pushed in order, so memory holds one batch whatever the film's length.
pub fn preview(
    sheet: &Sheet,
    frames: &FrameSet,
    scale: f64,
    threads: Option<usize>,
    raster: paint::Raster,
    preview: &mut Preview,
    on_frame: &(dyn Fn(u32) + Sync),
) -> Result<(), String> {
    check_frames(frames, sheet).map_err(|e| e.to_string())?;
    let pool = pool(threads).map_err(|e| e.to_string())?;
    let batch = (pool.current_num_threads() * 2).max(1);
    for chunk in frames.frames().chunks(batch) {
        let pixmaps: Vec<Pixmap> = pool.install(|| {
            chunk
                .par_iter()
                .map(|&n| {
                    let p = paint::resample::scale(&frame_pixmap(sheet, n, raster), scale);
                    on_frame(n);
                    p
                })
                .collect()
        });
        for p in &pixmaps {
            preview.push(p)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_are_contiguous_near_equal_and_cover_each_frame_once() {
        for len in 0..40u32 {
            let film = FrameSet::Range(0..len);
            for count in 1..=12 {
                let blocks: Vec<Vec<u32>> = (0..count)
                    .map(|index| film.shard(Shard { index, count }).frames())
                    .collect();
                let sizes: Vec<usize> = blocks.iter().map(Vec::len).collect();
                let (lo, hi) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
                assert!(hi - lo <= 1, "{len} frames in {count}: {sizes:?}");
                let joined: Vec<u32> = blocks.concat();
                assert_eq!(joined, film.frames(), "{len} frames in {count}");
            }
        }
    }

    #[test]
    fn frame_specs_resolve_against_the_film() {
        let spec = |t: &str| t.parse::<FrameSpec>().unwrap();
        assert_eq!(spec("10..").resolve(12), Ok(FrameSet::Range(10..12)));
        assert_eq!(spec("3,0..2,1").resolve(12), Ok(FrameSet::List(vec![0, 1, 3])));
        assert_eq!(spec("..=1").resolve(12), Ok(FrameSet::Range(0..2)));
        assert_eq!(
            spec("48").resolve(48),
            Err("frame 48 is past the film's last frame, 47".to_string())
        );
        assert!(spec("5..40").resolve(12).unwrap_err().contains("reaches past the film"));
        assert!(spec("5..5").resolve(12).unwrap_err().contains("is empty"));
        assert!(
            "x".parse::<FrameSpec>()
                .unwrap_err()
                .contains("`x` is not a frame number")
        );
    }

    #[test]
    fn shard_specs_read_the_scheduler() {
        let env = |vars: &'static [(&'static str, &'static str)]| {
            move |name: &str| vars.iter().find(|(k, _)| *k == name).map(|(_, v)| v.to_string())
        };
        let auto: ShardSpec = "auto".parse().unwrap();
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "12"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_STEP", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert_eq!(auto.resolve(&slurm), Ok(Shard { index: 3, count: 4 }));
        let k8s = env(&[("JOB_COMPLETION_INDEX", "2"), (SHARD_COUNT_ENV, "5")]);
        assert_eq!(auto.resolve(&k8s), Ok(Shard { index: 2, count: 5 }));
        let k8s_alone = env(&[("JOB_COMPLETION_INDEX", "2")]);
        assert!(auto.resolve(&k8s_alone).unwrap_err().contains("auto/N"));
        let given: ShardSpec = "auto/3".parse().unwrap();
        assert_eq!(given.resolve(&k8s_alone), Ok(Shard { index: 2, count: 3 }));
        assert!(auto.resolve(&env(&[])).unwrap_err().contains("found no scheduler"));
        assert_eq!(
            "1/4".parse::<ShardSpec>(),
            Ok(ShardSpec::Fixed(Shard { index: 1, count: 4 }))
        );
        assert!("4/4".parse::<ShardSpec>().unwrap_err().contains("does not exist"));
        assert!("0/0".parse::<ShardSpec>().is_err() && "x".parse::<ShardSpec>().is_err());
    }
}
