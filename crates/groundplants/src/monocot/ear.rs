//! The ear on a monocot's stem: a closed spindle (wheat's spike, the core of maize's tassel
//! and veratrum's panicle) with side branches of smaller spindles fanning out from its lower
//! half.

use std::f32::consts::TAU;

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, geom};

use crate::look::painted;
use crate::random::{between, unit};

/// No ear at length 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct EarParams {
    /// ear length on top of the stem (0: none), m
    #[param(range = 0.0..=1.0, unit = "m")]
    pub length: f64,
    // Without an ear its shape has no meaning.
    /// ear radius at its thickest, m
    #[param(range = 0.002..=0.05, unit = "m", when = self.length > 0.0)]
    pub radius: f64,
    /// side branches of the ear (a panicle, a tassel)
    #[param(range = 0..=16, when = self.length > 0.0)]
    pub branches: i64,
    /// side branches' angle from the ear
    #[param(range = 5.0..=80.0, when = self.length > 0.0 && self.branches > 0, unit = "deg")]
    pub branch_angle_deg: f64,
}

impl EarParams {
    pub const NONE: EarParams = EarParams { length: 0.0, radius: 0.01, branches: 0, branch_angle_deg: 30.0 };
}

/// A spindle from `base` along `axis`: rings swelling to `radius` and closing to points.
fn spindle(base: Vec3, axis: Vec3, length: f32, radius: f32, detail: Detail) -> TriMesh {
    let (rings, sides) = if detail == Detail::Near { (8, 8) } else { (3, 4) };
    let rotation = Quat::from_rotation_arc(Vec3::Z, axis);
    let ring = |i: usize| {
        let t = i as f32 / (rings + 1) as f32;
        let r = radius * libm::sinf(std::f32::consts::PI * t).max(0.05);
        (0..sides)
            .map(|k| {
                let (s, c) = libm::sincosf(TAU * k as f32 / sides as f32);
                base + rotation * Vec3::new(r * c, r * s, length * t)
            })
            .collect::<Vec<Vec3>>()
    };
    let all: Vec<Vec<Vec3>> = (1..=rings).map(ring).collect();
    geom::loft(&all, Some(base), Some(base + axis * length))
}

/// The ear at `top` of the stem and its straw colour, or `None` when it has no length.
pub fn build(p: &EarParams, top: Vec3, seed: Seed, detail: Detail) -> Option<(TriMesh, Vec3)> {
    let p = &p.clamped();
    let length = p.length as f32;
    if length < 0.005 {
        return None;
    }
    let radius = p.radius as f32;
    let branches = p.branches as u32;
    let angle = (p.branch_angle_deg as f32).to_radians();
    let mut rng = seed.rng();
    let colour = Vec3::new(0.42, 0.34, 0.16) * between(&mut rng, 0.8, 1.1);
    let mut mesh = spindle(top, Vec3::Z, length, radius, detail);
    // Far keeps half the branches.
    let step = if detail == Detail::Near { 1 } else { 2 };
    for b in (0..branches).step_by(step) {
        let mut rng = seed.child("branch").index(b as u64).rng();
        let azimuth = TAU * (b as f32 / branches as f32 + 0.2 * unit(&mut rng));
        let at = top + Vec3::Z * length * between(&mut rng, 0.05, 0.5);
        let axis = crate::paths::heading(azimuth, angle);
        let branch_length = length * between(&mut rng, 0.4, 0.7);
        geom::append(&mut mesh, &spindle(at, axis, branch_length, radius * 0.6, detail));
    }
    Some((painted(mesh, colour), colour))
}
