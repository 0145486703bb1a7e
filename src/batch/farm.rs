//! Render farms: a film's frames cut into shards (`ShardSpec`, `I/N` or `auto` from the scheduler's
//! environment, resolves to a `Shard`), and `Farm`, what a render on a farm carries beyond its frames.

use super::frames::FrameSet;
use std::fmt;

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
    /// [`ShardSpec::resolve`] with this process's environment.
    pub fn resolve_from_env(self) -> Result<Shard, String> {
        self.resolve(&|name| std::env::var(name).ok())
    }

    /// The shard, reading the scheduler's variables through `env` for `auto`: a Slurm job array
    /// (`SLURM_ARRAY_TASK_ID`, `_MIN`, `_MAX`, `_STEP`, `_COUNT`: the task's place in an evenly spaced
    /// array, a sparse one refused) or a Kubernetes Indexed Job (`JOB_COMPLETION_INDEX`, with the count
    /// from `auto/N` or [`SHARD_COUNT_ENV`]).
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
            return slurm(id, &number, count_given);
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

/// A Slurm array task's shard: its place `k` in the array `MIN + k·STEP` (`k` from 0 to `COUNT − 1`, the
/// last being `MAX`), out of `COUNT` shards (or the count of `auto/N`). Slurm numbers the tasks of
/// `--array=0,3,7` by their ids, 0, 3 and 7, and gives no list of them: an array whose ids are not
/// evenly spaced is refused, whatever the task, rather than rendered in part.
fn slurm(
    id: u32,
    number: &dyn Fn(&str) -> Result<Option<u32>, String>,
    count_given: Option<u32>,
) -> Result<Shard, String> {
    let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
    let max = number("SLURM_ARRAY_TASK_MAX")?;
    let tasks = number("SLURM_ARRAY_TASK_COUNT")?;
    let count = match (count_given, tasks) {
        (Some(n), _) | (None, Some(n)) => n,
        (None, None) => {
            return Err(
                "Slurm set `SLURM_ARRAY_TASK_ID` but no `SLURM_ARRAY_TASK_COUNT`; give the count: `--shard auto/N`"
                    .into(),
            );
        }
    };
    let offset = id
        .checked_sub(min)
        .ok_or("`SLURM_ARRAY_TASK_ID` is below `SLURM_ARRAY_TASK_MIN`")?;
    // The step Slurm gives, else the one the ends and the count make.
    let step = match (number("SLURM_ARRAY_TASK_STEP")?, max, tasks) {
        (Some(step), _, _) => step.max(1),
        (None, Some(max), Some(tasks)) if tasks > 1 && max >= min => ((max - min) / (tasks - 1)).max(1),
        _ => 1,
    };
    let end = |tasks: u32| u64::from(min) + u64::from(tasks.saturating_sub(1)) * u64::from(step);
    let why = match (max, tasks) {
        (Some(max), Some(tasks)) if tasks == 0 || end(tasks) != u64::from(max) => Some(format!(
            "{} from {min} in steps of {step} end at {}, not at `SLURM_ARRAY_TASK_MAX` {max}",
            plural_tasks(tasks),
            end(tasks)
        )),
        (Some(max), _) if id > max => Some(format!("task {id} is past `SLURM_ARRAY_TASK_MAX` {max}")),
        _ if offset % step != 0 => Some(format!("task {id} is not {min} plus a multiple of the step, {step}")),
        _ => None,
    };
    if let Some(why) = why {
        let instead = match tasks {
            Some(n) if n >= 1 => format!("`--array=0-{}`", n - 1),
            _ => "`--array=0-N`".to_string(),
        };
        return Err(format!(
            "`--shard auto` cannot tell the shard of Slurm array task {id}: the array is not evenly spaced ({why}), and Slurm gives a task its id, not its place; submit an evenly spaced array, {instead} (or `MIN-MAX:STEP`), or give each task its shard with `--shard I/N`"
        ));
    }
    Shard {
        index: offset / step,
        count,
    }
    .checked()
}

fn plural_tasks(n: u32) -> String {
    if n == 1 { "1 task".into() } else { format!("{n} tasks") }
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

/// What a render farm needs beyond the frames: all off by default.
#[derive(Clone, Copy, Default)]
pub struct Farm<'a> {
    /// The shard this render is (for the manifest's name and the logs); its frames are already in
    /// `Job::frames`.
    pub shard: Option<Shard>,
    /// Keep a manifest of the frames written beside them (each frame's key and its file's SHA-256),
    /// and skip the frames whose file a manifest records for the key the frame has now: the
    /// incremental render. Off for standard output, which is no file to keep.
    pub manifest: bool,
    /// Render every frame, even those whose file is already what the render would write.
    pub force: bool,
    /// Sync every file to disk before it is renamed into place (network file systems).
    pub fsync: bool,
    /// Asked before each frame starts: true stops the render (frames in flight finish).
    pub stop: Option<&'a (dyn Fn() -> bool + Sync)>,
}

impl std::fmt::Debug for Farm<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Farm")
            .field("shard", &self.shard)
            .field("manifest", &self.manifest)
            .field("force", &self.force)
            .field("fsync", &self.fsync)
            .field("stop", &self.stop.is_some())
            .finish()
    }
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

    /// A fake Slurm environment of an array `--array=…` as Slurm describes it to task `id`.
    fn slurm_task(id: u32, min: u32, max: u32, step: Option<u32>, count: u32) -> impl Fn(&str) -> Option<String> {
        move |name: &str| {
            let value = match name {
                "SLURM_ARRAY_TASK_ID" => id,
                "SLURM_ARRAY_TASK_MIN" => min,
                "SLURM_ARRAY_TASK_MAX" => max,
                "SLURM_ARRAY_TASK_STEP" => step?,
                "SLURM_ARRAY_TASK_COUNT" => count,
                _ => return None,
            };
            Some(value.to_string())
        }
    }

    #[test]
    fn an_evenly_spaced_slurm_array_numbers_its_tasks_by_place() {
        let auto = ShardSpec::Auto(None);
        // `--array=0-2`, `--array=4-6`, `--array=0-14:7`, `--array=3-15:4`, `--array=5`: each task's place.
        for (min, max, step, ids) in [
            (0, 2, 1, vec![0, 1, 2]),
            (4, 6, 1, vec![4, 5, 6]),
            (0, 14, 7, vec![0, 7, 14]),
            (3, 15, 4, vec![3, 7, 11, 15]),
            (5, 5, 1, vec![5]),
        ] {
            let count = ids.len() as u32;
            for (k, &id) in ids.iter().enumerate() {
                for step in [Some(step), None] {
                    let env = slurm_task(id, min, max, step, count);
                    assert_eq!(
                        auto.resolve(&env),
                        Ok(Shard { index: k as u32, count }),
                        "task {id} of {min}-{max}:{step:?}"
                    );
                }
            }
        }
        // `auto/N` keeps its count over Slurm's.
        let env = slurm_task(7, 0, 14, Some(7), 3);
        assert_eq!(ShardSpec::Auto(Some(4)).resolve(&env), Ok(Shard { index: 1, count: 4 }));
    }

    #[test]
    fn a_sparse_slurm_array_is_refused_by_every_task() {
        let auto = ShardSpec::Auto(None);
        // `--array=0,3,7`: Slurm says MIN 0, MAX 7, COUNT 3, STEP 1 (or, were there none, no even step
        // fits); `--array=0,1,5,6`: STEP 1 (without it, 0, 2, 4, 6 would fit, and only 1 and 5 refuse).
        for (ids, max, count, steps) in [
            (&[0, 3, 7][..], 7, 3, &[Some(1), None][..]),
            (&[0, 1, 5, 6], 6, 4, &[Some(1)]),
            (&[1, 5], 6, 4, &[None]),
        ] {
            for &id in ids {
                for &step in steps {
                    let message = auto.resolve(&slurm_task(id, 0, max, step, count)).unwrap_err();
                    assert!(
                        message.contains("not evenly spaced"),
                        "task {id} step {step:?}: {message}"
                    );
                    assert!(message.contains(&format!("--array=0-{}", count - 1)), "{message}");
                }
            }
        }
        // Without `SLURM_ARRAY_TASK_MAX` (older Slurm), a task off the step is refused.
        let env = |name: &str| match name {
            "SLURM_ARRAY_TASK_ID" => Some("5".to_string()),
            "SLURM_ARRAY_TASK_STEP" => Some("2".to_string()),
            "SLURM_ARRAY_TASK_COUNT" => Some("4".to_string()),
            _ => None,
        };
        let message = auto.resolve(&env).unwrap_err();
        assert!(
            message.contains("task 5 is not 0 plus a multiple of the step, 2"),
            "{message}"
        );
        // A task past the array's last id.
        let message = auto.resolve(&slurm_task(9, 0, 7, Some(1), 8)).unwrap_err();
        assert!(message.contains("past `SLURM_ARRAY_TASK_MAX` 7"), "{message}");
    }
}
