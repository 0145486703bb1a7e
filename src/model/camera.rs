//! The camera (the animation stand's compound and lens): its keys.

use super::{Akima, Taper};
use std::sync::Arc;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraKey {
    pub frame: u32,
    /// The artwork moves right by `pan` pixels and down by `tilt` pixels.
    pub pan: f64,
    pub tilt: f64,
    /// Magnification about the frame centre (> 0); interpolated geometrically.
    pub zoom: f64,
    /// Degrees, counter-clockwise on screen, about the frame centre.
    pub rotate: f64,
    pub taper: Taper,
}

/// The camera's keys; no keys is a still camera.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Camera {
    pub keys: Vec<CameraKey>,
    /// Per interval (from key `i` to `i + 1`): Akima curves of (pan, tilt, ln zoom, rotate) through the
    /// keys of its run of three or more `smooth` keys, if it is in one.
    pub smooth: Vec<Option<Arc<[Akima; 4]>>>,
}
