//! What the built corals share: the palette and material, and the
//! assembly of a body (with its optional tentacles) into a plant of realistic size.

use glam::Vec3;
use rand::RngExt;
use strata_core::Seed;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Material, Part, Plant};

use super::tentacles::{TentacleParams, tentacles};

use crate::palette::PALETTE;

/// Corals stay within real sizes: their largest extent, in metres.
pub const SIZE: (f32, f32) = (0.1, 1.0);

pub fn coral_material(color: Vec3, translucency: f32) -> Material {
    crate::palette::material(color, 0.75, translucency)
}

/// One of the palette's colours, picked by the seed.
pub fn pick_color(seed: Seed) -> Vec3 {
    let mut rng = seed.child("color").rng();
    PALETTE[rng.random_range(0..PALETTE.len() as u32) as usize]
}

/// Unit vector at `azimuth` around z, `tilt` radians from straight up.
pub fn heading(azimuth: f32, tilt: f32) -> Vec3 {
    let (sa, ca) = libm::sincosf(azimuth);
    let (st, ct) = libm::sincosf(tilt);
    Vec3::new(st * ca, st * sa, ct)
}

/// `body` scaled about the origin (uniformly) so that its largest extent lies within [`SIZE`],
/// and lifted so that it rests on z = 0.
pub fn fit_size(body: &mut TriMesh) {
    let Some((lo, hi)) = body.bounds() else { return };
    let extent = (hi - lo).max_element();
    let scale = if extent > 0.0 { extent.clamp(SIZE.0, SIZE.1) / extent } else { 1.0 };
    for p in &mut body.positions {
        *p = (*p - Vec3::Z * lo.z) * scale;
    }
}

/// The coral of `body` (already sized, coloured and with normals) and, unless their density
/// is zero, the tentacles grown over it.
pub fn coral(body: TriMesh, color: Vec3, tentacle: &TentacleParams, seed: Seed, detail: Detail) -> Plant {
    let polyps = tentacles(&body, tentacle, seed.child("tentacles"), detail);
    let mut parts = vec![Part { name: "Body", material: coral_material(color, 0.1), double_sided: false, mesh: body }];
    if polyps.triangle_count() > 0 {
        let tint = polyps.colors.first().copied().unwrap_or(color);
        parts.push(Part { name: "Tentacles", material: coral_material(tint, 0.35), double_sided: false, mesh: polyps });
    }
    Plant { parts }
}

/// `color` varied per vertex: a little darker low down, paler toward the top (as living
/// tissue thins toward growing tips), by each vertex's height over `top`.
pub fn shade_by_height(mesh: &mut TriMesh, color: Vec3, paleness: f32) {
    let top = mesh.bounds().map_or(1.0, |(_, hi)| hi.z.max(1e-4));
    let pale = color.lerp(Vec3::splat(0.75), 0.6);
    mesh.colors = mesh
        .positions
        .iter()
        .map(|p| {
            let h = (p.z / top).clamp(0.0, 1.0);
            (color * (0.8 + 0.2 * h)).lerp(pale, paleness * h * h).clamp(Vec3::ZERO, Vec3::ONE)
        })
        .collect();
}
