//! Slime mold: a plasmodium's network of veins fanning out over a surface from where it
//! started, each vein forking into thinner ones and swelling into a fan at its tip.

use std::f32::consts::TAU;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{part, plant};
use crate::look::{mushroom, painted};
use crate::random::{between, signed};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct SlimeMoldParams {
    /// veins leaving the centre
    #[param(range = 1..=16)]
    pub veins: i64,
    /// times each vein forks in two
    #[param(range = 1..=5)]
    pub levels: i64,
    /// length of a first vein, m (each fork 0.7 of its parent's)
    #[param(range = 0.01..=0.5)]
    pub length: f64,
    /// radius of a first vein, m
    #[param(range = 0.0005..=0.01, unit = "m")]
    pub radius: f64,
    /// angle between a fork's two veins
    #[param(range = 5.0..=80.0, unit = "deg")]
    pub fork_angle_deg: f64,
    /// how much veins meander
    #[param(range = 0.0..=1.0)]
    pub wander: f64,
}

pub fn species() -> Species<SlimeMoldParams> {
    Species {
        name: "slime_mold",
        class: "slime_mold",
        description: "a yellow slime mold network of forking veins spread over a surface",
        params: SlimeMoldParams {
            veins: 6,
            levels: 3,
            length: 0.08,
            radius: 0.0025,
            fork_angle_deg: 45.0,
            wander: 0.35,
        },
        build,
    }
}

fn build(p: &SlimeMoldParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let veins = p.veins as u32;
    let levels = p.levels as u32;
    let length = p.length as f32;
    let radius = p.radius as f32;
    let fork = (p.fork_angle_deg as f32).to_radians();
    let wander = p.wander as f32;
    let (segments, sides) = if detail == Detail::Near { (8, 6) } else { (2, 3) };
    let mut rng = seed.rng();
    let yellow = Vec3::new(0.75, 0.55, 0.05) * between(&mut rng, 0.85, 1.1);
    let mut mesh = TriMesh::default();
    // Veins grown breadth first: (start, heading, level).
    let mut open: Vec<(Vec3, f32, u32)> =
        (0..veins).map(|v| (Vec3::ZERO, TAU * (v as f32 + 0.5 * signed(&mut rng)) / veins as f32, 0)).collect();
    let mut index = 0u64;
    while let Some((start, heading, level)) = open.pop() {
        let mut rng = seed.child("vein").index(index).rng();
        index += 1;
        let scale = libm::powf(0.7, level as f32);
        let (vein_length, vein_radius) = (length * scale, (radius * scale).max(0.0004));
        let mut path = vec![start];
        let mut h = heading;
        for _ in 0..segments {
            h += wander * 0.6 * signed(&mut rng);
            let last = *path.last().expect("a start");
            path.push(last + Vec3::new(libm::cosf(h), libm::sinf(h), 0.0) * vein_length / segments as f32);
        }
        // Flattened veins: a tube lying on the surface, squashed to half its height.
        let lie = |q: Vec3| Vec3::new(q.x, q.y, vein_radius * 0.5);
        let line: Vec<Vec3> = path.iter().map(|&q| lie(q)).collect();
        let radii: Vec<f32> = (0..line.len()).map(|i| vein_radius * (1.0 - 0.3 * i as f32 / segments as f32)).collect();
        let mut tube = geom::tube(&line, &radii, sides, true);
        for q in &mut tube.positions {
            q.z = 0.5 * q.z.max(0.0);
        }
        geom::append(&mut mesh, &tube);
        let end = *path.last().expect("a vein");
        if level + 1 < levels {
            let spread = fork * between(&mut rng, 0.7, 1.2);
            open.insert(0, (end, h - 0.5 * spread, level + 1));
            open.insert(0, (end, h + 0.5 * spread, level + 1));
        }
    }
    plant([part("Plasmodium", mushroom(yellow), false, painted(mesh, yellow))])
}
