//! Tulip: a cup of six broad petals (three outer, three inner) around a pistil.

use std::f32::consts::{FRAC_PI_3, PI};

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
use crate::look::{painted, painted_along, petal, pick, vary};
use crate::paths::{across, curve, heading};
use crate::random::{gauss, signed};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct TulipParams {
    #[param(section, default = StemParams::new(0.4, 2, 0.15, 0.3))]
    pub stem: StemParams,
    /// petal length, metres
    #[param(range = 0.025..=0.07, default = 0.05, unit = "m")]
    pub petal_length: f64,
    /// petal width as a fraction of its length
    #[param(range = 0.4..=0.9, default = 0.65)]
    pub petal_width: f64,
    /// how far the petal tips open outward, radians
    #[param(range = 0.0..=0.9, default = 0.2, unit = "rad")]
    pub cup_opening: f64,
    /// cupping of each petal across its width, radians
    #[param(range = 0.3..=1.2, default = 0.8, unit = "rad")]
    pub cup_curl: f64,
    /// irregularity between petals
    #[param(range = 0.0..=0.4, default = 0.1)]
    pub wrinkle: f64,
}

pub fn species() -> Species<TulipParams> {
    Species {
        name: "tulip",
        class: "flower",
        description: "a tulip: a cup of six broad petals on a stem with long leaves",
        params: TulipParams::default(),
        build,
    }
}

/// Tulip colours (linear albedo): red, yellow, pink, white, orange, purple.
const PALETTE: [Vec3; 6] = [
    Vec3::new(0.55, 0.03, 0.03),
    Vec3::new(0.72, 0.5, 0.02),
    Vec3::new(0.65, 0.18, 0.3),
    Vec3::new(0.75, 0.72, 0.65),
    Vec3::new(0.7, 0.2, 0.02),
    Vec3::new(0.3, 0.05, 0.3),
];

fn build(p: &TulipParams, seed: Seed, detail: Detail) -> Plant {
    let stem = Stem::grow(&p.stem, seed, detail, 0.0);
    let colour = pick(&mut seed.child("colour").rng(), &PALETTE);
    let [stem_part, leaves] = stem_parts(&p.stem, &stem, &TriMesh::default(), seed);
    let cup = placed(&cup(p, colour, seed, detail), stem.tip(), stem.forward());
    let pistil = painted(placed(&pistil(p, detail), stem.tip(), stem.forward()), Vec3::new(0.35, 0.4, 0.1));
    let mut plant = plant([
        stem_part,
        leaves,
        part("Petals", petal(colour), true, cup),
        part("Center", petal(Vec3::new(0.35, 0.4, 0.1)), false, pistil),
    ]);
    fit(&mut plant, Measure::Height, HEIGHT.0, HEIGHT.1);
    plant
}

/// The pistil: a short closed column in the cup.
fn pistil(p: &TulipParams, detail: Detail) -> TriMesh {
    let p = &p.clamped();
    let length = p.petal_length as f32 * 0.45;
    let around = match detail {
        Detail::Near => 8,
        Detail::Far => 4,
    };
    let profile = [Vec2::new(0.004, 0.0), Vec2::new(0.003, 0.8 * length), Vec2::new(0.0045, length)];
    revolve(&profile, around, |_, _| 1.0, Some(-0.002), Some(1.05 * length))
}

fn cup(p: &TulipParams, colour: Vec3, seed: Seed, detail: Detail) -> TriMesh {
    let p = &p.clamped();
    let length = p.petal_length as f32;
    let width = p.petal_width as f32 * length;
    let opening = p.cup_opening as f32;
    let curl = p.cup_curl as f32;
    let wrinkle = p.wrinkle as f32;
    let (segments, across_quads) = match detail {
        Detail::Near => (10, 4),
        Detail::Far => (3, 1),
    };
    let mut mesh = TriMesh::default();
    for i in 0..6 {
        let mut rng = seed.child("petal").index(i).rng();
        // Outer whorl at even indices, the inner one turned by 60 degrees and a little smaller.
        let inner = i % 2 == 1;
        let azimuth = FRAC_PI_3 * i as f32 + 0.15 * wrinkle * signed(&mut rng);
        let size = if inner { 0.92 } else { 1.0 } * (1.0 + 0.1 * wrinkle * gauss(&mut rng));
        let root = heading(azimuth, PI / 2.0) * if inner { 0.003 } else { 0.005 };
        let open = opening * (1.0 + wrinkle * gauss(&mut rng));
        // Out from the base, then up and in (the cup's belly), the tips turning out by `open`.
        let path = curve(root, length * size, segments, |t| heading(azimuth, 0.7 - 1.0 * t + open * t * t));
        let side = across(azimuth);
        let shape = |t: f32| {
            width * size * (0.5 + 0.5 * libm::sinf(PI * 0.85 * t)) * libm::sqrtf((1.0 - t * t * t * t).max(0.0))
        };
        let fold = curl * (1.0 + 0.3 * wrinkle * signed(&mut rng));
        let petal = geom::ribbon(&path, shape, |_| side, fold, across_quads);
        let c = vary(&mut rng, colour, 0.08);
        geom::append(&mut mesh, &painted_along(petal, c * 0.75, c));
    }
    mesh
}
