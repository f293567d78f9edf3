//! Star coral (Montastraea, boulder star coral), after Infinigen's `StarBaseCoralFactory`: a
//! rounded dome (its sphere raised 0.25-0.5 of a radius out of the floor) whose surface is
//! tiled by polyp cups, each a pit ringed by a raised rim (its dual mesh's separated faces,
//! each scaled 0.9-1.2 and pushed in).

use std::f32::consts::PI;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_assets::icosphere::icosphere;
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::{TriMesh, box_uvs};
use strata_plants::{Detail, Plant, Species};

use super::look::{coral, fit_size, pick_color, shade_by_height};
use super::random::between;
use super::tentacles::TentacleParams;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct StarCoralParams {
    /// dome radius, m
    #[param(range = 0.05..=0.5, unit = "m")]
    pub radius: f64,
    /// how far the sphere's centre stands above the floor, radii
    #[param(range = 0.0..=0.9)]
    pub rise: f64,
    /// polyp cups over the whole sphere
    #[param(range = 12..=600)]
    pub cups: i64,
    /// depth of a cup's pit, radii of the dome
    #[param(range = 0.0..=0.15)]
    pub cup_depth: f64,
    /// height of a cup's rim, radii of the dome
    #[param(range = 0.0..=0.1)]
    pub rim_height: f64,
    /// lumpiness of the dome (the dual mesh's perturbation)
    #[param(range = 0.0..=0.3)]
    pub perturb: f64,
}

pub fn star_coral() -> Species<StarCoralParams> {
    Species {
        name: "star_coral",
        class: "coral",
        description: "a boulder star coral: a rounded dome tiled with ringed polyp cups",
        params: StarCoralParams {
            radius: 0.3,
            rise: 0.35,
            cups: 220,
            cup_depth: 0.035,
            rim_height: 0.02,
            perturb: 0.1,
        },
        build,
    }
}

fn build(p: &StarCoralParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let radius = p.radius as f32;
    let rise = p.rise as f32;
    let cups = p.cups as u32 as usize;
    let depth = p.cup_depth as f32;
    let rim = p.rim_height as f32;
    let perturb = p.perturb as f32;
    let sphere = icosphere(if detail == Detail::Near { 5 } else { 4 });
    // Cup centres on a Fibonacci sphere; a cup's size is the spacing between them.
    let centres: Vec<Vec3> = (0..cups)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f32 + 0.5) / cups as f32;
            let ring = libm::sqrtf((1.0 - z * z).max(0.0));
            let (s, c) = libm::sincosf(2.399_963 * i as f32);
            Vec3::new(ring * c, ring * s, z)
        })
        .collect();
    let spacing = libm::sqrtf(4.0 * PI / cups as f32);
    let mut rng = seed.rng();
    let lumps: Vec<(Vec3, f32)> = (0..6)
        .map(|_| {
            let d = Vec3::new(between(&mut rng, -1.0, 1.0), between(&mut rng, -1.0, 1.0), between(&mut rng, -1.0, 1.0));
            (d.normalize_or(Vec3::Z), between(&mut rng, -1.0, 1.0))
        })
        .collect();
    let floor = -rise;
    let positions: Vec<Vec3> = sphere
        .directions
        .iter()
        .map(|&d| {
            let nearest = centres.iter().map(|c| d.dot(*c)).fold(-1.0f32, f32::max);
            let s = libm::acosf(nearest.clamp(-1.0, 1.0)) / (0.5 * spacing);
            // A pit in the middle of each cup, a rim where cups meet.
            let cup = -depth * (1.0 - s * s).max(0.0) + rim * libm::expf(-((s - 1.0) / 0.25).powi(2));
            let lump: f32 = lumps.iter().map(|(l, a)| a * libm::expf(-4.0 * (1.0 - d.dot(*l)))).sum();
            let r = 1.0 + cup + perturb * 0.3 * lump;
            let q = d * r;
            // The sphere stands on the floor: what lies below it is pressed flat.
            Vec3::new(q.x, q.y, q.z.max(floor)) * radius
        })
        .collect();
    let mut body = TriMesh { positions, triangles: sphere.triangles, ..TriMesh::default() };
    body.compute_normals();
    fit_size(&mut body);
    body.uvs = box_uvs(&body.positions, &body.normals);
    let color = pick_color(seed);
    shade_by_height(&mut body, color, 0.3);
    // Tentacles keep to thin branches: a dome has none.
    let none = TentacleParams { density: 0.0, ..TentacleParams::default() };
    coral(body, color, &none, seed, detail)
}
