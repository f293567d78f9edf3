//! Shelf fungus: bracket fungi in a tier up a trunk's foot, each a flattened half-dome
//! jutting out from the bark, banded by its growth zones. The bark is the plane x = 0 (the
//! instance faces +x); the lowest bracket sits on the ground.

use std::f32::consts::{PI, TAU};

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{part, plant};
use crate::look::mushroom;
use crate::random::{between, signed};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct ShelfFungusParams {
    /// brackets in the tier
    #[param(range = 1..=12)]
    pub brackets: i64,
    /// width of the largest bracket along the bark, m
    #[param(range = 0.02..=0.6, unit = "m")]
    pub width: f64,
    /// how far a bracket juts out, share of its width
    #[param(range = 0.3..=1.0)]
    pub depth: f64,
    /// a bracket's thickness, share of its width
    #[param(range = 0.05..=0.5)]
    pub thickness: f64,
    /// height of the tier up the trunk, m
    #[param(range = 0.0..=1.5, unit = "m")]
    pub tier_height: f64,
    /// growth zones banding a bracket's top
    #[param(range = 0..=12)]
    pub zones: i64,
}

pub fn species() -> Species<ShelfFungusParams> {
    Species {
        name: "shelf_fungus",
        class: "mushroom",
        description: "bracket fungi in a tier up the foot of a trunk or the side of a log",
        params: ShelfFungusParams { brackets: 4, width: 0.14, depth: 0.6, thickness: 0.18, tier_height: 0.3, zones: 5 },
        build,
    }
}

/// A closed half-dome: an ellipsoid of semi-axes (depth, width / 2, thickness / 2) around
/// `centre` with its back half pressed flat onto the bark plane.
fn bracket(centre: Vec3, width: f32, depth: f32, thickness: f32, near: bool) -> TriMesh {
    let (rings, sides) = if near { (10, 24) } else { (4, 8) };
    let all: Vec<Vec<Vec3>> = (1..rings)
        .map(|i| {
            let (s, c) = libm::sincosf(PI * i as f32 / rings as f32);
            (0..sides)
                .map(|k| {
                    let (sa, ca) = libm::sincosf(TAU * k as f32 / sides as f32);
                    let q = Vec3::new(depth * s * ca, 0.5 * width * s * sa, -0.5 * thickness * c);
                    centre + Vec3::new(q.x.max(0.0), q.y, q.z)
                })
                .collect()
        })
        .collect();
    let half = 0.5 * thickness;
    geom::loft(&all, Some(centre - Vec3::Z * half), Some(centre + Vec3::Z * half))
}

fn build(p: &ShelfFungusParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let brackets = p.brackets as u32;
    let width = p.width as f32;
    let depth = p.depth as f32;
    let thickness = p.thickness as f32;
    let tier = p.tier_height as f32;
    let zones = p.zones as u32 as f32;
    let near = detail == Detail::Near;
    let mut rng = seed.rng();
    let tone = Vec3::new(0.36, 0.24, 0.12) * between(&mut rng, 0.7, 1.2);
    let mut mesh = TriMesh::default();
    for b in 0..brackets {
        let mut rng = seed.child("bracket").index(b as u64).rng();
        // Lower brackets are the larger.
        let f = if brackets > 1 { b as f32 / (brackets - 1) as f32 } else { 0.0 };
        let w = width * (1.0 - 0.45 * f) * between(&mut rng, 0.85, 1.1);
        let z = f * tier + 0.5 * thickness * w;
        let centre = Vec3::new(0.0, 0.4 * width * signed(&mut rng), z);
        geom::append(&mut mesh, &bracket(centre, w, depth * w, thickness * w, near));
    }
    // Growth zones: bands by distance from the bark, paler at the rim.
    mesh.colors = mesh
        .positions
        .iter()
        .map(|q| {
            let out = (q.x / (depth * width)).clamp(0.0, 1.0);
            let band = if zones > 0.0 { 0.85 + 0.15 * libm::cosf(TAU * zones * out) } else { 1.0 };
            tone.lerp(Vec3::new(0.75, 0.68, 0.55), out * out) * band
        })
        .collect();
    plant([part("Cap", mushroom(tone), false, mesh)])
}
