//! Hopping (a frog): a crouch with every foot planted, a ballistic leap nose up with the hind
//! legs stretched back and the front ones reaching forward, a landing, a pause. Planted feet
//! stay where they landed; the mean speed is the asked one.

use std::f64::consts::PI;

use glam::{DQuat, DVec2, DVec3, Vec2, Vec3};

use super::Rig;
use crate::build::Creature;

/// Seconds from one hop to the next, and the share of it in the air.
const PERIOD: f64 = 0.9;
const TAKEOFF: f64 = 0.5;
const AIR: f64 = 0.3;

impl Rig {
    pub(super) fn hop(
        &self,
        c: &Creature,
        t: f64,
        speed: f64,
        ground: &dyn Fn(Vec2) -> f32,
        soles: &[Vec3],
    ) -> (Vec<DQuat>, DVec3, Vec<bool>) {
        let g = |p: DVec2| f64::from(ground(p.as_vec2()));
        let leg: f64 = c.feet.iter().map(|f| self.chain_length(f.chain)).sum::<f64>() / c.feet.len().max(1) as f64;
        let distance = speed * PERIOD;
        let cycle = (t / PERIOD).floor();
        let p = t / PERIOD - cycle;
        let q = ((p - TAKEOFF) / AIR).clamp(0.0, 1.0);
        let flying = q > 0.0 && q < 1.0;
        let x = distance * (cycle + q);
        let arc = (PI * q).sin();
        // A crouch before the leap and after the landing; the leap's height a third of its length.
        let crouch = 0.12 * leg * (1.0 - ((p - TAKEOFF).abs() / 0.25).min(1.0));
        let lift = 0.35 * distance * 4.0 * q * (1.0 - q);
        let root = DVec3::new(x, 0.0, g(DVec2::new(x, 0.0)) + lift - crouch);
        let mut set: Vec<Option<DQuat>> = vec![None; self.names.len()];
        set[0] = Some(DQuat::from_rotation_y(-0.3 * arc));
        let deltas = self.resolve(&set);
        let positions = self.positions(&deltas, root);
        // Between hops the feet stand where the last landing put them.
        let standing = distance * if p >= TAKEOFF + AIR { cycle + 1.0 } else { cycle };
        for (i, foot) in c.feet.iter().enumerate() {
            let sole = soles.get(i).copied().unwrap_or(foot.sole).as_dvec3();
            let target = if flying {
                // Hind feet trail, front feet reach, both carried with the body.
                let reach = if sole.x < 0.0 { -0.7 } else { 0.35 } * leg * arc;
                let fx = x + sole.x + reach;
                DVec3::new(fx, sole.y, g(DVec2::new(fx, sole.y)) + lift * 0.8)
            } else {
                let fx = standing + sole.x;
                DVec3::new(fx, sole.y, g(DVec2::new(fx, sole.y)))
            };
            self.plant(foot.chain, sole, target, (&positions, &deltas), &mut set);
        }
        (self.resolve(&set), root, vec![!flying; c.feet.len()])
    }
}
