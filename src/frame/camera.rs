//! Camera keys → the view of a frame and its transform of the composite.
//!
//! The camera is the animation stand: the composite is magnified by `zoom` about the frame centre,
//! turned by `rotate` degrees (counter-clockwise on screen) about it, then moved by `pan` pixels right
//! and `tilt` pixels down. Zoom interpolates geometrically (in `ln zoom`), so a zoom from 1 to 4 reaches
//! 2 halfway, as the eye expects; the other moves interpolate linearly in their taper's weight, or on
//! Akima curves through the keys of a run of three or more `smooth` keys.

use crate::model::{Camera, CameraKey, Film};
use glam::{DAffine2, DMat2, DVec2};

/// The camera's settings at one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    pub pan: f64,
    pub tilt: f64,
    pub zoom: f64,
    pub rotate: f64,
}

impl View {
    pub const IDENTITY: View = View {
        pan: 0.0,
        tilt: 0.0,
        zoom: 1.0,
        rotate: 0.0,
    };

    fn of(k: &CameraKey) -> View {
        View {
            pan: k.pan,
            tilt: k.tilt,
            zoom: k.zoom,
            rotate: k.rotate,
        }
    }

    /// Scene pixels → frame pixels.
    pub fn transform(&self, film: &Film) -> DAffine2 {
        self.transform_about(DVec2::new(f64::from(film.width), f64::from(film.height)) * 0.5)
    }

    /// Zoom and rotation about `centre`, then pan and tilt (a control sequence's camera turns about
    /// its pivot).
    pub fn transform_about(&self, centre: DVec2) -> DAffine2 {
        let (sin, cos) = self.rotate.to_radians().sin_cos();
        // y down: counter-clockwise on screen maps +x to −y.
        let turn = DMat2::from_cols(DVec2::new(cos, -sin), DVec2::new(sin, cos)) * self.zoom;
        DAffine2::from_translation(centre + DVec2::new(self.pan, self.tilt))
            * DAffine2::from_mat2(turn)
            * DAffine2::from_translation(-centre)
    }
}

/// The camera's view at a frame: the first key's before it, the last key's after it.
pub fn view_at(camera: &Camera, frame: f64) -> View {
    let keys = &camera.keys;
    let (Some(first), Some(last)) = (keys.first(), keys.last()) else {
        return View::IDENTITY;
    };
    if frame <= f64::from(first.frame) {
        return View::of(first);
    }
    if frame >= f64::from(last.frame) {
        return View::of(last);
    }
    let i = keys.partition_point(|k| f64::from(k.frame) <= frame) - 1;
    let (a, b) = (&keys[i], &keys[i + 1]);
    if let Some(Some(curves)) = camera.smooth.get(i) {
        let [pan, tilt, zoom, rotate] = &**curves;
        return View {
            pan: pan.eval(frame),
            tilt: tilt.eval(frame),
            zoom: zoom.eval(frame).exp(),
            rotate: rotate.eval(frame),
        };
    }
    let u = (frame - f64::from(a.frame)) / f64::from(b.frame - a.frame);
    let s = a.taper.weight(u);
    let lerp = |x: f64, y: f64| x + (y - x) * s;
    View {
        pan: lerp(a.pan, b.pan),
        tilt: lerp(a.tilt, b.tilt),
        zoom: (lerp(a.zoom.ln(), b.zoom.ln())).exp(),
        rotate: lerp(a.rotate, b.rotate),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Taper;

    fn film() -> Film {
        Film {
            title: String::new(),
            width: 200,
            height: 100,
            rate: 24.0,
            frames: 10,
            background: None,
            verify: vec![],
            audio: 48_000,
        }
    }

    #[test]
    fn zoom_and_rotation_keep_the_centre_fixed() {
        let v = View {
            pan: 0.0,
            tilt: 0.0,
            zoom: 2.0,
            rotate: 33.0,
        };
        let t = v.transform(&film());
        assert!((t.transform_point2(DVec2::new(100.0, 50.0)) - DVec2::new(100.0, 50.0)).length() < 1e-12);
    }

    #[test]
    fn pan_moves_the_artwork_right_and_tilt_down() {
        let v = View {
            pan: 10.0,
            tilt: 5.0,
            zoom: 1.0,
            rotate: 0.0,
        };
        assert_eq!(
            v.transform(&film()).transform_point2(DVec2::ZERO),
            DVec2::new(10.0, 5.0)
        );
    }

    #[test]
    fn zoom_interpolates_geometrically() {
        let key = |frame, zoom| CameraKey {
            frame,
            pan: 0.0,
            tilt: 0.0,
            zoom,
            rotate: 0.0,
            taper: Taper::Linear,
        };
        let cam = Camera {
            keys: vec![key(0, 1.0), key(10, 4.0)],
            smooth: vec![None],
        };
        assert!((view_at(&cam, 5.0).zoom - 2.0).abs() < 1e-12);
        assert_eq!(view_at(&cam, -3.0).zoom, 1.0);
        assert_eq!(view_at(&cam, 30.0).zoom, 4.0);
    }

    #[test]
    fn a_two_key_smooth_run_is_straight_and_other_laws_do_not_bend_it() {
        let key = |frame, pan, taper| CameraKey {
            frame,
            pan,
            tilt: 0.0,
            zoom: 1.0,
            rotate: 0.0,
            taper,
        };
        let text = r#"film "t" { size 200 x 40 frames 21 }
            drawing dot { fill (98,18) (102,18) (102,22) }
            cel c { key 0 dot }
            camera { key 0 pan 0 linear  key 10 pan 50 smooth  key 20 pan 50 }"#;
        let sheet = crate::check("t.dope", text).sheet.expect("valid");
        assert_eq!(sheet.camera.keys[1], key(10, 50.0, Taper::Smooth));
        for f in 10..=20 {
            assert_eq!(view_at(&sheet.camera, f64::from(f)).pan, 50.0, "frame {f}");
        }
    }
}
