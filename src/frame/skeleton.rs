//! The skeleton of a frame: a control sequence's pose (moved by its camera), or the in-between of a
//! bound cel's reference skeletons.

use crate::geom::joints::pose_joints;
use crate::model::{Cel, Control, ControlKey, Joints, Key, Skeleton};

impl Control {
    /// The skeleton at a frame: the first pose before the first control frame, the last after the
    /// last; moved by the sequence's camera, if it has one.
    pub fn pose_at(&self, frame: f64) -> Skeleton {
        let pose = self.interpolated(frame);
        let Some(cam) = &self.camera else { return pose };
        pose.transformed(&super::camera::view_at(&cam.camera, frame).transform_about(cam.pivot))
    }

    fn interpolated(&self, frame: f64) -> Skeleton {
        let (first, last) = (&self.keys[0], &self.keys[self.keys.len() - 1]);
        if frame <= f64::from(first.frame) {
            return (*first.pose).clone();
        }
        if frame >= f64::from(last.frame) {
            return (*last.pose).clone();
        }
        let i = self.keys.partition_point(|k| f64::from(k.frame) <= frame) - 1;
        let (a, b) = (&self.keys[i], &self.keys[i + 1]);
        if let Some(joints) = &self.joints {
            return by_joints(joints, i, frame, [a, b]);
        }
        if let Some(Some(curves)) = self.smooth.get(i) {
            let coords: Vec<f64> = curves.iter().map(|c| c.eval(frame)).collect();
            return a.pose.with_coords(&coords);
        }
        let u = (frame - f64::from(a.frame)) / f64::from(b.frame - a.frame);
        a.pose.lerp(&b.pose, a.taper.weight(u))
    }
}

/// The pose by joints between control frames `a` and `b` (interval `i`): each exactly on its own frame
/// and where the law's weight is 0 or 1 (a `hold`).
fn by_joints(joints: &Joints, i: usize, frame: f64, [a, b]: [&ControlKey; 2]) -> Skeleton {
    let u = (frame - f64::from(a.frame)) / f64::from(b.frame - a.frame);
    let s = a.taper.weight(u);
    let smooth = matches!(joints.smooth.get(i), Some(Some(_)));
    if u == 0.0 || (!smooth && s == 0.0) {
        return (*a.pose).clone();
    }
    if !smooth && s == 1.0 {
        return (*b.pose).clone();
    }
    pose_joints(&joints.shape, &joints.values(i, frame, s))
}

/// The skeleton a bound cel is shown on at a frame: its control sequence's pose, or else the in-between
/// of its keys' reference skeletons (with the keys' laws). `None` for a cel without skeleton control.
pub fn skeleton_at(cel: &Cel, frame: f64) -> Option<Skeleton> {
    if !cel.rigged {
        return None;
    }
    if let Some(control) = &cel.control {
        return Some(control.pose_at(frame));
    }
    let reference = |k: &Key| k.bound.as_ref().map(|b| (*b.reference).clone());
    let (first, last) = (&cel.keys[0], &cel.keys[cel.keys.len() - 1]);
    if frame <= f64::from(first.frame) {
        return reference(first);
    }
    if frame >= f64::from(last.frame) {
        return reference(last);
    }
    let i = cel.intervals.partition_point(|iv| f64::from(iv.end) <= frame);
    let iv = &cel.intervals[i];
    let u = (frame - f64::from(iv.start)) / f64::from(iv.end - iv.start);
    let (a, b) = iv.bound.as_ref()?;
    let s = iv.taper.weight(u);
    match &cel.joints {
        Some(_) if s == 0.0 => Some((*a.reference).clone()),
        Some(_) if s == 1.0 => Some((*b.reference).clone()),
        Some(joints) => Some(pose_joints(&joints.shape, &joints.values(i, frame, s))),
        None => Some(a.reference.lerp(&b.reference, s)),
    }
}

#[cfg(test)]
mod tests {
    use crate::geom::rubber::tests::limb;
    use crate::model::{Control, ControlKey, Skeleton, Taper};
    use glam::DVec2;
    use std::sync::Arc;

    #[test]
    fn control_sequences_interpolate_linear_tapered_and_smooth() {
        let a = limb();
        let b = a
            .lerp(&a, 0.0)
            .with_coords(&a.flatten().iter().map(|c| c + 10.0).collect::<Vec<_>>());
        let key = |frame, pose: &Skeleton, taper| ControlKey {
            frame,
            pose: Arc::new(pose.clone()),
            taper,
            span: Default::default(),
        };
        let lin = Control::new("c".into(), vec![key(0, &a, Taper::EaseIn), key(10, &b, Taper::Linear)]);
        let mid = lin.pose_at(5.0);
        assert!((mid.pieces[0].core[0] - (a.pieces[0].core[0] + DVec2::splat(2.5))).length() < 1e-12);
        assert_eq!(lin.pose_at(-1.0), a);
        assert_eq!(lin.pose_at(11.0), b);
        let c = a.with_coords(&a.flatten().iter().map(|c| c - 30.0).collect::<Vec<_>>());
        let smooth = Control::new(
            "s".into(),
            vec![
                key(0, &a, Taper::Smooth),
                key(10, &b, Taper::Smooth),
                key(20, &c, Taper::Linear),
            ],
        );
        assert!(smooth.smooth[0].is_some() && smooth.smooth[1].is_some());
        assert!((smooth.pose_at(10.0).pieces[0].core[2] - b.pieces[0].core[2]).length() < 1e-12);
    }
}
