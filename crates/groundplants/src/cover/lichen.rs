//! Lichen: a few flat, lobed rosettes (foliose thalli) crusting a patch of a surface, each
//! rising a little at its lobed rim.

use std::f32::consts::TAU;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{part, plant};
use crate::look::{moss, vary};
use crate::random::{between, unit};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct LichenParams {
    /// rosettes in the patch
    #[param(range = 1..=40)]
    pub rosettes: i64,
    /// largest rosette radius, m
    #[param(range = 0.005..=0.2, unit = "m")]
    pub radius: f64,
    /// radius of the patch, m
    #[param(range = 0.0..=0.6, unit = "m")]
    pub spread: f64,
    /// lobes around a rosette's rim
    #[param(range = 3..=24)]
    pub lobes: i64,
    /// depth of the notches between lobes, share of the radius
    #[param(range = 0.0..=0.8)]
    pub lobe_depth: f64,
    /// height of the rim above the surface, m
    #[param(range = 0.0..=0.02, unit = "m")]
    pub rise: f64,
}

pub fn species() -> Species<LichenParams> {
    Species {
        name: "lichen",
        class: "lichen",
        description: "flat, lobed lichen rosettes crusting a patch of ground, log or rock",
        params: LichenParams { rosettes: 7, radius: 0.05, spread: 0.12, lobes: 9, lobe_depth: 0.35, rise: 0.004 },
        build,
    }
}

/// The lichens' grey-greens, ochres and oranges.
const PALETTE: [Vec3; 4] = [
    Vec3::new(0.30, 0.34, 0.22),
    Vec3::new(0.42, 0.40, 0.20),
    Vec3::new(0.55, 0.30, 0.08),
    Vec3::new(0.36, 0.38, 0.33),
];

fn build(p: &LichenParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let rosettes = p.rosettes as u32;
    let radius = p.radius as f32;
    let spread = p.spread as f32;
    let lobes = p.lobes as u32 as f32;
    let depth = p.lobe_depth as f32;
    let rise = p.rise as f32;
    let (sides, rings) = if detail == Detail::Near { (48, 3) } else { (12, 1) };
    let mut rng = seed.rng();
    let colour = crate::look::pick(&mut rng, &PALETTE);
    let mut mesh = TriMesh::default();
    for r in 0..rosettes {
        let mut rng = seed.child("rosette").index(r as u64).rng();
        let size = radius * between(&mut rng, 0.4, 1.0);
        let (a, d) = (TAU * unit(&mut rng), spread * libm::sqrtf(unit(&mut rng)));
        let centre = Vec3::new(d * libm::cosf(a), d * libm::sinf(a), 0.0005 * (r + 1) as f32);
        let phase = TAU * unit(&mut rng);
        let ring = |f: f32| -> Vec<Vec3> {
            (0..sides)
                .map(|k| {
                    let angle = TAU * k as f32 / sides as f32;
                    let lobe = 1.0 - depth * (0.5 + 0.5 * libm::cosf(lobes * angle + phase));
                    let rr = size * f * lobe;
                    centre + Vec3::new(rr * libm::cosf(angle), rr * libm::sinf(angle), rise * f * f)
                })
                .collect()
        };
        let all: Vec<Vec<Vec3>> = (1..=rings).map(|i| ring(i as f32 / rings as f32)).collect();
        let mut thallus = geom::loft(&all, Some(centre), None);
        geom::paint(&mut thallus, vary(&mut rng, colour, 0.15));
        geom::append(&mut mesh, &thallus);
    }
    plant([part("Thallus", moss(colour), true, mesh)])
}
