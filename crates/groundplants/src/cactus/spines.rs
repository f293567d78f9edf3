//! Spines: clusters of thin needles (three-sided cones) on areoles, after Infinigen's Cactus
//! Spikes parameters. One placer for every cactus.

use std::f32::consts::TAU;
use std::ops::RangeInclusive;

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};
use strata_mesh::TriMesh;
use strata_plants::{Detail, geom};

use crate::look::{painted, vary};
use crate::random::{between, unit};
use strata_core::preset::{clamp_count as count, clamp_real as real};

const DENSITY: RangeInclusive<f64> = 0.1..=1.0;
const BRANCHES_COUNT: RangeInclusive<i64> = 1..=8;
const LENGTH: RangeInclusive<f64> = 0.004..=0.06;
const SPREAD: RangeInclusive<f64> = 0.1..=1.2;
const TOP_CAP_PERCENTAGE: RangeInclusive<f64> = 0.0..=0.3;

/// The `spikes` section of every cactus's parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpineParams {
    pub density: f64,
    pub branches_count: i64,
    pub length: f64,
    pub spread: f64,
    pub top_cap_percentage: f64,
}

impl SpineParams {
    pub fn new(density: f64, branches_count: i64, length: f64) -> SpineParams {
        SpineParams { density, branches_count, length, spread: 0.6, top_cap_percentage: 0.1 }
    }

    pub fn density(&self) -> f32 {
        real(self.density, DENSITY)
    }

    /// The top fraction of a body where every areole is kept (a spiny crown).
    pub fn top_cap(&self) -> f32 {
        real(self.top_cap_percentage, TOP_CAP_PERCENTAGE)
    }
}

impl Params for SpineParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("density", self.density, DENSITY, "fraction of candidate areoles that carry spines");
        v.integer("branches_count", self.branches_count, BRANCHES_COUNT, "needles per areole (one at Far)");
        v.number("length", self.length, LENGTH, "needle length, metres");
        v.number("spread", self.spread, SPREAD, "angle of the outer needles from the areole's normal, radians");
        v.number(
            "top_cap_percentage",
            self.top_cap_percentage,
            TOP_CAP_PERCENTAGE,
            "top fraction of the body where every areole carries spines",
        );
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
    let needles = count(p.branches_count, BRANCHES_COUNT);
    let wanted = (areoles.len() * needles as usize * 3).max(1);
    let thinning = (budget as f32 / wanted as f32).min(1.0);
    let length = real(p.length, LENGTH);
    let spread = real(p.spread, SPREAD);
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
