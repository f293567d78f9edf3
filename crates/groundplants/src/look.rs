//! Materials of the ground plants and the small per-vertex colour variation they carry.

use glam::Vec3;
use strata_core::Rng;
use strata_mesh::TriMesh;
use strata_plants::Material;

use crate::random::{signed, unit};

fn material(family: &'static str, base_color: Vec3, roughness: f32, translucency: f32) -> Material {
    Material { family, base_color, roughness, translucency, params: Vec::new() }
}

/// Green leaves, grass blades and fern leaflets: thin and translucent.
pub fn leaf(color: Vec3) -> Material {
    material("leaf", color, 0.55, 0.4)
}

pub fn petal(color: Vec3) -> Material {
    material("petal", color, 0.5, 0.5)
}

pub fn stem(color: Vec3) -> Material {
    material("stem", color, 0.6, 0.15)
}

/// Waxy cactus skin.
pub fn cactus(color: Vec3) -> Material {
    material("cactus", color, 0.5, 0.05)
}

pub fn spine(color: Vec3) -> Material {
    material("spine", color, 0.6, 0.1)
}

pub fn mushroom(color: Vec3) -> Material {
    material("mushroom", color, 0.6, 0.1)
}

pub fn bark(color: Vec3) -> Material {
    material("bark", color, 0.8, 0.0)
}

pub fn moss(color: Vec3) -> Material {
    material("moss", color, 0.9, 0.2)
}

/// `base` varied by up to `amount` in brightness and a third of that per channel: the
/// difference between two blades of one tuft, not between two species.
pub fn vary(rng: &mut Rng, base: Vec3, amount: f32) -> Vec3 {
    let brightness = 1.0 + amount * signed(rng);
    let tint = Vec3::new(signed(rng), signed(rng), signed(rng)) * (amount / 3.0);
    (base * brightness * (Vec3::ONE + tint)).clamp(Vec3::ZERO, Vec3::ONE)
}

/// One of `palette`, picked by the seed (a flower's or a mushroom's colour variant).
pub fn pick(rng: &mut Rng, palette: &[Vec3]) -> Vec3 {
    let i = ((unit(rng) * palette.len() as f32) as usize).min(palette.len() - 1);
    palette[i]
}

/// `mesh` with every vertex painted `color`.
pub fn painted(mut mesh: TriMesh, color: Vec3) -> TriMesh {
    strata_plants::geom::paint(&mut mesh, color);
    mesh
}

/// `mesh` painted from `base` colour at its vertices' `from` fraction to `tip`, by the
/// ribbon's v coordinate (0 at the base, 1 at the tip): darker blade bases, paler tips.
pub fn painted_along(mut mesh: TriMesh, base: Vec3, tip: Vec3) -> TriMesh {
    mesh.colors = mesh.uvs.iter().map(|uv| base.lerp(tip, uv.y.clamp(0.0, 1.0))).collect();
    if mesh.colors.len() != mesh.positions.len() {
        mesh.colors = vec![base; mesh.positions.len()];
    }
    mesh
}
