//! Globular cactus (Ferocactus): a ribbed barrel, its ribs optionally spiralling, spiny along
//! the rib crests and densest on the crown; after Infinigen's Globular Cactus parameters.

use std::f32::consts::TAU;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_plants::{Detail, Plant, Species};

use super::body::{Ribs, ribbed};
use super::spines::{SpineParams, spines};
use crate::assemble::{Measure, fit, part, plant};
use crate::look::{cactus, painted, spine, vary};
use crate::paths::{curve, heading};
use crate::random::unit;

pub const HEIGHT_RANGE: (f32, f32) = (0.2, 0.6);

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct GlobularParams {
    /// body height, metres
    #[param(range = 0.2..=0.6, default = 0.35, unit = "m")]
    pub height: f64,
    /// width over height
    #[param(range = 0.6..=1.4, default = 1.0)]
    pub profile_curve_radius: f64,
    /// height fraction where the barrel is widest (above it the crown rounds over)
    #[param(range = 0.2..=0.8, default = 0.5)]
    pub profile_curve_height: f64,
    /// ribs around the body
    #[param(range = 8..=30, default = 16)]
    pub groove_count: i64,
    /// groove depth, fraction of the radius
    #[param(range = 0.0..=0.3, default = 0.12)]
    pub groove_scale: f64,
    /// turns of the ribs from base to top
    #[param(range = 0.0..=0.5, default = 0.08)]
    pub rotation_frequency: f64,
    #[param(section, default = SpineParams::new(0.8, 6, 0.035))]
    pub spikes: SpineParams,
}

pub fn species() -> Species<GlobularParams> {
    Species {
        name: "cactus_globular",
        class: "cactus",
        description: "a globular barrel cactus with spiny, possibly spiralling ribs",
        params: GlobularParams::default(),
        build,
    }
}

fn build(p: &GlobularParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let height = p.height as f32;
    let radius = 0.5 * height * p.profile_curve_radius as f32;
    let widest = p.profile_curve_height as f32;
    let ribs = Ribs {
        count: p.groove_count as u32,
        depth: p.groove_scale as f32,
        twist: TAU * p.rotation_frequency as f32,
        per_rib: match detail {
            Detail::Near => 4,
            Detail::Far => 2,
        },
    };
    let (rings, areole_step) = match detail {
        Detail::Near => (24, 2),
        Detail::Far => (8, 1),
    };
    let mut rng = seed.child("shape").rng();
    // Leaning by bending (the base stays level on the ground, the top drifts sideways).
    let lean = heading(TAU * unit(&mut rng), 0.25 * unit(&mut rng));
    let path = curve(Vec3::ZERO, height, rings, |t| Vec3::Z.lerp(lean, t));
    // Narrower at the foot, widest at `widest`, then an elliptical crown to the top.
    let radii: Vec<f32> = (0..=rings)
        .map(|i| {
            let s = i as f32 / rings as f32;
            let r = if s < widest {
                0.75 + 0.25 * libm::sinf(0.5 * std::f32::consts::PI * s / widest)
            } else {
                let u = (s - widest) / (1.0 - widest);
                libm::sqrtf((1.0 - u * u).max(0.0))
            };
            radius * r.max(0.12)
        })
        .collect();
    let top = path[rings as usize] + lean * 0.02 * height;
    let body = ribbed(&path, &radii, ribs, top, areole_step, p.spikes.top_cap());
    let green = vary(&mut seed.child("colour").rng(), super::SKIN, 0.15);
    let needles = spines(&p.spikes, &body.areoles, 30_000, seed.child("spines"), detail);
    let mut plant = plant([
        part("Body", cactus(green), false, painted(body.mesh, green)),
        part("Spines", spine(super::SPINE), false, needles),
    ]);
    fit(&mut plant, Measure::Height, HEIGHT_RANGE.0, HEIGHT_RANGE.1);
    plant
}
