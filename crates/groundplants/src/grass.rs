//! A grass tuft: curved, tapering blades (ribbons folded along the midrib) from a common base,
//! after Infinigen's Grass Tuft and its named parameters. Green and dry blades mix by
//! `dry_share`; a wide `base_spread` makes a sod patch, the far field's cover. Far keeps a
//! third of the blades, each three times as wide: the blade area, and so the ground it hides,
//! stays the same.

use std::f32::consts::TAU;
use std::ops::RangeInclusive;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, fit, part, plant};
use crate::look::{leaf, painted_along, vary};
use crate::paths::{across, curve, heading, keep_above};
use crate::random::{between, gauss, unit};
use strata_core::preset::{clamp_count as count, clamp_real as real};

/// The tuft's top lies in this range (metres).
pub const HEIGHT: (f32, f32) = (0.2, 0.8);

const NUM_BLADES: RangeInclusive<i64> = 4..=240;
const LENGTH_MEAN: RangeInclusive<f64> = 0.2..=0.8;
const LENGTH_STD: RangeInclusive<f64> = 0.0..=0.4;
const CURL_MEAN: RangeInclusive<f64> = 0.0..=1.6;
const CURL_STD: RangeInclusive<f64> = 0.0..=0.8;
const CURL_POWER: RangeInclusive<f64> = 0.5..=4.0;
const BLADE_WIDTH: RangeInclusive<f64> = 0.002..=0.015;
const BLADE_WIDTH_VARIANCE: RangeInclusive<f64> = 0.0..=0.5;
const TAPER_MEAN: RangeInclusive<f64> = 0.2..=2.0;
const TAPER_VARIANCE: RangeInclusive<f64> = 0.0..=0.5;
const BASE_SPREAD: RangeInclusive<f64> = 0.0..=0.6;
const BASE_ANGLE_VARIANCE: RangeInclusive<f64> = 0.0..=0.8;
const DRY_SHARE: RangeInclusive<f64> = 0.0..=1.0;

/// Living and straw-dry blade colours (linear albedo).
const GREEN: Vec3 = Vec3::new(0.05, 0.16, 0.03);
const DRY: Vec3 = Vec3::new(0.28, 0.22, 0.09);

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrassParams {
    pub num_blades: i64,
    pub length_mean: f64,
    pub length_std: f64,
    pub curl_mean: f64,
    pub curl_std: f64,
    pub curl_power: f64,
    pub blade_width: f64,
    pub blade_width_variance: f64,
    pub taper_mean: f64,
    pub taper_variance: f64,
    pub base_spread: f64,
    pub base_angle_variance: f64,
    pub dry_share: f64,
}

impl Default for GrassParams {
    fn default() -> Self {
        GrassParams {
            num_blades: 28,
            length_mean: 0.4,
            length_std: 0.2,
            curl_mean: 0.7,
            curl_std: 0.3,
            curl_power: 1.8,
            blade_width: 0.006,
            blade_width_variance: 0.2,
            taper_mean: 0.8,
            taper_variance: 0.2,
            base_spread: 0.015,
            base_angle_variance: 0.3,
            dry_share: 0.15,
        }
    }
}

impl Params for GrassParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.integer("num_blades", self.num_blades, NUM_BLADES, "blades in the tuft (a third of them at Far)");
        v.number("length_mean", self.length_mean, LENGTH_MEAN, "mean blade length, metres");
        v.number("length_std", self.length_std, LENGTH_STD, "blade length deviation, fraction of the mean");
        v.number("curl_mean", self.curl_mean, CURL_MEAN, "mean bend of a blade from base to tip, radians");
        v.number("curl_std", self.curl_std, CURL_STD, "bend deviation between blades, radians");
        v.number("curl_power", self.curl_power, CURL_POWER, "how late along the blade the bend comes (1: even)");
        v.number("blade_width", self.blade_width, BLADE_WIDTH, "blade width at the base, metres");
        v.number(
            "blade_width_variance",
            self.blade_width_variance,
            BLADE_WIDTH_VARIANCE,
            "width deviation between blades, fraction",
        );
        v.number("taper_mean", self.taper_mean, TAPER_MEAN, "taper exponent: width ~ (1 - t)^taper");
        v.number("taper_variance", self.taper_variance, TAPER_VARIANCE, "taper deviation between blades, fraction");
        v.number("base_spread", self.base_spread, BASE_SPREAD, "radius of the disc the blades root in, metres");
        v.number(
            "base_angle_variance",
            self.base_angle_variance,
            BASE_ANGLE_VARIANCE,
            "spread of the blades' lean from vertical, radians",
        );
        v.number("dry_share", self.dry_share, DRY_SHARE, "share of straw-dry blades among the green");
    }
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
    let blades = count(p.num_blades, NUM_BLADES);
    let (blades, segments, across_quads) = match detail {
        Detail::Near => (blades, 6, 2),
        Detail::Far => (blades.div_ceil(3), 3, 1),
    };
    let far_widening = match detail {
        Detail::Near => 1.0,
        Detail::Far => 3.0,
    };
    let length_mean = real(p.length_mean, LENGTH_MEAN);
    let length_std = real(p.length_std, LENGTH_STD);
    let (curl_mean, curl_std) = (real(p.curl_mean, CURL_MEAN), real(p.curl_std, CURL_STD));
    let curl_power = real(p.curl_power, CURL_POWER);
    let width = real(p.blade_width, BLADE_WIDTH);
    let width_variance = real(p.blade_width_variance, BLADE_WIDTH_VARIANCE);
    let (taper_mean, taper_variance) = (real(p.taper_mean, TAPER_MEAN), real(p.taper_variance, TAPER_VARIANCE));
    let spread = real(p.base_spread, BASE_SPREAD);
    let lean_spread = real(p.base_angle_variance, BASE_ANGLE_VARIANCE);
    let dry_share = real(p.dry_share, DRY_SHARE);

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
