//! Fur: hair curves rooted on a mammal's furred parts, combed back along the body and down the
//! legs, each hair skinned with the joints of its root so that it follows every pose.
//!
//! The render draws them as Cycles curves. The ground truth leaves them out: a hair is far
//! thinner than a pixel, so depth, normals and segmentation describe the skin under the coat.

use glam::{Vec2, Vec3};
use rand::RngExt;
use strata_core::Seed;
use strata_mesh::skin::Influences;

use strata_creatures::{Creature, Template};

use crate::surface::Surface;

/// Control points per hair (a linear curve: root, two bends, tip).
pub const POINTS_PER_HAIR: usize = 4;

/// A coat of hairs in creature space (bind pose).
pub struct Fur {
    pub points: Vec<Vec3>,
    /// `widths` per point, m.
    pub widths: Vec<f32>,
    pub curve_vertex_counts: Vec<u32>,
    /// The root vertex's influences, repeated for each point of its hair.
    pub influences: Influences,
}

/// What a coat looks like.
#[derive(Clone, Copy, Debug)]
pub struct Coat {
    /// Hairs at most (the budget: roots are spread by area).
    pub hairs: usize,
    pub length: f32,
    /// Width at the root, m (tapering to a fifth at the tip).
    pub width: f32,
    /// How far hairs lie down along the body (0: straight out, 1: flat).
    pub lie: f32,
}

/// The coat of a template that has one: a big cat's short dense fur, a deer's a little longer.
pub fn coat_for(template: Template) -> Option<Coat> {
    match template {
        Template::Carnivore => Some(Coat { hairs: 0, length: 0.025, width: 0.0006, lie: 0.8 }),
        Template::Herbivore => Some(Coat { hairs: 0, length: 0.03, width: 0.0007, lie: 0.75 }),
        _ => None,
    }
}

/// Grows `coat` on the faces of `surface` whose part is furred.
pub fn grow(surface: &Surface, creature: &Creature, coat: &Coat, seed: Seed) -> Fur {
    let furred: Vec<bool> = creature.parts.iter().map(|p| p.look == "fur").collect();
    // Triangles of furred faces and their running area, for sampling by area.
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut cumulative: Vec<f32> = Vec::new();
    let mut total = 0.0;
    let mut start = 0;
    for (f, &count) in surface.face_vertex_counts.iter().enumerate() {
        let face = &surface.face_vertex_indices[start..start + count as usize];
        start += count as usize;
        if !furred.get(surface.face_parts[f] as usize).copied().unwrap_or(false) {
            continue;
        }
        for k in 1..face.len() - 1 {
            let t = [face[0], face[k], face[k + 1]];
            let [a, b, c] = t.map(|i| surface.positions[i as usize]);
            total += 0.5 * (b - a).cross(c - a).length();
            triangles.push(t);
            cumulative.push(total);
        }
    }
    let k = surface.influences.per_point;
    let mut fur = Fur {
        points: Vec::new(),
        widths: Vec::new(),
        curve_vertex_counts: Vec::new(),
        influences: Influences { per_point: k, joints: Vec::new(), weights: Vec::new() },
    };
    if triangles.is_empty() || coat.hairs == 0 {
        return fur;
    }
    let mut rng = seed.child("fur").rng();
    for _ in 0..coat.hairs {
        let pick = rng.random::<f32>() * total;
        let t = triangles[cumulative.partition_point(|&c| c < pick).min(triangles.len() - 1)];
        let (mut u, mut v) = (rng.random::<f32>(), rng.random::<f32>());
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        let [a, b, c] = t.map(|i| surface.positions[i as usize]);
        let [na, nb, nc] = t.map(|i| surface.normals[i as usize]);
        let root = a + (b - a) * u + (c - a) * v;
        let normal = (na * (1.0 - u - v) + nb * u + nc * v).normalize_or(Vec3::Z);
        // Combed towards the tail (-X) and down, within the surface's tangent plane.
        let comb = Vec3::new(-1.0, 0.0, -0.6);
        let along = (comb - normal * comb.dot(normal)).normalize_or(normal);
        let length = coat.length * (0.7 + 0.6 * rng.random::<f32>());
        let jitter = Vec2::new(rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5) * 0.3;
        let side = normal.cross(along).normalize_or(Vec3::Y);
        let mut p = root;
        for s in 0..POINTS_PER_HAIR {
            let f = s as f32 / (POINTS_PER_HAIR - 1) as f32;
            if s > 0 {
                // Out of the skin first, then lying down along the comb.
                let bend = coat.lie * f;
                let dir = (normal * (1.0 - bend) + along * bend + side * jitter.x + normal * jitter.y).normalize();
                p += dir * length / (POINTS_PER_HAIR - 1) as f32;
            }
            fur.points.push(p);
            fur.widths.push(coat.width * (1.0 - 0.8 * f));
        }
        fur.curve_vertex_counts.push(POINTS_PER_HAIR as u32);
        // The root corner nearest the sample lends its influences to the whole hair.
        let nearest = t[if u + v < 0.5 {
            0
        } else if u > v {
            1
        } else {
            2
        }] as usize;
        for _ in 0..POINTS_PER_HAIR {
            fur.influences.joints.extend_from_slice(&surface.influences.joints[nearest * k..(nearest + 1) * k]);
            fur.influences.weights.extend_from_slice(&surface.influences.weights[nearest * k..(nearest + 1) * k]);
        }
    }
    fur
}
