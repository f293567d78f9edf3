//! Small motions every gait carries: lids blink every few seconds, a jaw opens a little
//! (panting on the move), a crustacean's pincers open and close, antennae sway.

use std::f64::consts::{PI, TAU};

use glam::DQuat;

use super::{Gait, Rig};
use crate::build::Creature;

/// Seconds between blinks, and how long one lasts.
const BLINK_EVERY: f64 = 3.7;
const BLINK: f64 = 0.24;

impl Rig {
    pub(super) fn face(&self, _c: &Creature, gait: Gait, t: f64, deltas: &mut [DQuat]) {
        let into = (t + 0.4 * BLINK_EVERY).rem_euclid(BLINK_EVERY);
        let closed = if into < BLINK { (PI * into / BLINK).sin() } else { 0.0 };
        let moving = !matches!(gait, Gait::Idle);
        let mut turns = Vec::new();
        for (j, name) in self.names.iter().enumerate() {
            // Each joint turns about its own bind axes: a lid about the eye's left axis.
            let turn = if name.starts_with("eyelid_upper") {
                DQuat::from_rotation_y(1.2 * closed)
            } else if name.starts_with("eyelid_lower") {
                DQuat::from_rotation_y(-0.35 * closed)
            } else if name == "jaw_0" {
                let open =
                    if moving { 0.1 + 0.06 * (TAU * 1.2 * t).sin() } else { 0.04 + 0.03 * (TAU * t / 4.0).sin() };
                DQuat::from_rotation_y(open)
            } else if name.starts_with("pincer_") {
                DQuat::from_rotation_y(-0.25 * (0.5 + 0.5 * (TAU * 0.6 * t).sin()))
            } else if name.starts_with("antenna_") {
                let k = name.bytes().last().map_or(0.0, |b| f64::from(b - b'0'));
                DQuat::from_rotation_z(0.12 * (TAU * 0.4 * t + 0.8 * k).sin())
            } else {
                continue;
            };
            turns.push((j, turn));
        }
        self.turn_local(deltas, &turns);
    }

    /// Turns joints about their own bind axes on top of the pose: each (joint, local turn)
    /// replaces that joint's delta by its parent's and the turn, and every joint that rode
    /// along with it (took its delta) follows. Joints are in parent-first order.
    pub(super) fn turn_local(&self, deltas: &mut [DQuat], turns: &[(usize, DQuat)]) {
        let mut changed: Vec<Option<(DQuat, DQuat)>> = vec![None; deltas.len()];
        for j in 0..deltas.len() {
            let parent = self.parents[j];
            if let Some(&(_, q)) = turns.iter().find(|(k, _)| *k == j) {
                let base = parent.map_or(DQuat::IDENTITY, |p| deltas[p]);
                let new = (base * self.bind_rot[j] * q * self.bind_rot[j].inverse()).normalize();
                changed[j] = Some((deltas[j], new));
                deltas[j] = new;
            } else if let Some((old, new)) = parent.and_then(|p| changed[p])
                && deltas[j] == old
            {
                changed[j] = Some((old, new));
                deltas[j] = new;
            }
        }
    }
}
