//! Stones in groups, from the shared boulder (`strata_assets::boulder`): pebbles strewn flat
//! over a patch of ground, after Infinigen's `pebbles` scatter, and boulder piles, stones
//! leaning on one large one, after its `boulder_pile`. Each stone is a closed solid.

use std::f32::consts::TAU;

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use strata_assets::{BoulderParams, boulder};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};
use strata_mesh::TriMesh;
use strata_plants::{Detail, Material, Plant, Species, geom};

use crate::assemble::{part, plant};
use crate::random::{between, unit};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(rules = Self::rules, no_default)]
pub struct StonesParams {
    /// stones in the group
    #[param(range = 1..=64)]
    pub count: i64,
    /// radius of the ground they lie on, m
    #[param(range = 0.05..=6.0, unit = "m")]
    pub spread: f64,
    /// smallest stone radius, m
    #[param(range = 0.005..=2.0, unit = "m")]
    pub size_min: f64,
    /// largest stone radius (the first stone's), m
    #[param(range = 0.005..=2.0, unit = "m")]
    pub size_max: f64,
    /// how far stones climb onto the largest (0: all lie flat)
    #[param(range = 0.0..=1.0)]
    pub stacking: f64,
    #[param(section)]
    pub stone: BoulderParams,
}

impl StonesParams {
    fn rules(&self, v: &mut dyn Visitor) {
        v.rule("size_max", self.size_min <= self.size_max, "size_min <= size_max");
    }
}

pub fn pebbles() -> Species<StonesParams> {
    Species {
        name: "pebbles",
        class: "pebbles",
        description: "pebbles strewn over a patch of ground, flat and rounded",
        params: StonesParams {
            count: 18,
            spread: 0.4,
            size_min: 0.015,
            size_max: 0.06,
            stacking: 0.0,
            stone: BoulderParams { detail: 3, roughness: 0.06, noise_frequency: 1.5, elongation: 1.7, flatness: 0.35 },
        },
        build,
    }
}

pub fn boulder_pile() -> Species<StonesParams> {
    Species {
        name: "boulder_pile",
        class: "boulder",
        description: "a pile of boulders leaning on one large one",
        params: StonesParams {
            count: 7,
            spread: 1.6,
            size_min: 0.3,
            size_max: 1.0,
            stacking: 0.6,
            stone: BoulderParams { detail: 4, roughness: 0.16, noise_frequency: 2.0, elongation: 1.5, flatness: 0.2 },
        },
        build,
    }
}

/// The seed of stone `i`. fastnoise-lite adds offsets to its seed without wrapping (a panic
/// in debug builds), and the boulder seeds each of its noises from the high 32 bits of a
/// child seed: seeds giving any of them a noise seed near `i32::MAX` are passed over.
fn stone_seed(seed: Seed, i: u32) -> Seed {
    let near_max = |s: Seed| (s.0 >> 32) as i32 > i32::MAX - (1 << 24);
    let noises = |s: Seed| {
        [("relief", "bumps"), ("relief", "creases"), ("albedo", "mottle"), ("albedo", "veins")]
            .map(|(part, noise)| s.child(part).child(noise))
    };
    let mut s = seed.child("shape").index(u64::from(i));
    while noises(s).into_iter().any(near_max) {
        s = s.child("again");
    }
    s
}

fn build(p: &StonesParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let stones = p.count as u32;
    let spread = p.spread as f32;
    let (lo, hi) = (p.size_min as f32, p.size_max as f32);
    let (lo, hi) = (lo.min(hi), hi.max(lo));
    let stacking = p.stacking as f32;
    // The finest icosphere level that keeps the group within 40 000 triangles, at least 2
    // (Far is one level coarser).
    let budget = (40_000.0 / (20.0 * stones as f32)).log(4.0).floor() as i64;
    let detail_level = p.stone.detail.clamp(2, budget.max(2));
    let stone = BoulderParams {
        detail: if detail == Detail::Near { detail_level } else { (detail_level - 1).max(1) },
        ..p.stone.clone()
    };
    let mut mesh = TriMesh::default();
    let mut colour = Vec3::ZERO;
    for i in 0..stones {
        let mut rng = seed.child("stone").index(i as u64).rng();
        // The first is the largest, at the centre; the others smaller, around it.
        let size = if i == 0 { hi } else { lo * libm::powf(hi / lo, unit(&mut rng)) };
        let (azimuth, distance) = (TAU * unit(&mut rng), spread * libm::sqrtf(unit(&mut rng)));
        let spin = TAU * unit(&mut rng);
        let at = if i == 0 {
            Vec3::ZERO
        } else {
            Vec3::new(distance * libm::cosf(azimuth), distance * libm::sinf(azimuth), 0.0)
        };
        // A stone near the big one climbs onto it by `stacking` of its height.
        let climb = stacking * hi * (1.0 - (at.length() / (hi + size)).min(1.0));
        let tilt = Quat::from_rotation_x(stacking * between(&mut rng, -0.5, 0.5));
        let mut piece = boulder(&stone, stone_seed(seed, i));
        let to = glam::Affine3A::from_scale_rotation_translation(
            Vec3::splat(size),
            Quat::from_rotation_z(spin) * tilt,
            at + Vec3::Z * (climb - 0.1 * size),
        );
        piece = geom::transformed(&piece, to);
        colour += piece.colors.first().copied().unwrap_or(Vec3::splat(0.3));
        geom::append(&mut mesh, &piece);
    }
    // Nothing below the ground: stones sunk by their tilt are lifted.
    let lowest = mesh.positions.iter().map(|q| q.z).fold(0.0f32, f32::min);
    for q in &mut mesh.positions {
        q.z -= lowest;
    }
    let family = if hi < 0.2 { "limestone" } else { "granite" };
    let material = Material {
        family,
        base_color: colour / stones.max(1) as f32,
        roughness: 0.8,
        translucency: 0.0,
        params: Vec::new(),
    };
    plant([part("Stones", material, false, mesh)])
}
