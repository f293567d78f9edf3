//! Hovering and darting (a dragonfly): the four membrane wings beat about their roots, fore
//! and hind pairs out of phase; the body holds its place with a little drift, then darts
//! forward, over and over. The mean speed is the asked one.

use std::f64::consts::TAU;

use glam::{DQuat, DVec3};

use super::Rig;
use crate::build::Creature;
use crate::parts::PartKind;

/// Wing beats per second (dragonflies beat 25-40 times a second).
const BEAT: f64 = 27.0;
/// Seconds between darts, and how long a dart lasts.
const DART_EVERY: f64 = 2.2;
const DART: f64 = 0.35;

impl Rig {
    pub(super) fn hover(&self, c: &Creature, t: f64, speed: f64) -> (Vec<DQuat>, DVec3, Vec<bool>) {
        let length = Rig::length(c);
        let cycle = (t / DART_EVERY).floor();
        let into = t - cycle * DART_EVERY;
        let s = ((into - (DART_EVERY - DART)) / DART).clamp(0.0, 1.0);
        let dart = s * s * (3.0 - 2.0 * s);
        let x = speed * DART_EVERY * (cycle + dart);
        let drift = DVec3::new(0.0, 0.12 * length * (TAU * 0.31 * t).sin(), 0.06 * length * (TAU * 0.9 * t).sin());
        let root = DVec3::new(x, 0.0, 0.0) + drift;
        let mut deltas = self.resolve(&vec![None; self.names.len()]);
        let mut turns = Vec::new();
        for part in c.parts.iter().filter(|p| p.kind == PartKind::Membrane) {
            let Some(j) = self.names.iter().position(|n| *n == format!("{}_0", part.name)) else { continue };
            let side = if part.name.ends_with("_left") { 1.0 } else { -1.0 };
            let lag = if part.name.contains("hind") { 0.25 * TAU } else { 0.0 };
            // Each wing's own Z runs fore and aft: turning about it lifts and lowers the tip.
            turns.push((j, DQuat::from_rotation_z(side * 0.55 * (TAU * BEAT * t + lag).sin())));
        }
        // The abdomen dips as the body darts.
        for (k, j) in self.joints_of("tail_").into_iter().enumerate() {
            turns.push((j, DQuat::from_rotation_y(0.05 * (k as f64 + 1.0) * (dart * TAU).sin())));
        }
        turns.sort_by_key(|t| t.0);
        self.turn_local(&mut deltas, &turns);
        (deltas, root, vec![false; c.feet.len()])
    }
}
