//! Rendering a job: frames in parallel, one worker per thread taking the next frame in order, each
//! composed, rasterised, encoded into the worker's reused buffer and written; frames recorded in a
//! manifest as they land (`--resume` skips those already whole), and timed by stage for `--perf`.

use super::job::{Error, Job, StageTimes, Stats, Written, check_frames, pool};
use crate::export::manifest::{Entry, Manifest};
use crate::export::{self, ExportError, Settings};
use crate::paint;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Renders and writes every frame of the job; `on_frame` is called (from any worker) as each file lands.
/// Frames start in order, one per free worker, so an interrupted render leaves (nearly) a prefix of the
/// film. Stops at the first write error, or when [`Farm::stop`](super::Farm::stop) says so.
pub fn render(job: &Job<'_>, on_frame: &(dyn Fn(&Written<'_>) + Sync)) -> Result<Stats, Error> {
    check_frames(&job.frames, job.sheet)?;
    let start = Instant::now();
    export::prepare(job.pattern)?;
    let pool = pool(job.threads)?;
    let options = options_of(job);
    let skip = match (job.farm.scene, job.farm.resume) {
        (Some(scene), true) => whole_frames(job, scene, &options, &pool),
        _ => Default::default(),
    };
    let run = Run::new(job, options, &skip);
    pool.broadcast(|_| {
        let mut bytes = Vec::new();
        if let Err(e) = run.work(&mut bytes, on_frame) {
            let mut f = run.failure.lock().unwrap_or_else(|p| p.into_inner());
            f.get_or_insert(e);
        }
    });
    let (stats, stopped) = run.finish(start, skip.len() as u32, pool.current_num_threads())?;
    if stopped {
        return Err(Error::Interrupted(stats));
    }
    Ok(stats)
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
    /// The frames to render, in order: the job's, less those already whole.
    frames: Vec<u32>,
    /// The manifest of the frames written, with when it was last written out (with a scene digest).
    manifest: Option<Mutex<(Manifest, Instant)>>,
    manifest_path: PathBuf,
    /// The index in `frames` of the next frame to start.
    next: AtomicUsize,
    rendered: AtomicU64,
    stopped: AtomicBool,
    /// The first write that failed: no frame starts after it.
    failure: Mutex<Option<ExportError>>,
    timers: Timers,
}

impl<'j> Run<'j> {
    /// The render of `job`'s frames but those in `skip`, with the manifest's `options`.
    fn new(job: &'j Job<'j>, options: String, skip: &BTreeMap<u32, Entry>) -> Run<'j> {
        let settings = Settings {
            png: job.compression,
            layers: job.look.layers,
            float: job.look.float,
            exr: job.look.exr_compression,
            raster: job.look.raster,
        };
        let frames: Vec<u32> = job
            .frames
            .frames()
            .into_iter()
            .filter(|f| !skip.contains_key(f))
            .collect();
        let manifest = job.farm.scene.map(|scene| {
            let mut m = Manifest::new(scene.to_string(), options);
            m.frames.extend(skip.clone());
            Mutex::new((m, Instant::now()))
        });
        Run {
            job,
            settings,
            frames,
            manifest,
            manifest_path: Manifest::path(job.pattern, job.farm.shard.map(|s| (s.index, s.count))),
            next: AtomicUsize::new(0),
            rendered: AtomicU64::new(0),
            stopped: AtomicBool::new(false),
            failure: Mutex::new(None),
            timers: Timers::default(),
        }
    }

    /// One worker: the next frame in order, again and again, until there is none, a write has failed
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
            let Some(&number) = self.frames.get(self.next.fetch_add(1, Ordering::Relaxed)) else {
                return Ok(());
            };
            self.frame(number, bytes, on_frame)?;
        }
    }

    /// One frame: composed, rasterised, encoded into `bytes`, written, recorded and reported.
    fn frame(
        &self,
        number: u32,
        bytes: &mut Vec<u8>,
        on_frame: &(dyn Fn(&Written<'_>) + Sync),
    ) -> Result<(), ExportError> {
        let (job, format, timers) = (self.job, self.job.pattern.format, &self.timers);
        let began = Instant::now();
        let frame = job.look.frame(job.sheet, number);
        let t = timers.add(0, began);
        let path = job.pattern.path(number);
        let images = format.render(job.sheet, &frame, job.look.pass, &self.settings);
        let t = timers.add(1, t);
        format
            .encode((job.sheet, &frame, job.look.pass), &images, &self.settings, bytes)
            .map_err(|message| ExportError::new(&path, message))?;
        if let export::Rendered::Pixels(pixmap) = images {
            paint::recycle(pixmap);
        }
        let t = timers.add(2, t);
        // A placeholder may be in a folder name (`shot_##/frame.png`): each frame makes its own.
        export::create_folder(&path)?;
        export::write_file(&path, bytes, job.farm.fsync)?;
        timers.add(3, t);
        self.rendered.fetch_add(1, Ordering::Relaxed);
        self.record(number, &path, bytes)?;
        on_frame(&Written {
            frame: number,
            path: &path,
            bytes: bytes.len(),
            elapsed: began.elapsed(),
        });
        Ok(())
    }

    /// Enters a frame's file in the manifest, if one is kept.
    fn record(&self, number: u32, path: &std::path::Path, bytes: &[u8]) -> Result<(), ExportError> {
        let Some(manifest) = &self.manifest else {
            return Ok(());
        };
        let entry = Entry {
            file: path.file_name().map(PathBuf::from).unwrap_or_default(),
            sha256: export::manifest::sha256_hex(bytes),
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
    /// done (since `start`, by `threads` workers, `skipped` frames already whole) and whether the
    /// render was stopped.
    fn finish(self, start: Instant, skipped: u32, threads: usize) -> Result<(Stats, bool), Error> {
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
            frames: self.rendered.load(Ordering::Relaxed) as u32,
            skipped,
            elapsed: start.elapsed(),
            stages: StageTimes {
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
fn whole_frames(job: &Job<'_>, scene: &str, options: &str, pool: &rayon::ThreadPool) -> BTreeMap<u32, Entry> {
    let recorded = Manifest::read_all(job.pattern, scene, options);
    let wanted: Vec<(u32, Entry)> = job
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
