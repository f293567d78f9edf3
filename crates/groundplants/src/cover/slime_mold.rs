//! Slime mold: a plasmodium's network of veins fanning out over a surface from where it
//! started, each vein forking into thinner ones and swelling into a fan at its tip.

use std::f32::consts::TAU;
use std::ops::RangeInclusive;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor, clamp_count as count, clamp_real as real};
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{part, plant};
use crate::look::{mushroom, painted};
use crate::random::{between, signed};

const VEINS: RangeInclusive<i64> = 1..=16;
const LEVELS: RangeInclusive<i64> = 1..=5;
const LENGTH: RangeInclusive<f64> = 0.01..=0.5;
const RADIUS: RangeInclusive<f64> = 0.0005..=0.01;
const FORK_ANGLE_DEG: RangeInclusive<f64> = 5.0..=80.0;
const WANDER: RangeInclusive<f64> = 0.0..=1.0;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlimeMoldParams {
    pub veins: i64,
    pub levels: i64,
    pub length: f64,
    pub radius: f64,
    pub fork_angle_deg: f64,
    pub wander: f64,
}

impl Params for SlimeMoldParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.integer("veins", self.veins, VEINS, "veins leaving the centre");
        v.integer("levels", self.levels, LEVELS, "times each vein forks in two");
        v.number("length", self.length, LENGTH, "length of a first vein, m (each fork 0.7 of its parent's)");
        v.number("radius", self.radius, RADIUS, "radius of a first vein, m");
        v.number("fork_angle_deg", self.fork_angle_deg, FORK_ANGLE_DEG, "angle between a fork's two veins");
        v.number("wander", self.wander, WANDER, "how much veins meander");
    }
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
    let veins = count(p.veins, VEINS);
    let levels = count(p.levels, LEVELS);
    let length = real(p.length, LENGTH);
    let radius = real(p.radius, RADIUS);
    let fork = (real(p.fork_angle_deg, FORK_ANGLE_DEG)).to_radians();
    let wander = real(p.wander, WANDER);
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
