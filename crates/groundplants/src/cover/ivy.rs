//! Ivy: creeping stems that wander out over a surface from one root, forking now and then,
//! with a heart-shaped leaf on a short stalk at every node, leaves turned up to the light.

use std::f32::consts::{FRAC_PI_2, PI, TAU};

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{part, plant};
use crate::look::{leaf, painted, painted_along, stem, vary};
use crate::paths::{across, curve, heading};
use crate::random::{between, signed, unit};

const MAX_NODES: usize = 1500;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct IvyParams {
    /// stems from the root
    #[param(range = 1..=12)]
    pub stems: i64,
    /// length of a stem, m
    #[param(range = 0.1..=3.0, unit = "m")]
    pub stem_length: f64,
    /// chance a node starts a side stem
    #[param(range = 0.0..=0.5)]
    pub fork_chance: f64,
    /// leaf length, m
    #[param(range = 0.01..=0.12, unit = "m")]
    pub leaf_size: f64,
    /// stem length between leaves, m
    #[param(range = 0.01..=0.3, unit = "m")]
    pub node_spacing: f64,
    /// how much stems meander, radians per node
    #[param(range = 0.0..=1.5)]
    pub wander: f64,
}

pub fn species() -> Species<IvyParams> {
    Species {
        name: "ivy",
        class: "ivy",
        description: "creeping ivy: wandering, forking stems with a heart-shaped leaf at every node",
        params: IvyParams {
            stems: 5,
            stem_length: 0.9,
            fork_chance: 0.15,
            leaf_size: 0.05,
            node_spacing: 0.06,
            wander: 0.35,
        },
        build,
    }
}

fn build(p: &IvyParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let stems = p.stems as u32;
    let stem_length = p.stem_length as f32;
    let fork_chance = p.fork_chance as f32;
    let leaf_size = p.leaf_size as f32;
    let spacing = (p.node_spacing as f32).max(stem_length / 200.0);
    let wander = p.wander as f32;
    let near = detail == Detail::Near;
    let dark = Vec3::new(0.03, 0.09, 0.03);
    let mut vines = TriMesh::default();
    let mut leaves = TriMesh::default();
    // Stems to grow: (start, heading, length); side stems join the list as they fork.
    let mut rng = seed.rng();
    let mut open: Vec<(Vec3, f32, f32)> = (0..stems)
        .map(|s| (Vec3::ZERO, TAU * (s as f32 + 0.5 * signed(&mut rng)) / stems as f32, stem_length))
        .collect();
    let mut index = 0u64;
    // The whole plant stops at this many nodes: the triangle budget.
    let mut nodes_left = MAX_NODES;
    while let Some((start, mut h, length)) = open.pop() {
        let mut rng = seed.child("stem").index(index).rng();
        index += 1;
        let nodes = ((length / spacing).ceil().max(1.0) as usize).min(nodes_left);
        nodes_left -= nodes;
        if nodes == 0 {
            break;
        }
        let mut path = vec![start];
        for n in 0..nodes {
            h += wander * signed(&mut rng);
            let last = *path.last().expect("a start");
            let node = last + Vec3::new(libm::cosf(h), libm::sinf(h), 0.0) * spacing;
            path.push(node);
            let side = if n % 2 == 0 { 1.0 } else { -1.0 };
            let shade = between(&mut rng, 1.0, 1.8);
            let colour = vary(&mut rng, dark * shade, 0.1);
            let fork = unit(&mut rng) < fork_chance && open.len() < 64 && length > 3.0 * spacing;
            if fork {
                open.insert(0, (node, h + side * 0.9, 0.5 * length));
            }
            // Far keeps every other leaf, larger by as much.
            if near || n % 2 == 0 {
                let size = leaf_size * between(&mut rng, 0.7, 1.2) * if near { 1.0 } else { 1.4 };
                let out = h + side * FRAC_PI_2 * 0.8;
                geom::append(&mut leaves, &heart(node, out, size, near, colour));
            }
        }
        // Far follows every other node.
        let last = path.len() - 1;
        let line: Vec<Vec3> =
            (0..=last).filter(|&i| near || i % 2 == 0 || i == last).map(|i| path[i] + Vec3::Z * 0.003).collect();
        let tube = geom::tube(&line, &vec![0.0025; line.len()], if near { 5 } else { 3 }, near);
        geom::append(&mut vines, &tube);
    }
    plant([
        part("Stem", stem(Vec3::new(0.12, 0.09, 0.05)), false, painted(vines, Vec3::new(0.12, 0.09, 0.05))),
        part("Leaves", leaf(dark * 1.4), true, leaves),
    ])
}

/// A heart-shaped leaf lying out from `at` toward `azimuth`, raised a little off the surface.
fn heart(at: Vec3, azimuth: f32, size: f32, near: bool, colour: Vec3) -> TriMesh {
    let (segments, across_quads) = if near { (6, 2) } else { (2, 1) };
    let path = curve(at + Vec3::Z * 0.004, size, segments, |t| heading(azimuth, FRAC_PI_2 - 0.35 * (1.0 - t)));
    // Widest near the stalk (the heart's lobes), pointed at the tip.
    let width = |t: f32| size * 0.9 * libm::sinf(PI * libm::powf(t.max(0.05), 0.55));
    let blade = geom::ribbon(&path, width, |_| across(azimuth), 0.25, across_quads);
    painted_along(blade, colour * 0.8, colour * 1.2)
}
