//! Spines: clusters of thin needles (three-sided cones) on areoles, after Infinigen's Cactus
//! Spikes parameters. One placer for every cactus.

use std::f32::consts::TAU;

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, geom};

use crate::look::{painted, vary};
use crate::random::{between, unit};

/// The `spikes` section of every cactus's parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct SpineParams {
    /// fraction of candidate areoles that carry spines
    #[param(range = 0.1..=1.0)]
    pub density: f64,
    /// needles per areole (one at Far)
    #[param(range = 1..=8)]
    pub branches_count: i64,
    /// needle length, metres
    #[param(range = 0.004..=0.06, unit = "m")]
    pub length: f64,
    /// angle of the outer needles from the areole's normal, radians
    #[param(range = 0.1..=1.2, unit = "rad")]
    pub spread: f64,
    /// top fraction of the body where every areole carries spines
    #[param(range = 0.0..=0.3)]
    pub top_cap_percentage: f64,
}

impl SpineParams {
    pub fn new(density: f64, branches_count: i64, length: f64) -> SpineParams {
        SpineParams { density, branches_count, length, spread: 0.6, top_cap_percentage: 0.1 }
    }

    pub fn density(&self) -> f32 {
        self.clamped().density as f32
    }

    /// The top fraction of a body where every areole is kept (a spiny crown).
    pub fn top_cap(&self) -> f32 {
        self.clamped().top_cap_percentage as f32
    }
}

/// Where spines grow: a point on the body and its outward normal; `crown` areoles (near a
/// body's top) are always kept.
#[derive(Clone, Copy, Debug)]
pub struct Areole {
    pub at: Vec3,
    pub normal: Vec3,
    pub crown: bool,
}

/// The needles of every kept areole, coloured per areole, thinned so that the Near needles
/// stay within `budget` triangles. At Far only one areole in four is kept, with a single
/// needle each.
pub fn spines(p: &SpineParams, areoles: &[Areole], budget: usize, seed: Seed, detail: Detail) -> TriMesh {
    let p = &p.clamped();
    let needles = p.branches_count as u32;
    let wanted = (areoles.len() * needles as usize * 3).max(1);
    let thinning = (budget as f32 / wanted as f32).min(1.0);
    let length = p.length as f32;
    let spread = p.spread as f32;
    let mut mesh = TriMesh::default();
    for (i, a) in areoles.iter().enumerate() {
        let mut rng = seed.child("areole").index(i as u64).rng();
        let chance = if a.crown { 1.0 } else { p.density() } * thinning;
        let keep = unit(&mut rng) < chance;
        if !keep || (detail == Detail::Far && i % 4 != 0) {
            continue;
        }
        let colour = vary(&mut rng, super::SPINE, 0.15);
        let count = if detail == Detail::Far { 1 } else { needles };
        let turn = TAU * unit(&mut rng);
        for k in 0..count {
            // The first needle along the normal (the central spine), the rest in a ring.
            let (tilt, azimuth) =
                if k == 0 { (0.1 * spread, turn) } else { (spread, turn + TAU * k as f32 / (count - 1) as f32) };
            let dir = Quat::from_rotation_arc(Vec3::Z, a.normal) * crate::paths::heading(azimuth, tilt);
            let l = length * if k == 0 { 1.0 } else { between(&mut rng, 0.5, 0.8) };
            let needle = needle(a.at - a.normal * 0.15 * l, dir, l, 0.03 * length + 0.0004);
            geom::append(&mut mesh, &painted(needle, colour));
        }
    }
    mesh
}

/// A three-sided cone from `base` along the unit `dir`, open at the base (it sits in the
/// body), sides facing out.
fn needle(base: Vec3, dir: Vec3, length: f32, radius: f32) -> TriMesh {
    let side = dir.any_orthonormal_vector();
    let up = dir.cross(side);
    let mut mesh = TriMesh::default();
    for k in 0..3 {
        let (s, c) = libm::sincosf(TAU * k as f32 / 3.0);
        mesh.positions.push(base + (side * c + up * s) * radius);
    }
    mesh.positions.push(base + dir * length);
    mesh.triangles = vec![[0, 1, 3], [1, 2, 3], [2, 0, 3]];
    mesh.compute_normals();
    mesh
}
