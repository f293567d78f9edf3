//! What every simulated coral shares once its shape is grown: the coral palette and material,
//! per-vertex colour, its size, and its place on the origin.

use glam::Vec3;
use rand::RngExt;
use strata_core::Rng;
use strata_mesh::TriMesh;
use strata_plants::{Part, Plant};

use crate::palette::{PALETTE, material};

/// One palette colour, picked by `rng` and varied a little in brightness and hue.
pub fn pick_colour(rng: &mut Rng) -> Vec3 {
    let i = ((rng.random::<f32>() * PALETTE.len() as f32) as usize).min(PALETTE.len() - 1);
    let brightness = 0.85 + 0.3 * rng.random::<f32>();
    let tint = Vec3::new(rng.random::<f32>(), rng.random::<f32>(), rng.random::<f32>()) * 0.1 - 0.05;
    (PALETTE[i] * brightness * (Vec3::ONE + tint)).clamp(Vec3::ZERO, Vec3::splat(0.85))
}

/// A coral of one closed `Body` from a grown mesh: scaled uniformly so that its largest
/// extent (across or up) is `size` metres, centred over the origin and resting on the
/// ground, with outward normals and per-vertex colours `shade(vertex, height fraction)` times
/// `colour`.
pub fn coral(mut mesh: TriMesh, size: f32, colour: Vec3, shade: impl Fn(usize, f32) -> f32) -> Plant {
    let Some((lo, hi)) = mesh.bounds() else { return Plant::default() };
    let measured = (hi - lo).max_element();
    let scale = size / measured.max(1e-6);
    let anchor = Vec3::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), lo.z);
    for p in &mut mesh.positions {
        *p = (*p - anchor) * scale;
    }
    let height = ((hi.z - lo.z) * scale).max(1e-6);
    mesh.colors = (0..mesh.positions.len())
        .map(|i| (colour * shade(i, mesh.positions[i].z / height)).clamp(Vec3::ZERO, Vec3::ONE))
        .collect();
    mesh.compute_normals();
    Plant { parts: vec![Part { name: "Body", material: material(colour, 0.65, 0.1), double_sided: false, mesh }] }
}
