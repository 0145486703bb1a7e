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

/// What a render farm needs beyond the frames: all off by default.
#[derive(Clone, Copy, Default)]
pub struct Farm<'a> {
    /// The shard this render is (for the manifest's name and the logs); its frames are already in
    /// `Job::frames`.
    pub shard: Option<Shard>,
    /// The scene's digest ([`crate::export::manifest::scene_digest`] of its texts and of every file it
    /// read, SVG artwork included): with it, a manifest of the frames written is kept beside them.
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
}
