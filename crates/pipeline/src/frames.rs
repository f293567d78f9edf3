//! A walking camera's frames as few views: consecutive frames are near-identical, so meshing
//! or culling for each would repeat the same work (and stack overlapping triangles). A frame
//! close to a kept view of the same camera is left out, and the kept view is widened to hold
//! the frames it stands for.

use strata_usd::StageCamera;

/// A frame within this distance of a kept view, m, ...
pub const KEY_SPACING: f64 = 0.5;
/// ... and looking within this many degrees of it, is left out.
pub const KEY_ANGLE_DEG: f64 = 10.0;
/// A shifted eye is allowed for as the angle its shift makes at this distance, m: nearer,
/// ground is below the frame's lower edge at standing height.
const SHIFT_SEEN_AT: f64 = 4.0;

/// A kept view: the camera, its apertures widened to hold the frames it stands for, and how
/// much wider its image is than the camera's (the factor to scale a resolution by, so that a
/// pixel stays the size it was).
#[derive(Clone, Debug)]
pub struct KeyView {
    pub camera: StageCamera,
    pub widen: (f64, f64),
}

impl KeyView {
    pub fn resolution(&self, (width, height): (u32, u32)) -> (u32, u32) {
        ((f64::from(width) * self.widen.0).ceil() as u32, (f64::from(height) * self.widen.1).ceil() as u32)
    }
}

/// The views that stand for `cameras` (every camera at every frame, in frame order). A single
/// frame, or views with nothing to merge, come back as they are.
pub fn key_views(cameras: &[StageCamera]) -> Vec<KeyView> {
    let mut kept: Vec<(&StageCamera, f64)> = Vec::new();
    for c in cameras {
        let deviation = |k: &StageCamera| {
            let (shift, turn) = (k.position().distance(c.position()), k.forward().angle_between(c.forward()));
            (k.path == c.path && shift <= KEY_SPACING && turn.to_degrees() <= KEY_ANGLE_DEG)
                .then(|| turn + libm::atan(shift / SHIFT_SEEN_AT))
        };
        match kept.iter_mut().find_map(|(k, widest)| deviation(k).map(|d| (widest, d))) {
            Some((widest, d)) => *widest = widest.max(d),
            None => kept.push((c, 0.0)),
        }
    }
    kept.into_iter()
        .map(|(c, widest)| {
            if widest == 0.0 {
                return KeyView { camera: c.clone(), widen: (1.0, 1.0) };
            }
            // The half-angle grows by the deviation on each side: apertures by the tangents.
            let grow = |aperture: f64| {
                let half = libm::atan(0.5 * aperture / c.focal_length_mm);
                2.0 * c.focal_length_mm * libm::tan((half + widest).min(1.5))
            };
            let (h, v) = (grow(c.horizontal_aperture_mm), grow(c.vertical_aperture_mm));
            let widen = (h / c.horizontal_aperture_mm, v / c.vertical_aperture_mm);
            KeyView { camera: StageCamera { horizontal_aperture_mm: h, vertical_aperture_mm: v, ..c.clone() }, widen }
        })
        .collect()
}

/// The frames a simulated layer (weather, fluids) samples: time codes from the scene's first
/// frame, and their times in seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct Frames {
    pub codes: Vec<f64>,
    pub fps: f64,
}

impl Frames {
    /// A still scene samples the preset's `frames` from its frame (motion for blur and flow); a
    /// video samples every frame and the one after its last (flow looks one frame ahead), or
    /// the preset's `frames` if that is more.
    pub fn new((first, last): (i64, i64), preset_frames: i64, fps: f64) -> Frames {
        let video = if last > first { last - first + 2 } else { 1 };
        let count = preset_frames.max(video).max(1);
        Frames { codes: (first..first + count).map(|f| f as f64).collect(), fps }
    }

    /// Seconds since the first frame.
    pub fn seconds(&self, code: f64) -> f32 {
        ((code - self.codes[0]) / self.fps) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DMat4, DVec3};

    fn camera(x: f64, yaw_deg: f64) -> StageCamera {
        // Looking down -Z turned to face +x rotated by the yaw, as USD cameras do.
        let to_world = DMat4::from_translation(DVec3::new(x, 0.0, 1.7))
            * DMat4::from_rotation_z(yaw_deg.to_radians())
            * DMat4::from_rotation_y(-std::f64::consts::FRAC_PI_2);
        StageCamera {
            path: crate::paths::CAMERA_PATH.into(),
            to_world,
            focal_length_mm: 25.0,
            horizontal_aperture_mm: 36.0,
            vertical_aperture_mm: 20.25,
            near: 0.1,
            far: 1000.0,
        }
    }

    #[test]
    fn near_identical_frames_merge_into_one_wider_view() {
        // A still camera is kept as it is.
        let one = key_views(&[camera(0.0, 0.0)]);
        assert_eq!((one.len(), one[0].widen), (1, (1.0, 1.0)));
        // Four frames 5 cm and 1 degree apart: one view, just wide enough.
        let walk: Vec<_> = (0..4).map(|k| camera(0.05 * k as f64, k as f64)).collect();
        let keys = key_views(&walk);
        assert_eq!(keys.len(), 1);
        let c = &keys[0].camera;
        let grown = (c.horizontal_fov() - walk[0].horizontal_fov()).to_degrees();
        assert!(grown > 2.0 * 3.0 && grown < 2.0 * 6.0, "widened by {grown} degrees");
        assert_eq!(keys[0].resolution((320, 180)).0, (320.0 * keys[0].widen.0).ceil() as u32);
        // Frames that turn past the angle, or walk past the spacing, start new views.
        assert_eq!(key_views(&[camera(0.0, 0.0), camera(0.0, 30.0)]).len(), 2);
        assert_eq!(key_views(&[camera(0.0, 0.0), camera(2.0, 0.0)]).len(), 2);
    }

    #[test]
    fn a_video_samples_every_frame_and_the_next() {
        let codes = |range, preset| Frames::new(range, preset, 24.0).codes;
        // A still keeps the preset's samples (motion for blur), from its frame.
        assert_eq!(codes((1, 1), 2), [1.0, 2.0]);
        assert_eq!(codes((1, 1), 0), [1.0]);
        // A video: every frame and one more for the flow of the last; more if the preset asks.
        assert_eq!(codes((1, 4), 2), [1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(codes((10, 11), 5), [10.0, 11.0, 12.0, 13.0, 14.0]);
        assert_eq!(Frames::new((10, 11), 2, 24.0).seconds(11.0), 1.0 / 24.0);
    }
}
