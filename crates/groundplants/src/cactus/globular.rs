//! Globular cactus (Ferocactus): a ribbed barrel, its ribs optionally spiralling, spiny along
//! the rib crests and densest on the crown; after Infinigen's Globular Cactus parameters.

use std::f32::consts::TAU;
use std::ops::RangeInclusive;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};
use strata_plants::{Detail, Plant, Species};

use super::body::{Ribs, ribbed};
use super::spines::{SpineParams, spines};
use crate::assemble::{Measure, fit, part, plant};
use crate::look::{cactus, painted, spine, vary};
use crate::paths::{curve, heading};
use crate::random::unit;
use strata_core::preset::{clamp_count as count, clamp_real as real};

pub const HEIGHT_RANGE: (f32, f32) = (0.2, 0.6);

const HEIGHT: RangeInclusive<f64> = 0.2..=0.6;
const PROFILE_CURVE_RADIUS: RangeInclusive<f64> = 0.6..=1.4;
const PROFILE_CURVE_HEIGHT: RangeInclusive<f64> = 0.2..=0.8;
const GROOVE_COUNT: RangeInclusive<i64> = 8..=30;
const GROOVE_SCALE: RangeInclusive<f64> = 0.0..=0.3;
const ROTATION_FREQUENCY: RangeInclusive<f64> = 0.0..=0.5;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GlobularParams {
    pub height: f64,
    pub profile_curve_radius: f64,
    pub profile_curve_height: f64,
    pub groove_count: i64,
    pub groove_scale: f64,
    pub rotation_frequency: f64,
    pub spikes: SpineParams,
}

impl Default for GlobularParams {
    fn default() -> Self {
        GlobularParams {
            height: 0.35,
            profile_curve_radius: 1.0,
            profile_curve_height: 0.5,
            groove_count: 16,
            groove_scale: 0.12,
            rotation_frequency: 0.08,
            spikes: SpineParams::new(0.8, 6, 0.035),
        }
    }
}

impl Params for GlobularParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("height", self.height, HEIGHT, "body height, metres");
        v.number("profile_curve_radius", self.profile_curve_radius, PROFILE_CURVE_RADIUS, "width over height");
        v.number(
            "profile_curve_height",
            self.profile_curve_height,
            PROFILE_CURVE_HEIGHT,
            "height fraction where the barrel is widest (above it the crown rounds over)",
        );
        v.integer("groove_count", self.groove_count, GROOVE_COUNT, "ribs around the body");
        v.number("groove_scale", self.groove_scale, GROOVE_SCALE, "groove depth, fraction of the radius");
        v.number(
            "rotation_frequency",
            self.rotation_frequency,
            ROTATION_FREQUENCY,
            "turns of the ribs from base to top",
        );
        v.section("spikes", &self.spikes);
    }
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
    let height = real(p.height, HEIGHT);
    let radius = 0.5 * height * real(p.profile_curve_radius, PROFILE_CURVE_RADIUS);
    let widest = real(p.profile_curve_height, PROFILE_CURVE_HEIGHT);
    let ribs = Ribs {
        count: count(p.groove_count, GROOVE_COUNT),
        depth: real(p.groove_scale, GROOVE_SCALE),
        twist: TAU * real(p.rotation_frequency, ROTATION_FREQUENCY),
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
