//! Slithering (lateral undulation): the body lies along a sine track fixed on the ground and
//! slides along it, so that every point of the body passes where the head passed, and the
//! wave travels back along the body at the speed it moves. No point slips sideways.

use std::f64::consts::TAU;

use glam::{DQuat, DVec2, DVec3, Vec2};

use super::Rig;
use crate::build::Creature;

/// The track's wavelength and amplitude over the body's length.
const WAVELENGTH: f64 = 0.42;
const AMPLITUDE: f64 = 0.06;

impl Rig {
    pub(super) fn slither(
        &self,
        c: &Creature,
        t: f64,
        speed: f64,
        ground: &dyn Fn(Vec2) -> f32,
    ) -> (Vec<DQuat>, DVec3, Vec<bool>) {
        let length = Rig::length(c);
        let (k, amp) = (TAU / (WAVELENGTH * length), AMPLITUDE * length);
        let track = |x: f64| amp * (k * x).sin();
        let heading = |x: f64| (amp * k * (k * x).cos()).atan();
        // Arc length per unit of track x (the sine's mean stretch, to second order).
        let stretch = 1.0 + 0.25 * (amp * k).powi(2);
        let mut spine = self.joints_of("body_");
        spine.sort_by(|&a, &b| self.bind_pos[a].x.total_cmp(&self.bind_pos[b].x));
        let Some(&front) = spine.last() else {
            return (vec![DQuat::IDENTITY; self.names.len()], DVec3::ZERO, vec![false; c.feet.len()]);
        };
        let half_bone = 0.5 * length / spine.len().max(1) as f64;
        let head_x = self.bind_pos[front].x + speed * t;
        let mut set: Vec<Option<DQuat>> = vec![None; self.names.len()];
        for &j in &spine {
            // Each bone, from its joint toward the head, lies along the track where it is.
            let behind = self.bind_pos[front].x - self.bind_pos[j].x - half_bone;
            set[j] = Some(DQuat::from_rotation_z(heading(head_x - behind / stretch)));
        }
        if let Some(head) = self.names.iter().position(|n| n == "head_0") {
            set[head] = Some(DQuat::from_rotation_z(heading(head_x + half_bone)));
        }
        let deltas = self.resolve(&set);
        let at = self.positions(&deltas, DVec3::ZERO)[front];
        let xy = DVec2::new(head_x, track(head_x)) - at.truncate();
        let root = xy.extend(f64::from(ground(xy.as_vec2())));
        (deltas, root, vec![false; c.feet.len()])
    }
}
