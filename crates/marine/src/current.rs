//! The ocean current that kelp and seaweed lean into: one heading and strength per scene,
//! passed to every instance as the same two parameters.

use std::ops::RangeInclusive;

use glam::Vec3;

pub const STRENGTH: RangeInclusive<f64> = 0.0..=1.0;
pub const HEADING: RangeInclusive<f64> = -std::f64::consts::PI..=std::f64::consts::PI;

/// A horizontal current in the asset's frame.
#[derive(Clone, Copy, Debug)]
pub struct Current {
    /// Unit horizontal direction the water flows toward.
    pub heading: Vec3,
    /// Horizontal drift per unit of rise, 0..1.
    pub strength: f32,
}

impl Current {
    pub fn new(strength: f32, heading: f32) -> Current {
        let (s, c) = libm::sincosf(heading);
        Current { heading: Vec3::new(c, s, 0.0), strength }
    }

    /// Horizontal across the current (left of its heading).
    pub fn across(&self) -> Vec3 {
        Vec3::Z.cross(self.heading)
    }

    pub fn vector(&self) -> Vec3 {
        self.heading * self.strength
    }
}
