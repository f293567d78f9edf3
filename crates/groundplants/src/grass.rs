//! A grass tuft: curved, tapering blades (ribbons folded along the midrib) from a common base,
//! after Infinigen's Grass Tuft and its named parameters. Green and dry blades mix by
//! `dry_share`; a wide `base_spread` makes a sod patch, the far field's cover. Far keeps a
//! third of the blades, each three times as wide: the blade area, and so the ground it hides,
//! stays the same.

use std::f32::consts::TAU;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, fit, part, plant};
use crate::look::{leaf, painted_along, vary};
use crate::paths::{across, curve, heading, keep_above};
use crate::random::{between, gauss, unit};

/// The tuft's top lies in this range (metres).
pub const HEIGHT: (f32, f32) = (0.2, 0.8);

/// Living and straw-dry blade colours (linear albedo).
const GREEN: Vec3 = Vec3::new(0.05, 0.16, 0.03);
const DRY: Vec3 = Vec3::new(0.28, 0.22, 0.09);

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct GrassParams {
    /// blades in the tuft (a third of them at Far)
    #[param(range = 4..=240, default = 28)]
    pub num_blades: i64,
    /// mean blade length, metres
    #[param(range = 0.2..=0.8, default = 0.4, unit = "m")]
    pub length_mean: f64,
    /// blade length deviation, fraction of the mean
    #[param(range = 0.0..=0.4, default = 0.2)]
    pub length_std: f64,
    /// mean bend of a blade from base to tip, radians
    #[param(range = 0.0..=1.6, default = 0.7, unit = "rad")]
    pub curl_mean: f64,
    /// bend deviation between blades, radians
    #[param(range = 0.0..=0.8, default = 0.3, unit = "rad")]
    pub curl_std: f64,
    /// how late along the blade the bend comes (1: even)
    #[param(range = 0.5..=4.0, default = 1.8)]
    pub curl_power: f64,
    /// blade width at the base, metres
    #[param(range = 0.002..=0.015, default = 0.006, unit = "m")]
    pub blade_width: f64,
    /// width deviation between blades, fraction
    #[param(range = 0.0..=0.5, default = 0.2, unit = "fraction")]
    pub blade_width_variance: f64,
    /// taper exponent: width ~ (1 - t)^taper
    #[param(range = 0.2..=2.0, default = 0.8)]
    pub taper_mean: f64,
    /// taper deviation between blades, fraction
    #[param(range = 0.0..=0.5, default = 0.2, unit = "fraction")]
    pub taper_variance: f64,
    /// radius of the disc the blades root in, metres
    #[param(range = 0.0..=0.6, default = 0.015, unit = "m")]
    pub base_spread: f64,
    /// spread of the blades' lean from vertical, radians
    #[param(range = 0.0..=0.8, default = 0.3, unit = "rad")]
    pub base_angle_variance: f64,
    /// share of straw-dry blades among the green
    #[param(range = 0.0..=1.0, default = 0.15)]
    pub dry_share: f64,
}

pub fn species() -> Species<GrassParams> {
    Species {
        name: "grass",
        class: "grass",
        description: "a tuft of curved, tapering grass blades from a common base",
        params: GrassParams::default(),
        build,
    }
}

fn build(p: &GrassParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let blades = p.num_blades as u32;
    let (blades, segments, across_quads) = match detail {
        Detail::Near => (blades, 6, 2),
        Detail::Far => (blades.div_ceil(3), 3, 1),
    };
    let far_widening = match detail {
        Detail::Near => 1.0,
        Detail::Far => 3.0,
    };
    let length_mean = p.length_mean as f32;
    let length_std = p.length_std as f32;
    let (curl_mean, curl_std) = (p.curl_mean as f32, p.curl_std as f32);
    let curl_power = p.curl_power as f32;
    let width = p.blade_width as f32;
    let width_variance = p.blade_width_variance as f32;
    let (taper_mean, taper_variance) = (p.taper_mean as f32, p.taper_variance as f32);
    let spread = p.base_spread as f32;
    let lean_spread = p.base_angle_variance as f32;
    let dry_share = p.dry_share as f32;

    let mut mesh = TriMesh::default();
    for b in 0..blades {
        // Far blades are drawn from the same stream as Near's every third blade.
        let index = match detail {
            Detail::Near => b,
            Detail::Far => b * 3,
        };
        let mut rng = seed.child("blade").index(index as u64).rng();
        let azimuth = TAU * unit(&mut rng);
        let root = heading(TAU * unit(&mut rng), std::f32::consts::FRAC_PI_2) * spread * libm::sqrtf(unit(&mut rng));
        let lean = (lean_spread * gauss(&mut rng)).abs().min(1.2);
        let length = length_mean * (1.0 + length_std * gauss(&mut rng)).clamp(0.3, 1.8);
        let curl = (curl_mean + curl_std * gauss(&mut rng)).clamp(0.0, 2.5);
        let blade_width = far_widening * width * (1.0 + width_variance * gauss(&mut rng)).clamp(0.4, 1.8);
        let taper = (taper_mean * (1.0 + taper_variance * gauss(&mut rng))).max(0.1);
        let mut path = curve(root.with_z(0.0), length, segments, |t| {
            heading(azimuth, (lean + curl * libm::powf(t, curl_power)).min(2.2))
        });
        keep_above(&mut path, 0.0);
        let side = across(azimuth);
        let mut blade = geom::ribbon(&path, |t| blade_width * libm::powf(1.0 - t, taper), |_| side, 0.35, across_quads);
        let base = if unit(&mut rng) < dry_share { GREEN.lerp(DRY, between(&mut rng, 0.6, 1.0)) } else { GREEN };
        let colour = vary(&mut rng, base, 0.15);
        blade = painted_along(blade, colour * 0.6, colour * between(&mut rng, 1.0, 1.25));
        geom::append(&mut mesh, &blade);
    }
    let mut plant = plant([part("Blades", leaf(GREEN), true, mesh)]);
    fit(&mut plant, Measure::Height, HEIGHT.0, HEIGHT.1);
    plant
}
