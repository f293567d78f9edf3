//! Twigs: small skeletons grown by the tree grower (more branched, finer), skinned, with
//! leaves on their nodes and tips; a few templates per tree are instanced on its outer
//! branches.

use glam::{Affine3A, Mat3, Vec3};
use rand::RngExt;
use strata_core::{Rng, Seed};
use strata_mesh::TriMesh;

use crate::Detail;
use crate::geom;
use crate::leaves::{self, LeafForm, LeafShape};
use crate::skeleton::{Growth, NONE, Skeleton, pick, turned};

/// Twig templates per plant.
pub const TEMPLATES: u64 = 5;

/// The leaves a twig carries.
#[derive(Clone, Copy, Debug)]
pub struct LeafSpec {
    pub form: LeafForm,
    /// Leaves per node.
    pub density: f32,
    pub color: Vec3,
    pub jitter: f32,
}

#[derive(Clone, Copy, Debug)]
pub struct TwigForm {
    pub length: f32,
    pub pts: u32,
    pub start: f32,
    pub density: f32,
    /// Downward pull (local -y is down once placed).
    pub pull: f32,
    pub size_decay: f32,
}

/// One twig template in its local frame: base at the origin, axis +z, up +y.
pub struct Twig {
    pub bark: TriMesh,
    pub leaves: TriMesh,
    /// Triangles this template has at `Detail::Near` (for the budget, at any detail).
    pub near_triangles: usize,
}

/// A local frame with `x` as the x axis and `z_hint` made perpendicular as the z axis.
pub fn frame(x: Vec3, z_hint: Vec3, origin: Vec3, scale: f32) -> Affine3A {
    let z = (z_hint - x * z_hint.dot(x)).try_normalize().unwrap_or_else(|| x.any_orthonormal_vector());
    let y = z.cross(x);
    Affine3A::from_mat3_translation(Mat3::from_cols(x, y, z) * scale, origin)
}

fn twig_skeleton(form: &TwigForm, rng: &mut Rng) -> Skeleton {
    let growth = Growth {
        step: form.length / form.pts as f32,
        trunk_warp: 0.12,
        trunk_pull: Vec3::NEG_Y * 0.08 * form.pull,
        branch_warp: 0.18,
        pull: Vec3::NEG_Y * 0.12 * form.pull,
        outward: 0.05,
        start: form.start,
        density: form.density,
        whorl: 1,
        angle: 0.8,
        child_length: form.size_decay,
        outgrowth: 0.5,
        levels: 2,
        ceiling: f32::MAX,
        floor: f32::MIN,
        max_nodes: 600,
    };
    let mut skeleton = Skeleton::default();
    skeleton.grow(rng, &growth, &[(Vec3::ZERO, Vec3::Z, form.length)]);
    skeleton.assign_radii(0.012 * form.length + 0.001, 0.0008, 2.3, 0.02);
    skeleton
}

/// Builds a twig template. Leaf slots are drawn the same way at every detail; `Far` keeps
/// about 15% of the leaves at 2.2 times the size (30% of the needle fascicles at 1.3), so
/// the foliage keeps its extent and most of its cover with far fewer triangles.
pub fn twig(form: &TwigForm, leaf: Option<&LeafSpec>, detail: Detail, seed: Seed) -> Twig {
    let near = detail == Detail::Near;
    let skeleton = twig_skeleton(form, &mut seed.child("skeleton").rng());
    // Far away a leafy twig's stem is sub-pixel: only bare twigs keep theirs.
    let bark = match (near, leaf) {
        (true, _) => skeleton.skin(|_| 4, 1, 0.0),
        (false, None) => skeleton.skin(|_| 3, 3, 0.0),
        (false, Some(_)) => TriMesh::default(),
    };
    let near_bark = skeleton.nodes.len() * 8;
    let Some(spec) = leaf else {
        return Twig { bark, leaves: TriMesh::default(), near_triangles: near_bark };
    };
    let mut rng = seed.child("leaves").rng();
    let library: Vec<TriMesh> = (0..3).map(|_| leaves::leaf(&spec.form, &mut rng)).collect();
    let near_leaf = leaves::leaf(&LeafForm { detail: Detail::Near, ..spec.form }, &mut seed.child("probe").rng());
    let needles = spec.form.shape == LeafShape::Needles;
    let children = skeleton.children();
    let mut mesh = TriMesh::default();
    let mut slots = 0usize;
    for (i, node) in skeleton.nodes.iter().enumerate() {
        if node.parent == NONE || node.pos.length() < 0.15 * form.length {
            continue;
        }
        let dir = skeleton.direction(i as u32);
        let tip = children[i].is_empty();
        let count = (spec.density + rng.random::<f32>()) as u32 + u32::from(tip);
        for k in 0..count {
            let azimuth = std::f32::consts::TAU * rng.random::<f32>();
            let lean = if tip && k == 0 {
                0.1
            } else if needles {
                0.45
            } else {
                0.75 + 0.4 * rng.random::<f32>()
            };
            let size = 0.8 + 0.4 * rng.random::<f32>();
            let variant = pick(&mut rng, library.len());
            let color = leaves::jitter_color(spec.color, spec.jitter, &mut rng);
            let keep_far = rng.random::<f32>() < if needles { 0.3 } else { 0.15 };
            slots += 1;
            if !near && !keep_far {
                continue;
            }
            let along = turned(dir, lean, azimuth);
            let scale = size
                * match (near, needles) {
                    (true, _) => 1.0,
                    (false, true) => 1.3,
                    (false, false) => 2.2,
                };
            let mut copy = geom::transformed(&library[variant], frame(along, Vec3::Y, node.pos, scale));
            geom::paint(&mut copy, color);
            geom::append(&mut mesh, &copy);
        }
    }
    Twig { bark, leaves: mesh, near_triangles: near_bark + slots * near_leaf.triangle_count() }
}

/// Where and how densely twigs are put on a skeleton.
#[derive(Clone, Copy, Debug)]
pub struct Placement {
    /// Chance that an eligible node carries a twig.
    pub density: f32,
    /// Nodes at most this thick are eligible.
    pub attach_radius: f32,
    /// Random turn of each twig away from its branch (0..1).
    pub rot_randomness: f32,
    /// Triangle budget of all twigs (counted at `Near`, so both details place the same).
    pub budget: usize,
    /// No twig starts below this height (they would hang into the ground).
    pub lowest: f32,
}

/// Instances the templates on the skeleton's thin nodes, appending to `bark` and `foliage`.
pub fn place(
    skeleton: &Skeleton,
    templates: &[Twig],
    placement: &Placement,
    rng: &mut Rng,
    mut bark: Option<&mut TriMesh>,
    foliage: &mut TriMesh,
) {
    if templates.is_empty() {
        return;
    }
    let mut chosen = Vec::new();
    for (i, node) in skeleton.nodes.iter().enumerate() {
        if node.parent == NONE || node.radius > placement.attach_radius || node.pos.z < placement.lowest {
            continue;
        }
        let draws = (rng.random::<f32>(), rng.random::<f32>(), rng.random::<f32>(), rng.random::<f32>());
        let template = pick(rng, templates.len());
        if draws.0 < placement.density {
            chosen.push((i as u32, template, draws));
        }
    }
    let mean = templates.iter().map(|t| t.near_triangles).sum::<usize>() / templates.len();
    let cap = (placement.budget / mean.max(1)).max(1);
    let stride = chosen.len().div_ceil(cap).max(1);
    let base = bark.as_ref().map_or(0, |b| b.triangle_count()) + foliage.triangle_count();
    for &(i, template, (_, turn, spin, size)) in chosen.iter().step_by(stride) {
        let dir = skeleton.direction(i);
        let axis = turned(dir, placement.rot_randomness * 1.2 * turn, std::f32::consts::TAU * spin);
        // Local y (the twig's up) toward the sky, turned about the axis by the randomness.
        let up = (Vec3::Z - axis * axis.z).try_normalize().unwrap_or(Vec3::X);
        let roll = placement.rot_randomness * (spin - 0.5) * std::f32::consts::PI;
        let up = up * libm::cosf(roll) + axis.cross(up) * libm::sinf(roll);
        let x = up.cross(axis);
        let to = Affine3A::from_mat3_translation(
            Mat3::from_cols(x, up, axis) * (0.8 + 0.4 * size),
            skeleton.nodes[i as usize].pos,
        );
        let twig = &templates[template];
        // The estimate above holds on average; this holds always.
        if foliage.triangle_count() + bark.as_ref().map_or(0, |b| b.triangle_count()) > placement.budget + base {
            break;
        }
        let stem = geom::transformed(&twig.bark, to);
        let mut leaves = geom::transformed(&twig.leaves, to);
        // A twig hanging into the ground is left off rather than clipped.
        if stem.positions.iter().chain(&leaves.positions).any(|p| p.z < 0.0) {
            continue;
        }
        if let Some(bark) = bark.as_deref_mut() {
            geom::append(bark, &stem);
        }
        if !leaves.positions.is_empty() {
            let shade = 0.9 + 0.2 * size;
            leaves.colors.iter_mut().for_each(|c| *c = (*c * shade).min(Vec3::ONE));
            geom::append(foliage, &leaves);
        }
    }
}
