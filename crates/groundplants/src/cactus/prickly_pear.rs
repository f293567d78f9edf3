//! Prickly pear (Opuntia): flat oval pads, each growing new pads from its upper rim at an
//! angle, spines on both faces; after Infinigen's Prickly Pear Cactus parameters.

use std::f32::consts::{PI, TAU};

use glam::{Quat, Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use super::spines::{Areole, SpineParams, spines};
use crate::assemble::{Measure, fit, part, plant};
use crate::loft::sweep;
use crate::look::{cactus, painted, spine, vary};
use crate::paths::{across, heading};
use crate::random::{between, signed, unit};

pub const HEIGHT_RANGE: (f32, f32) = (0.5, 1.8);

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct PricklyPearParams {
    /// length of the first pad, metres
    #[param(range = 0.12..=0.4, default = 0.26, unit = "m")]
    pub leaf_profile_curve_height: f64,
    /// pad width over length
    #[param(range = 0.4..=0.9, default = 0.65)]
    pub leaf_profile_curve_width: f64,
    /// pad thickness over width
    #[param(range = 0.06..=0.25, default = 0.12)]
    pub pad_thickness: f64,
    /// size of a pad over its parent's
    #[param(range = 0.55..=1.0, default = 0.85)]
    pub leaf_instance_scale_ratio: f64,
    /// angle of a new pad from its parent's axis, radians
    #[param(range = 0.2..=1.0, default = 0.5, unit = "rad")]
    pub leaf_instance_placement_angles: f64,
    /// pads
    #[param(range = 2..=24, default = 10)]
    pub leaf_instance_count: i64,
    #[param(section, default = SpineParams::new(0.6, 3, 0.025))]
    pub spikes: SpineParams,
}

pub fn species() -> Species<PricklyPearParams> {
    Species {
        name: "cactus_prickly_pear",
        class: "cactus",
        description: "a prickly pear: flat oval pads branching from each other, spiny on both faces",
        params: PricklyPearParams::default(),
        build,
    }
}

/// One pad: from `base` along the unit `axis`, flat across `width_dir` (the face normal is
/// `axis x width_dir`).
#[derive(Clone, Copy, Debug)]
struct Pad {
    base: Vec3,
    axis: Vec3,
    width_dir: Vec3,
    length: f32,
}

/// The pad's half-width at `s` (0..1 along it) over its length: an egg, widest past the
/// middle.
fn outline(s: f32) -> f32 {
    0.5 * libm::powf(libm::sinf(PI * libm::powf(s, 0.8)).max(0.0), 0.6)
}

fn build(p: &PricklyPearParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let width = p.leaf_profile_curve_width as f32;
    let thickness = p.pad_thickness as f32;
    let pads = grow(p, seed);
    let (rings, around) = match detail {
        Detail::Near => (14, 16),
        Detail::Far => (5, 6),
    };
    let mut skin = TriMesh::default();
    let mut areoles = Vec::new();
    for pad in &pads {
        let path: Vec<Vec3> =
            (1..=rings).map(|i| pad.base + pad.axis * pad.length * i as f32 / (rings + 1) as f32).collect();
        let half: Vec<f32> = (1..=rings).map(|i| pad.length * width * outline(i as f32 / (rings + 1) as f32)).collect();
        let side = pad.width_dir;
        let mesh = sweep(
            &path,
            side,
            around,
            |i, a| Vec2::new(libm::cosf(a) * half[i], libm::sinf(a) * half[i] * thickness),
            pad.base,
            pad.base + pad.axis * pad.length,
        );
        // Areoles on both faces: every other ring, every other face vertex, staggered; those
        // towards the pad's tip (its top cap) always carry spines.
        let crown_from = (rings - 1) as f32 * (1.0 - p.spikes.top_cap());
        for i in (1..rings as usize - 1).step_by(2) {
            for k in 0..around as usize {
                let a = TAU * k as f32 / around as f32;
                if (k + i / 2) % 2 != 0 || libm::fabsf(libm::sinf(a)) < 0.5 {
                    continue;
                }
                let v = i * around as usize + k;
                areoles.push(Areole { at: mesh.positions[v], normal: mesh.normals[v], crown: i as f32 >= crown_from });
            }
        }
        geom::append(&mut skin, &mesh);
    }
    let green = vary(&mut seed.child("colour").rng(), super::SKIN * Vec3::new(1.0, 1.15, 0.9), 0.15);
    let needles = spines(&p.spikes, &areoles, 30_000, seed.child("spines"), detail);
    let mut plant = plant([
        part("Body", cactus(green), false, painted(skin, green)),
        part("Spines", spine(super::SPINE), false, needles),
    ]);
    fit(&mut plant, Measure::Height, HEIGHT_RANGE.0, HEIGHT_RANGE.1);
    plant
}

/// The pads, parents before children: a root pad (sometimes two) from the ground, then pads
/// from the upper rims of earlier ones, breadth first.
fn grow(p: &PricklyPearParams, seed: Seed) -> Vec<Pad> {
    let p = &p.clamped();
    let first = p.leaf_profile_curve_height as f32;
    let width = p.leaf_profile_curve_width as f32;
    let ratio = p.leaf_instance_scale_ratio as f32;
    let angle = p.leaf_instance_placement_angles as f32;
    let total = p.leaf_instance_count as u32 as usize;
    let mut rng = seed.child("pads").rng();
    let azimuth = TAU * unit(&mut rng);
    let root = Pad {
        base: Vec3::ZERO,
        axis: heading(azimuth, 0.25 * unit(&mut rng)),
        width_dir: across(azimuth + 1.57),
        length: first,
    };
    let mut pads = vec![Pad { width_dir: orthogonal(root.width_dir, root.axis), ..root }];
    let mut parent = 0;
    while pads.len() < total && parent < pads.len() {
        let of = pads[parent];
        let children = if parent == 0 { 2 } else { 1 + (unit(&mut rng) * 2.0) as usize };
        for c in 0..children {
            if pads.len() >= total {
                break;
            }
            let normal = of.axis.cross(of.width_dir);
            let side = if c % 2 == 0 { 1.0 } else { -1.0 } * between(&mut rng, 0.4, 1.0);
            let s = between(&mut rng, 0.7, 0.85);
            let base = of.base + of.axis * of.length * s + of.width_dir * side * of.length * width * outline(s) * 0.8;
            let mut axis =
                Quat::from_axis_angle(normal, -side.signum() * angle * between(&mut rng, 0.6, 1.2)) * of.axis;
            // Pads grow upward: an axis sinking below 10 degrees above the horizon is raised.
            if axis.z < 0.17 {
                axis = (axis.with_z(0.0).normalize_or(Vec3::X) + Vec3::Z * 0.4).normalize();
            }
            let twist = Quat::from_axis_angle(axis, between(&mut rng, 0.3, 1.2) * signed(&mut rng).signum());
            let width_dir = orthogonal(twist * of.width_dir, axis);
            let length = of.length * ratio * between(&mut rng, 0.9, 1.1);
            pads.push(Pad { base, axis, width_dir, length });
        }
        parent += 1;
    }
    pads
}

/// `v` made perpendicular to the unit `axis` (and unit).
fn orthogonal(v: Vec3, axis: Vec3) -> Vec3 {
    (v - axis * v.dot(axis)).try_normalize().unwrap_or_else(|| axis.any_orthonormal_vector())
}
