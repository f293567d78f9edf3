//! Daisy: many thin white ray petals around a domed yellow disc.

use std::f32::consts::{FRAC_PI_2, PI, TAU};

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use super::stem::{Stem, StemParams, stem_parts};
use super::{HEIGHT, placed};
use crate::assemble::{Measure, fit, part, plant};
use crate::loft::revolve;
use crate::look::{painted, painted_along, petal, vary};
use crate::paths::{across, curve, heading};
use crate::random::{gauss, signed, unit};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct DaisyParams {
    #[param(section, default = StemParams::new(0.4, 3, 0.07, 0.2))]
    pub stem: StemParams,
    /// radius of the yellow disc, metres
    #[param(range = 0.004..=0.02, default = 0.008, unit = "m")]
    pub center_radius: f64,
    /// ray petals around the disc (half at Far)
    #[param(range = 8..=40, default = 24)]
    pub petal_count: i64,
    /// ray petal length, metres
    #[param(range = 0.008..=0.04, default = 0.02, unit = "m")]
    pub petal_length: f64,
    /// ray petal width, metres
    #[param(range = 0.0015..=0.008, default = 0.004, unit = "m")]
    pub petal_width: f64,
    /// petal rise above the disc's plane at the base, radians
    #[param(range = -0.4..=0.7, default = 0.15, unit = "rad")]
    pub petal_angle: f64,
    /// petals bending back along their length, radians
    #[param(range = 0.0..=1.5, default = 0.4, unit = "rad")]
    pub curl: f64,
    /// irregularity of petal angles and cupping
    #[param(range = 0.0..=0.5, default = 0.15)]
    pub wrinkle: f64,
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
    let p = &p.clamped();
    let stem = Stem::grow(&p.stem, seed, detail, 0.0);
    let radius = p.center_radius as f32;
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
    let p = &p.clamped();
    let n = p.petal_count as u32;
    let (n, segments, across_quads) = match detail {
        Detail::Near => (n, 6, 2),
        Detail::Far => (n.div_ceil(2), 2, 1),
    };
    let length = p.petal_length as f32;
    let width = p.petal_width as f32;
    let angle = p.petal_angle as f32;
    let curl = p.curl as f32;
    let wrinkle = p.wrinkle as f32;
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
