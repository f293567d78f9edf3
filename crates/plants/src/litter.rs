//! Ground litter from the same leaves, twigs and needles as the trees: pieces dropped on a
//! disc, turned about z, curled as they dry, each lifted so that it rests on z = 0.

use glam::{Affine3A, Vec3};
use rand::RngExt;
use strata_core::{Rng, Seed};
use strata_mesh::TriMesh;

use crate::leaves::{self, LeafForm, LeafShape};
use crate::params::LitterParams;
use crate::skeleton::pick;
use crate::trees::{self, Look};
use crate::twigs::{self, TwigForm};
use crate::{Detail, Plant, geom};

/// What lies in the patch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Piece {
    Leaves,
    Twigs,
    Needles,
}

/// Dried colour: from fresh-fallen yellow-brown to dark, weathered brown.
fn dry_color(dryness: f32, twigs: bool) -> Vec3 {
    if twigs {
        Vec3::new(0.16, 0.12, 0.09).lerp(Vec3::new(0.09, 0.075, 0.06), dryness)
    } else {
        Vec3::new(0.24, 0.15, 0.05).lerp(Vec3::new(0.09, 0.055, 0.03), dryness)
    }
}

/// A random pose on the patch: a point in the disc of `radius`, a turn about z, a small tilt.
fn pose(rng: &mut Rng, radius: f32) -> Affine3A {
    let r = radius * rng.random::<f32>().sqrt();
    let a = std::f32::consts::TAU * rng.random::<f32>();
    let turn = std::f32::consts::TAU * rng.random::<f32>();
    let tilt = 0.25 * (rng.random::<f32>() - 0.5);
    Affine3A::from_translation(Vec3::new(r * libm::cosf(a), r * libm::sinf(a), 0.0))
        * Affine3A::from_rotation_z(turn)
        * Affine3A::from_rotation_x(tilt)
}

/// `mesh` lifted so its lowest point is at `z`.
fn rest_at(mut mesh: TriMesh, z: f32) -> TriMesh {
    let low = mesh.positions.iter().map(|p| p.z).fold(f32::MAX, f32::min);
    mesh.positions.iter_mut().for_each(|p| p.z += z - low);
    mesh
}

pub fn build(p: &LitterParams, piece: Piece, look: &Look, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let radius = p.patch_radius as f32;
    let count = p.count as u32;
    let size = p.piece_size as f32;
    let curl = p.curl as f32;
    let dryness = p.dryness as f32;
    let mut rng = seed.child("pieces").rng();
    let (mut bark, mut foliage) = (TriMesh::default(), TriMesh::default());
    let color = dry_color(dryness, piece == Piece::Twigs);
    for i in 0..count {
        let at = pose(&mut rng, radius);
        // Later pieces lie a little higher: a loose pile, a few millimetres per layer.
        let layer = 0.0015 * (i as f32 / count as f32) * (count as f32).sqrt();
        match piece {
            Piece::Leaves => {
                let shapes = [LeafShape::Ovate, LeafShape::Maple, LeafShape::Serrated, LeafShape::Ginkgo];
                let form = LeafForm {
                    shape: shapes[pick(&mut rng, shapes.len())],
                    length: size * (0.7 + 0.6 * rng.random::<f32>()),
                    fold: 0.1 + 0.3 * curl * rng.random::<f32>(),
                    // Drying leaves curl up at the tip (negative bends it up).
                    curl: -0.6 * curl * (0.3 + 0.7 * rng.random::<f32>()),
                    detail,
                };
                let mut leaf = rest_at(geom::transformed(&leaves::leaf(&form, &mut rng), at), layer);
                geom::paint(&mut leaf, leaves::jitter_color(color, 0.25, &mut rng));
                geom::append(&mut foliage, &leaf);
            }
            Piece::Needles => {
                for _ in 0..5 {
                    let dir = Vec3::new(rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5, 0.0)
                        .try_normalize()
                        .unwrap_or(Vec3::X);
                    let offset = Vec3::new(rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5, 0.0) * size;
                    let bend = curl * (rng.random::<f32>() - 0.5);
                    let length = size * (0.8 + 0.4 * rng.random::<f32>());
                    let needle = leaves::needle(offset, dir, length, 0.4, bend, detail);
                    let mut needle = rest_at(geom::transformed(&needle, at), layer);
                    geom::paint(&mut needle, leaves::jitter_color(color, 0.2, &mut rng));
                    geom::append(&mut foliage, &needle);
                }
            }
            Piece::Twigs => {
                let form = TwigForm {
                    length: size * (0.7 + 0.6 * rng.random::<f32>()),
                    pts: 6,
                    start: 0.2,
                    density: 0.5,
                    pull: curl,
                    size_decay: 0.5,
                };
                let twig = twigs::twig(&form, None, detail, seed.child("twig").index(i as u64));
                // Lay the twig down (its axis along x), flatten its spread, rest it.
                let down = Affine3A::from_rotation_y(std::f32::consts::FRAC_PI_2)
                    * Affine3A::from_scale(Vec3::new(0.35, 1.0, 1.0));
                let lying = rest_at(geom::transformed(&twig.bark, at * down), layer);
                geom::append(&mut bark, &lying);
            }
        }
    }
    let material = trees::bark_material(&crate::params::BarkParams { bark_albedo: 0.12, furrow_scale: 0.01 }, look);
    let bark_material = crate::Material { base_color: color, ..material };
    trees::parts(bark, bark_material, foliage, trees::leaf_material(color))
}
