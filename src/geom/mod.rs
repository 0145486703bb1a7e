//! Geometry computed once per scene by `resolve` and read per frame: stroke correspondence and
//! densifying (`correspond`), the rubber-sheet coordinates of skeleton control (`rubber`: the
//! [`rubber::RubberSheet`] trait, which a user imports by name) motions (`motion`) and skeletons in-betweened by joints (`joints`). Pure functions
//! of model types; no user errors (a mismatch is a value that `resolve` words).

mod correspond;
pub mod joints;
pub mod motion;
pub mod rubber;

pub use correspond::{Mismatch, correspond, densify, densify_pair, flatten, smooth_run, total_length};
