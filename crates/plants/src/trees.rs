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
    let p = &p.clamped();
    let height = p.growth_height as f32;
    let trunks = p.num_trunks as u32;
    let start = p.branching_start as f32;
    let growth = Growth {
        step: (height / 24.0).max(0.02),
        trunk_warp: p.trunk_warp as f32 * 0.35,
        trunk_pull: Vec3::Z * 0.12,
        branch_warp: p.branch_warp as f32 * 0.35,
        pull: Vec3::Z * p.pull_dir_vertical as f32,
        outward: p.pull_dir_horizontal as f32,
        start,
        density: p.branching_density as f32,
        whorl: p.whorl_size as u32,
        angle: (p.branching_angle as f32).to_radians(),
        child_length: p.branch_length as f32,
        outgrowth: p.outgrowth as f32,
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
        shape: CrownShape::from_index(p.space_colonization_shape as u32),
        bottom: height * (start + 0.1 * (1.0 - start)),
        top: height,
        radius: p.crown_radius as f32,
    };
    let mut attractors = crown.attractors(&mut seed.child("attractors").rng(), p.attractor_count as u32);
    let step = (crown.radius.min(height) / 12.0).clamp(0.02, 0.6);
    let steps = p.colonization_steps as u32;
    skeleton.colonize(&mut attractors, steps, step, (6.0 * step, 1.2 * step), 16_000);
    let root = p.branch_thickness as f32 * height / (trunks as f32).sqrt();
    skeleton.assign_radii(root, 0.002_f32.min(root), 2.0, 0.015);
    skeleton
}

/// Twigs of a plant of `height`: never longer than a third of it, so a small shrub's twigs
/// do not reach past the shrub (or into the ground).
pub fn twig_form(p: &TwigParams, height: f32) -> TwigForm {
    let p = &p.clamped();
    TwigForm {
        length: (p.twig_scale as f32).min(0.3 * height + 0.05),
        pts: p.twig_pts as u32,
        start: p.twig_branching_start as f32,
        density: p.twig_branching_density as f32,
        pull: p.twig_pull_factor as f32,
        size_decay: p.twig_size_decay as f32,
    }
}

pub fn leaf_spec(p: &LeafParams, detail: Detail) -> LeafSpec {
    let p = &p.clamped();
    let shape = LeafShape::from_index(p.leaf_shape as u32);
    LeafSpec {
        form: LeafForm {
            shape,
            length: p.leaf_size as f32,
            fold: p.leaf_fold as f32,
            curl: p.leaf_curl as f32,
            detail,
        },
        density: p.leaf_density as f32,
        color: leaves::leaf_color(shape, p.autumn as f32),
        jitter: p.color_jitter as f32,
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
    let p = &p.clamped();
    let tint = look.bark_tint / ((look.bark_tint.x + look.bark_tint.y + look.bark_tint.z) / 3.0);
    Material {
        family: look.bark_family,
        base_color: (tint * p.bark_albedo as f32).min(Vec3::ONE),
        roughness: 0.9,
        translucency: 0.0,
        params: vec![("furrow_scale", p.furrow_scale as f32), ("species", look.species)],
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
    let twig_params = &twig_params.clamped();
    let skeleton_params = &skeleton_params.clamped();
    let skeleton = skeleton(skeleton_params, seed.child("skeleton"));
    let mut bark = skin(&skeleton, detail, look.bark_budget);
    let form = twig_form(twig_params, skeleton_params.growth_height as f32);
    let spec = leaf_params.map(|p| leaf_spec(p, detail));
    let templates: Vec<_> =
        (0..twigs::TEMPLATES).map(|k| twigs::twig(&form, spec.as_ref(), detail, seed.child("twig").index(k))).collect();
    let thinnest = skeleton.nodes.iter().map(|n| n.radius).fold(f32::MAX, f32::min);
    let placement = Placement {
        density: twig_params.twig_density as f32,
        attach_radius: (thinnest * 4.0).max(0.15 * skeleton.nodes.first().map_or(0.0, |n| n.radius)),
        rot_randomness: twig_params.twig_rot_randomness as f32,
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
