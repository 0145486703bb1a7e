//! Rendering a job incrementally. First every frame's key ([`export::frame_key`]: what determines its
//! file's bytes) is computed, and the frames whose file a manifest records for that key, still whole,
//! are left as they are. The others are grouped by key — a held frame has the key of the frame it
//! holds — and each group is drawn once: one worker per thread takes the next group in the order of
//! its first frame (so an interrupted render leaves nearly a prefix), composes, rasterises and encodes
//! it into the worker's reused buffer, and writes those bytes to every frame file of the group. Frames
//! are recorded in the manifest as they land and timed by stage for `--perf`.

use super::job::{Error, Job, StageTimes, Stats, Written, check_frames, pool};
use crate::export::manifest::{Entry, Manifest, file_sha256, sha256_hex};
use crate::export::{self, ExportError, FrameKey, Settings};
use crate::paint;
use rayon::prelude::*;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Renders and writes every frame of the job that is not already whole; `on_frame` is called (from any
/// worker) as each file lands. Stops at the first write error, or when
/// [`Farm::stop`](super::Farm::stop) says so.
pub fn render(job: &Job<'_>, on_frame: &(dyn Fn(&Written<'_>) + Sync)) -> Result<Stats, Error> {
    check_frames(&job.frames, job.sheet)?;
    let start = Instant::now();
    export::prepare(job.pattern)?;
    let pool = pool(job.threads)?;
    let settings = settings_of(job);
    let plan = pool.install(|| plan(job, &settings));
    let run = Run::new(job, settings, plan);
    pool.broadcast(|_| {
        let mut bytes = Vec::new();
        if let Err(e) = run.work(&mut bytes, on_frame) {
            let mut f = run.failure.lock().unwrap_or_else(|p| p.into_inner());
            f.get_or_insert(e);
        }
    });
    let (stats, stopped) = run.finish(start, pool.current_num_threads())?;
    if stopped {
        return Err(Error::Interrupted(stats));
    }
    Ok(stats)
}

/// The encoder settings of a job.
fn settings_of(job: &Job<'_>) -> Settings {
    Settings {
        png: job.compression,
        layers: job.look.layers.clone(),
        float: job.look.float,
        exr: job.look.exr_compression,
        raster: job.look.raster,
    }
}

/// What a render will do, decided before the first frame is drawn.
struct Plan {
    /// The frames whose file is already what the render would write, with the record that says so.
    unchanged: BTreeMap<u32, Entry>,
    /// The frames to write, grouped by key, in the order of each group's first frame.
    groups: Vec<(FrameKey, Vec<u32>)>,
    /// The time the keys and the recorded files' hashes took.
    took: Duration,
}

/// Every frame's key, the frames left as they are (unless `--force`), and the others grouped by key.
fn plan(job: &Job<'_>, settings: &Settings) -> Plan {
    let began = Instant::now();
    let frames = job.frames.frames();
    // Keyed as `Look::still` keys a frame, so `serve` and `render` agree on every key.
    let keys: Vec<FrameKey> = frames
        .par_iter()
        .map(|&n| job.look.still(job.sheet, n, job.pattern.format, settings.clone()).key)
        .collect();
    let recorded = match job.farm.manifest && !job.farm.force {
        true => Manifest::read_all(job.pattern),
        false => BTreeMap::new(),
    };
    let unchanged: BTreeMap<u32, Entry> = frames
        .par_iter()
        .zip(&keys)
        .filter_map(|(&n, key)| Some((n, whole(job, n, key, recorded.get(&n)?)?)))
        .collect();
    let mut groups: Vec<(FrameKey, Vec<u32>)> = Vec::new();
    let mut group_of: HashMap<FrameKey, usize> = HashMap::new();
    for (&n, key) in frames.iter().zip(&keys) {
        if unchanged.contains_key(&n) {
            continue;
        }
        let i = *group_of.entry(*key).or_insert_with(|| {
            groups.push((*key, Vec::new()));
            groups.len() - 1
        });
        groups[i].1.push(n);
    }
    Plan {
        unchanged,
        groups,
        took: began.elapsed(),
    }
}

/// The record of frame `n` that its file still matches: one with the frame's key now, naming the file,
/// whose SHA-256 the file has (hashed, not decoded, and only when a record's key matches).
fn whole(job: &Job<'_>, n: u32, key: &FrameKey, records: &[Entry]) -> Option<Entry> {
    let path = job.pattern.path(n);
    let name = path.file_name()?;
    let mut candidates = records
        .iter()
        .filter(|e| e.key == *key && e.file.as_os_str() == name)
        .peekable();
    candidates.peek()?;
    let hash = file_sha256(&path).ok()?;
    candidates.find(|e| e.sha256 == hash).cloned()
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

/// A render under way: what its workers share.
struct Run<'j> {
    job: &'j Job<'j>,
    settings: Settings,
    plan: Plan,
    /// The manifest of the frames written, with when it was last written out.
    manifest: Option<Mutex<(Manifest, Instant)>>,
    manifest_path: PathBuf,
    /// The index in `plan.groups` of the next group to start.
    next: AtomicUsize,
    written: AtomicU64,
    drawn: AtomicU64,
    stopped: AtomicBool,
    /// The first write that failed: no frame starts after it.
    failure: Mutex<Option<ExportError>>,
    timers: Timers,
}

impl<'j> Run<'j> {
    fn new(job: &'j Job<'j>, settings: Settings, plan: Plan) -> Run<'j> {
        let manifest_path = Manifest::path(job.pattern, job.farm.shard.map(|s| (s.index, s.count)));
        let manifest = job.farm.manifest.then(|| {
            // This manifest's records of frames the job does not render stay (`--frames` renders a
            // part of the film): the next render of the whole film checks them as it checks all.
            let mut m = Manifest::read(&manifest_path).unwrap_or_default();
            let asked: HashSet<u32> = job.frames.frames().into_iter().collect();
            m.frames.retain(|f, _| !asked.contains(f));
            m.frames.extend(plan.unchanged.clone());
            Mutex::new((m, Instant::now()))
        });
        Run {
            job,
            settings,
            plan,
            manifest,
            manifest_path,
            next: AtomicUsize::new(0),
            written: AtomicU64::new(0),
            drawn: AtomicU64::new(0),
            stopped: AtomicBool::new(false),
            failure: Mutex::new(None),
            timers: Timers::default(),
        }
    }

    /// One worker: the next group in order, again and again, until there is none, a write has failed
    /// or [`Farm::stop`](super::Farm::stop) says so. `bytes` is its encode buffer.
    fn work(&self, bytes: &mut Vec<u8>, on_frame: &(dyn Fn(&Written<'_>) + Sync)) -> Result<(), ExportError> {
        loop {
            if self.failure.lock().is_ok_and(|f| f.is_some()) {
                return Ok(());
            }
            if self.job.farm.stop.is_some_and(|stop| stop()) {
                self.stopped.store(true, Ordering::Relaxed);
                return Ok(());
            }
            let Some((key, frames)) = self.plan.groups.get(self.next.fetch_add(1, Ordering::Relaxed)) else {
                return Ok(());
            };
            self.group(*key, frames, bytes, on_frame)?;
        }
    }

    /// One drawing: the group's first frame composed, rasterised and encoded into `bytes`, then written
    /// to the file of every frame of the group, each recorded and reported.
    fn group(
        &self,
        key: FrameKey,
        frames: &[u32],
        bytes: &mut Vec<u8>,
        on_frame: &(dyn Fn(&Written<'_>) + Sync),
    ) -> Result<(), ExportError> {
        let (job, format, timers) = (self.job, self.job.pattern.format, &self.timers);
        let began = Instant::now();
        let first = frames[0];
        let frame = job.look.frame(job.sheet, first);
        let t = timers.add(0, began);
        let images = format.render(job.sheet, &frame, job.look.pass, &self.settings);
        let t = timers.add(1, t);
        format
            .encode((job.sheet, &frame, job.look.pass), &images, &self.settings, bytes)
            .map_err(|message| ExportError::new(&job.pattern.path(first), message))?;
        if let export::Rendered::Pixels(pixmap) = images {
            paint::recycle(pixmap);
        }
        let mut t = timers.add(2, t);
        self.drawn.fetch_add(1, Ordering::Relaxed);
        let sha256 = self.manifest.is_some().then(|| sha256_hex(bytes));
        for &number in frames {
            let path = job.pattern.path(number);
            // A placeholder may be in a folder name (`shot_##/frame.png`): each frame makes its own.
            export::create_folder(&path)?;
            export::write_file(&path, bytes, job.farm.fsync)?;
            t = timers.add(3, t);
            self.written.fetch_add(1, Ordering::Relaxed);
            if let Some(sha256) = &sha256 {
                self.record(number, &path, sha256, key)?;
            }
            on_frame(&Written {
                frame: number,
                path: &path,
                bytes: bytes.len(),
                key,
                drawn_as: first,
                elapsed: began.elapsed(),
            });
        }
        Ok(())
    }

    /// Enters a frame's file in the manifest.
    fn record(&self, number: u32, path: &std::path::Path, sha256: &str, key: FrameKey) -> Result<(), ExportError> {
        let Some(manifest) = &self.manifest else {
            return Ok(());
        };
        let entry = Entry {
            file: path.file_name().map(PathBuf::from).unwrap_or_default(),
            sha256: sha256.to_string(),
            key,
        };
        let mut guard = manifest.lock().unwrap_or_else(|p| p.into_inner());
        guard.0.frames.insert(number, entry);
        // Kept current every second, so a killed render loses at most a second of records.
        if guard.1.elapsed() >= Duration::from_secs(1) {
            guard.1 = Instant::now();
            guard.0.write(&self.manifest_path, self.job.farm.fsync)?;
        }
        Ok(())
    }

    /// After the workers: the manifest written out a last time, then the first failure or what was
    /// done (since `start`, by `threads` workers) and whether the render was stopped.
    fn finish(self, start: Instant, threads: usize) -> Result<(Stats, bool), Error> {
        if let Some(manifest) = self.manifest {
            let (m, _) = manifest.into_inner().unwrap_or_else(|p| p.into_inner());
            let written = m.write(&self.manifest_path, self.job.farm.fsync);
            // A frame's own failure says more than the manifest's (both fail on a full disk).
            if self.failure.lock().is_ok_and(|f| f.is_none()) {
                written?;
            }
        }
        if let Some(e) = self.failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
            return Err(Error::Export(e));
        }
        let timers = &self.timers;
        let stats = Stats {
            frames: self.written.load(Ordering::Relaxed) as u32,
            drawn: self.drawn.load(Ordering::Relaxed) as u32,
            skipped: self.plan.unchanged.len() as u32,
            elapsed: start.elapsed(),
            stages: StageTimes {
                keys: self.plan.took,
                evaluate: timers.get(0),
                raster: timers.get(1),
                encode: timers.get(2),
                write: timers.get(3),
            },
            threads,
        };
        Ok((stats, self.stopped.load(Ordering::Relaxed)))
    }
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
