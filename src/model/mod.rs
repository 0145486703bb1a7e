//! The resolved scene ([`Sheet`]) and its types: our `usvg::Tree`. Built by `resolve`, read by every
//! later stage; depends only on `diag` and glam.
//!
//! A sheet is a checked, self-contained description of the film that later stages render without
//! failing. Its guarantees:
//! - the film has a size (1..=16384 px a side, at most 64 Mpx), a positive rate and at least one frame;
//! - cels are sorted bottom to top by level, levels are distinct, every cel has at least one key;
//! - keys of a cel (and of the camera) are strictly increasing and inside the film;
//! - every pair of consecutive keys has corresponding drawings (same stroke and fill counts, same
//!   closed/open strokes), already resampled to the same point counts ([`Interval`]), so in-betweening a
//!   frame is a plain weighted sum;
//! - a skeleton-bound cel's keys carry their points' relative coordinates ([`Bound`]), in the order of
//!   [`Drawing::points`];
//! - all numbers are finite, widths positive, zooms positive, laws' parameters valid;
//! - every sound starts inside the film and its mix ends with the film ([`Soundtrack`]); a lip-synced
//!   cel's phoneme changes are keys of it, inside the film.
//!
//! Units are pixels (y down) and frames; angles are degrees, positive counter-clockwise on screen.

mod camera;
mod cel;
mod color;
mod drawing;
mod motion;
mod rig;
pub mod sound;
pub mod taper;

pub use camera::{Camera, CameraKey};
pub use cel::{Bound, Cel, Interval, Key, Pose, SmoothRun};
pub use color::Rgba;
pub use drawing::{Drawing, Fill, Stroke};
pub use motion::{BoneMotion, Motion, MotionKey, PieceMotion};
pub use rig::{Attach, Control, ControlCamera, ControlKey, Interpolation, Joints, Piece, PieceShape, Rel, Skeleton};
pub use sound::{LipSync, SoundInfo, Soundtrack};
pub use taper::{Akima, Taper};

/// The largest side of a frame, in pixels.
pub const MAX_SIDE: u64 = 16384;
/// The largest frame, in pixels (8192 x 8192).
pub const MAX_PIXELS: u64 = 64 * 1024 * 1024;
/// The longest film, in frames.
pub const MAX_FRAMES: u64 = 1_000_000;
/// The range of a camera's zoom: beyond it geometry leaves the rasteriser's exact range, or vanishes.
pub const MIN_ZOOM: f64 = 0.001;
pub const MAX_ZOOM: f64 = 100.0;
/// The range of a cubic-bezier law's y values (overshoot), so in-betweens stay near their keys.
pub const MAX_OVERSHOOT: f64 = 10.0;
/// The most points a drawing may have after being split for skeleton control.
pub const MAX_BOUND_POINTS: usize = 1_000_000;

/// The most points one drawing may hold after its `use`s are spliced in.
pub const MAX_DRAWING_POINTS: usize = 1_000_000;
/// The most points all of a scene's drawings may hold together (each drawing counted once).
pub const MAX_SCENE_POINTS: usize = 10_000_000;
/// The most key frames a scene's timelines may hold after every `play` is expanded (about 1.3 KB
/// each, so at most a few hundred megabytes).
pub const MAX_KEYS: usize = 250_000;

/// The widest stroke, in pixels.
pub const MAX_WIDTH: f64 = 10_000.0;

/// The film header.
#[derive(Debug, Clone, PartialEq)]
pub struct Film {
    pub title: String,
    pub width: u32,
    pub height: u32,
    pub rate: f64,
    pub frames: u32,
    /// `None` is transparent.
    pub background: Option<Rgba>,
    /// Frames that golden tests compare (`verify`).
    pub verify: Vec<u32>,
    /// The sound's sample rate, in hertz (`audio`, default [`sound::DEFAULT_AUDIO_RATE`]).
    pub audio: u32,
}

/// The resolved scene: the contract between checking and rendering.
#[derive(Debug, Clone)]
pub struct Sheet {
    pub film: Film,
    /// Bottom to top.
    pub cels: Vec<Cel>,
    pub camera: Camera,
    /// Every control sequence that resolved, by name (for `motion export`).
    pub controls: Vec<std::sync::Arc<Control>>,
    /// Every skeleton that resolved, by name (for `motion export --rest`).
    pub skeletons: Vec<(String, std::sync::Arc<Skeleton>)>,
    /// The mix of the scene's `sound`s (`None`: it has none, and is silent).
    pub sound: Option<std::sync::Arc<Soundtrack>>,
    /// The phonemes of each lip-synced cel, in the order of the cels.
    pub lipsync: Vec<LipSync>,
}

impl Sheet {
    /// Cel names (`arm,body`, as `--cels` writes them) → indices into [`Sheet::cels`], or a message
    /// naming the unknown one and the cels there are.
    pub fn cels_named(&self, names: &str) -> Result<Vec<usize>, String> {
        let mut chosen = Vec::new();
        for name in names.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            match self.cels.iter().position(|c| c.name == name) {
                Some(i) => chosen.push(i),
                None => {
                    let known: Vec<String> = self.cels.iter().map(|c| format!("`{}`", c.name)).collect();
                    return Err(format!(
                        "there is no cel named `{name}`; the cels are {}",
                        known.join(", ")
                    ));
                }
            }
        }
        if chosen.is_empty() {
            return Err("--cels names no cel".into());
        }
        Ok(chosen)
    }
}
