//! Trees and bushes: a skeleton (trunks, recursive branches, a colonised crown), skinned
//! with bark tubes, dressed with instanced twig templates and their leaves.

use glam::Vec3;
use rand::RngExt;
use strata_core::Seed;
use strata_mesh::TriMesh;

use crate::crown::{Crown, CrownShape};
use crate::leaves::{self, LeafForm, LeafShape};
use crate::params::{BarkParams, LeafParams, SkeletonParams, TwigParams};
use crate::skeleton::{Growth, Skeleton, turned};
use crate::twigs::{self, LeafSpec, Placement, TwigForm};
use crate::{Detail, Material, Part, Plant, geom};
use strata_core::preset::{clamp_count, clamp_real};

/// What a preset fixes beyond its parameters: the bark's hue and the material's species
/// index, and the triangle budget of its twigs at `Near`.
#[derive(Clone, Copy, Debug)]
pub struct Look {
    pub species: f32,
    /// Bark hue; scaled so its mean is the `bark_albedo` parameter.
    pub bark_tint: Vec3,
    /// The bark's material family (`bark`; the birch's own `birch_bark`).
    pub bark_family: &'static str,
    pub twig_budget: usize,
    /// Triangle budget of the branch tubes at `Near`.
    pub bark_budget: usize,
}

pub fn skeleton(p: &SkeletonParams, seed: Seed) -> Skeleton {
    let height = clamp_real(p.growth_height, 0.2..=40.0);
    let trunks = clamp_count(p.num_trunks, 1..=8);
    let start = clamp_real(p.branching_start, 0.0..=0.9);
    let growth = Growth {
        step: (height / 24.0).max(0.02),
        trunk_warp: clamp_real(p.trunk_warp, 0.0..=1.0) * 0.35,
        trunk_pull: Vec3::Z * 0.12,
        branch_warp: clamp_real(p.branch_warp, 0.0..=1.5) * 0.35,
        pull: Vec3::Z * clamp_real(p.pull_dir_vertical, -0.5..=0.5),
        outward: clamp_real(p.pull_dir_horizontal, -0.5..=0.5),
        start,
        density: clamp_real(p.branching_density, 0.0..=1.0),
        whorl: clamp_count(p.whorl_size, 1..=8),
        angle: clamp_real(p.branching_angle, 10.0..=100.0).to_radians(),
        child_length: clamp_real(p.branch_length, 0.05..=1.0),
        outgrowth: clamp_real(p.outgrowth, 0.0..=1.0),
        levels: 2,
        ceiling: height,
        floor: 0.05 * height,
        max_nodes: 8_000,
    };
    let mut rng = seed.child("paths").rng();
    let mut skeleton = Skeleton::default();
    let spread = if trunks > 1 { 0.04 * height } else { 0.0 };
    let stems: Vec<_> = (0..trunks)
        .map(|k| {
            let azimuth = std::f32::consts::TAU * (k as f32 + 0.3 * rng.random::<f32>()) / trunks as f32;
            let lean = if trunks > 1 { 0.25 + 0.15 * rng.random::<f32>() } else { 0.0 };
            let base = Vec3::new(libm::cosf(azimuth), libm::sinf(azimuth), 0.0) * spread;
            (base, turned(Vec3::Z, lean, azimuth), height * 0.9)
        })
        .collect();
    skeleton.grow(&mut rng, &growth, &stems);
    let crown = Crown {
        shape: CrownShape::from_index(clamp_count(p.space_colonization_shape, 0..=4)),
        bottom: height * (start + 0.1 * (1.0 - start)),
        top: height,
        radius: clamp_real(p.crown_radius, 0.1..=12.0),
    };
    let mut attractors =
        crown.attractors(&mut seed.child("attractors").rng(), clamp_count(p.attractor_count, 0..=4000));
    let step = (crown.radius.min(height) / 12.0).clamp(0.02, 0.6);
    let steps = clamp_count(p.colonization_steps, 0..=60);
    skeleton.colonize(&mut attractors, steps, step, (6.0 * step, 1.2 * step), 16_000);
    let root = clamp_real(p.branch_thickness, 0.003..=0.08) * height / (trunks as f32).sqrt();
    skeleton.assign_radii(root, 0.002_f32.min(root), 2.0, 0.015);
    skeleton
}

/// Twigs of a plant of `height`: never longer than a third of it, so a small shrub's twigs
/// do not reach past the shrub (or into the ground).
pub fn twig_form(p: &TwigParams, height: f32) -> TwigForm {
    TwigForm {
        length: clamp_real(p.twig_scale, 0.03..=1.5).min(0.3 * height + 0.05),
        pts: clamp_count(p.twig_pts, 3..=16),
        start: clamp_real(p.twig_branching_start, 0.0..=0.9),
        density: clamp_real(p.twig_branching_density, 0.0..=1.0),
        pull: clamp_real(p.twig_pull_factor, -1.0..=1.0),
        size_decay: clamp_real(p.twig_size_decay, 0.2..=0.9),
    }
}

pub fn leaf_spec(p: &LeafParams, detail: Detail) -> LeafSpec {
    let shape = LeafShape::from_index(clamp_count(p.leaf_shape, 0..=5));
    LeafSpec {
        form: LeafForm {
            shape,
            length: clamp_real(p.leaf_size, 0.01..=0.4),
            fold: clamp_real(p.leaf_fold, 0.0..=1.2),
            curl: clamp_real(p.leaf_curl, -1.5..=1.5),
            detail,
        },
        density: clamp_real(p.leaf_density, 0.1..=4.0),
        color: leaves::leaf_color(shape, clamp_real(p.autumn, 0.0..=1.0)),
        jitter: clamp_real(p.color_jitter, 0.0..=0.5),
    }
}

/// Tube sides for a branch of radius `r`: more on thick limbs, few on twigs and far away.
pub fn sides(r: f32, detail: Detail) -> u32 {
    match detail {
        Detail::Near => (4.0 + r * 60.0).min(16.0) as u32,
        Detail::Far => (3.0 + r * 10.0).min(6.0) as u32,
    }
}

/// The branch tubes: at `Near` as fine as the budget allows (coarser rings and fewer
/// nodes on very dense skeletons); at `Far` every third node, few sides, no thin twigs.
fn skin(skeleton: &Skeleton, detail: Detail, budget: usize) -> TriMesh {
    let thickest = skeleton.nodes.iter().map(|n| n.radius).fold(0.0, f32::max);
    let (tries, budget) = match detail {
        Detail::Near => ([(1, 1.0, 0.0), (2, 0.7, 0.0), (3, 0.5, 0.002), (4, 0.5, 0.004)], budget),
        Detail::Far => ([(3, 1.0, 0.004), (4, 0.7, 0.008), (6, 0.5, 0.016), (8, 0.5, 0.03)], budget / 12),
    };
    let mut mesh = TriMesh::default();
    for (stride, coarse, thin) in tries {
        let sides = |r| ((sides(r, detail) as f32 * coarse) as u32).max(3);
        mesh = skeleton.skin(sides, stride, f32::min(thin, 0.5 * thickest));
        if mesh.triangle_count() <= budget {
            break;
        }
    }
    mesh
}

pub fn bark_material(p: &BarkParams, look: &Look) -> Material {
    let tint = look.bark_tint / ((look.bark_tint.x + look.bark_tint.y + look.bark_tint.z) / 3.0);
    Material {
        family: look.bark_family,
        base_color: (tint * clamp_real(p.bark_albedo, 0.03..=0.7)).min(Vec3::ONE),
        roughness: 0.9,
        translucency: 0.0,
        params: vec![("furrow_scale", clamp_real(p.furrow_scale, 0.002..=0.5)), ("species", look.species)],
    }
}

pub fn leaf_material(color: Vec3) -> Material {
    Material { family: "leaf", base_color: color, roughness: 0.55, translucency: 0.4, params: vec![] }
}

/// The plant's parts from its meshes, skipping empty ones. Bark gets per-vertex colours
/// with a slight value variation by height so the parts always carry colours.
pub fn parts(bark: TriMesh, bark_material: Material, leaves: TriMesh, leaf_material: Material) -> Plant {
    let mut plant = Plant::default();
    if !bark.triangles.is_empty() {
        let mut mesh = bark;
        let base = bark_material.base_color;
        geom::paint(&mut mesh, base);
        for (c, p) in mesh.colors.iter_mut().zip(&mesh.positions) {
            *c = (*c * (0.9 + 0.1 * libm::cosf(p.z * 1.7))).min(Vec3::ONE);
        }
        plant.parts.push(Part { name: "Bark", material: bark_material, double_sided: false, mesh });
    }
    if !leaves.triangles.is_empty() {
        plant.parts.push(Part { name: "Leaves", material: leaf_material, double_sided: true, mesh: leaves });
    }
    plant
}

/// A tree or bush; `leaves` `None` builds it bare.
pub fn build(
    skeleton_params: &SkeletonParams,
    twig_params: &TwigParams,
    leaf_params: Option<&LeafParams>,
    bark_params: &BarkParams,
    look: &Look,
    seed: Seed,
    detail: Detail,
) -> Plant {
    let skeleton = skeleton(skeleton_params, seed.child("skeleton"));
    let mut bark = skin(&skeleton, detail, look.bark_budget);
    let form = twig_form(twig_params, clamp_real(skeleton_params.growth_height, 0.2..=40.0));
    let spec = leaf_params.map(|p| leaf_spec(p, detail));
    let templates: Vec<_> =
        (0..twigs::TEMPLATES).map(|k| twigs::twig(&form, spec.as_ref(), detail, seed.child("twig").index(k))).collect();
    let thinnest = skeleton.nodes.iter().map(|n| n.radius).fold(f32::MAX, f32::min);
    let placement = Placement {
        density: clamp_real(twig_params.twig_density, 0.0..=1.0),
        attach_radius: (thinnest * 4.0).max(0.15 * skeleton.nodes.first().map_or(0.0, |n| n.radius)),
        rot_randomness: clamp_real(twig_params.twig_rot_randomness, 0.0..=1.0),
        budget: look.twig_budget,
        lowest: 1.2 * form.length,
    };
    let mut foliage = TriMesh::default();
    // Far away twig stems are sub-pixel: only their leaves are kept.
    let twig_bark = if detail == Detail::Near { Some(&mut bark) } else { None };
    twigs::place(&skeleton, &templates, &placement, &mut seed.child("placement").rng(), twig_bark, &mut foliage);
    let color = spec.map_or(Vec3::new(0.06, 0.12, 0.03), |s| s.color);
    parts(bark, bark_material(bark_params, look), foliage, leaf_material(color))
}
