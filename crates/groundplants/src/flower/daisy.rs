//! Daisy: many thin white ray petals around a domed yellow disc.

use std::f32::consts::{FRAC_PI_2, PI, TAU};
use std::ops::RangeInclusive;

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use super::stem::{Stem, StemParams, stem_parts};
use super::{HEIGHT, placed};
use crate::assemble::{Measure, fit, part, plant};
use crate::loft::revolve;
use crate::look::{painted, painted_along, petal, vary};
use crate::paths::{across, curve, heading};
use crate::random::{gauss, signed, unit};
use strata_core::preset::{clamp_count as count, clamp_real as real};

const CENTER_RADIUS: RangeInclusive<f64> = 0.004..=0.02;
const PETAL_COUNT: RangeInclusive<i64> = 8..=40;
const PETAL_LENGTH: RangeInclusive<f64> = 0.008..=0.04;
const PETAL_WIDTH: RangeInclusive<f64> = 0.0015..=0.008;
const PETAL_ANGLE: RangeInclusive<f64> = -0.4..=0.7;
const CURL: RangeInclusive<f64> = 0.0..=1.5;
const WRINKLE: RangeInclusive<f64> = 0.0..=0.5;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DaisyParams {
    pub stem: StemParams,
    pub center_radius: f64,
    pub petal_count: i64,
    pub petal_length: f64,
    pub petal_width: f64,
    pub petal_angle: f64,
    pub curl: f64,
    pub wrinkle: f64,
}

impl Default for DaisyParams {
    fn default() -> Self {
        DaisyParams {
            stem: StemParams::new(0.4, 3, 0.07, 0.2),
            center_radius: 0.008,
            petal_count: 24,
            petal_length: 0.02,
            petal_width: 0.004,
            petal_angle: 0.15,
            curl: 0.4,
            wrinkle: 0.15,
        }
    }
}

impl Params for DaisyParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.section("stem", &self.stem);
        v.number("center_radius", self.center_radius, CENTER_RADIUS, "radius of the yellow disc, metres");
        v.integer("petal_count", self.petal_count, PETAL_COUNT, "ray petals around the disc (half at Far)");
        v.number("petal_length", self.petal_length, PETAL_LENGTH, "ray petal length, metres");
        v.number("petal_width", self.petal_width, PETAL_WIDTH, "ray petal width, metres");
        v.number(
            "petal_angle",
            self.petal_angle,
            PETAL_ANGLE,
            "petal rise above the disc's plane at the base, radians",
        );
        v.number("curl", self.curl, CURL, "petals bending back along their length, radians");
        v.number("wrinkle", self.wrinkle, WRINKLE, "irregularity of petal angles and cupping");
    }
}

pub fn species() -> Species<DaisyParams> {
    Species {
        name: "daisy",
        class: "flower",
        description: "a daisy: thin white ray petals around a yellow disc on a leafy stem",
        params: DaisyParams::default(),
        build,
    }
}

fn build(p: &DaisyParams, seed: Seed, detail: Detail) -> Plant {
    let stem = Stem::grow(&p.stem, seed, detail, 0.0);
    let radius = real(p.center_radius, CENTER_RADIUS);
    let (petals, disc) = (petals(p, radius, seed, detail), disc(radius, detail));
    let yellow = Vec3::new(0.65, 0.4, 0.02);
    let white = Vec3::new(0.78, 0.78, 0.72);
    let [stem_part, leaves] = stem_parts(&p.stem, &stem, &TriMesh::default(), seed);
    let disc = painted(placed(&disc, stem.tip(), stem.forward()), vary(&mut seed.child("disc").rng(), yellow, 0.1));
    let mut plant = plant([
        stem_part,
        leaves,
        part("Petals", petal(white), true, placed(&petals, stem.tip(), stem.forward())),
        part("Center", petal(yellow), false, disc),
    ]);
    fit(&mut plant, Measure::Height, HEIGHT.0, HEIGHT.1);
    plant
}

/// The disc: a low dome, closed underneath.
fn disc(radius: f32, detail: Detail) -> TriMesh {
    let (around, rings) = match detail {
        Detail::Near => (16, 4),
        Detail::Far => (8, 2),
    };
    let profile: Vec<Vec2> = (0..rings)
        .map(|i| {
            let a = FRAC_PI_2 * (1.0 - i as f32 / rings as f32);
            Vec2::new(radius * libm::sinf(a), 0.4 * radius * libm::cosf(a))
        })
        .collect();
    revolve(&profile, around, |_, _| 1.0, Some(-0.3 * radius), Some(0.4 * radius))
}

fn petals(p: &DaisyParams, radius: f32, seed: Seed, detail: Detail) -> TriMesh {
    let n = count(p.petal_count, PETAL_COUNT);
    let (n, segments, across_quads) = match detail {
        Detail::Near => (n, 6, 2),
        Detail::Far => (n.div_ceil(2), 2, 1),
    };
    let length = real(p.petal_length, PETAL_LENGTH);
    let width = real(p.petal_width, PETAL_WIDTH);
    let angle = real(p.petal_angle, PETAL_ANGLE);
    let curl = real(p.curl, CURL);
    let wrinkle = real(p.wrinkle, WRINKLE);
    let white = Vec3::new(0.78, 0.78, 0.72);
    let mut mesh = TriMesh::default();
    for i in 0..n {
        let mut rng = seed.child("petal").index(i as u64).rng();
        let azimuth = TAU * (i as f32 + 0.3 * wrinkle * signed(&mut rng)) / n as f32;
        let rise = angle + 0.4 * wrinkle * gauss(&mut rng);
        let bend = curl * (1.0 + 0.5 * wrinkle * gauss(&mut rng));
        let petal_length = length * (1.0 + 0.15 * gauss(&mut rng)).clamp(0.6, 1.4);
        let root = heading(azimuth, FRAC_PI_2) * radius * 0.8;
        let path = curve(root, petal_length, segments, |t| heading(azimuth, FRAC_PI_2 - rise + bend * t * t));
        let side = across(azimuth);
        // Narrow at the base, widest past the middle, a rounded point at the tip.
        let shape = |t: f32| width * libm::sqrtf(libm::sinf(PI * (0.12 + 0.88 * t)).max(0.0));
        let blade = geom::ribbon(&path, shape, |_| side, 0.15 + wrinkle * unit(&mut rng), across_quads);
        let colour = vary(&mut rng, white, 0.06);
        geom::append(&mut mesh, &painted_along(blade, colour * 0.92, colour));
    }
    mesh
}
