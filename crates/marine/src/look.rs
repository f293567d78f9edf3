//! Materials of the sea life (the `shell`, `urchin`, `kelp` and `jellyfish` families) and
//! the small colour variations their meshes carry per vertex.

use glam::Vec3;
use strata_core::Rng;
use strata_mesh::TriMesh;
use strata_plants::Material;

use crate::random::signed;

pub fn material(family: &'static str, base_color: Vec3, roughness: f32, translucency: f32) -> Material {
    Material { family, base_color, roughness, translucency, params: Vec::new() }
}

/// `base` varied by up to `amount` in brightness and a third of that per channel: the
/// difference between two individuals of one species, not between two species.
pub fn vary(rng: &mut Rng, base: Vec3, amount: f32) -> Vec3 {
    let brightness = 1.0 + amount * signed(rng);
    let tint = Vec3::new(signed(rng), signed(rng), signed(rng)) * (amount / 3.0);
    (base * brightness * (Vec3::ONE + tint)).clamp(Vec3::ZERO, Vec3::ONE)
}

/// The colour at `t` (0..1) along a piecewise-linear ramp of evenly spaced `stops`: a
/// colour parameter as one number.
pub fn ramp(stops: &[Vec3], t: f32) -> Vec3 {
    let last = stops.len() - 1;
    let x = t.clamp(0.0, 1.0) * last as f32;
    let i = (x as usize).min(last.saturating_sub(1));
    stops[i].lerp(stops[(i + 1).min(last)], x - i as f32)
}

/// An individual's colour: the ramp at `t` moved by up to `spread` either way, then varied
/// by `amount` (see [`vary`]).
pub fn drawn(rng: &mut Rng, stops: &[Vec3], t: f32, spread: f32, amount: f32) -> Vec3 {
    let at = t + spread * signed(rng);
    vary(rng, ramp(stops, at), amount)
}

/// `mesh` with every vertex painted `color`.
pub fn painted(mut mesh: TriMesh, color: Vec3) -> TriMesh {
    strata_plants::geom::paint(&mut mesh, color);
    mesh
}

/// `mesh` painted from `base` at the ground to `tip` at its top, by height: the colour runs
/// from holdfast to tips across pieces whose own texture coordinates restart.
pub fn painted_by_height(mut mesh: TriMesh, base: Vec3, tip: Vec3) -> TriMesh {
    let top = mesh.bounds().map_or(1.0, |(_, hi)| hi.z.max(1e-6));
    mesh.colors = mesh.positions.iter().map(|p| base.lerp(tip, (p.z / top).clamp(0.0, 1.0))).collect();
    mesh
}

/// `mesh` painted from `base` to `tip` by its texture coordinate `v` (0..1): darker
/// holdfasts and paler tips of a blade.
pub fn painted_along(mut mesh: TriMesh, base: Vec3, tip: Vec3) -> TriMesh {
    mesh.colors = mesh.uvs.iter().map(|uv| base.lerp(tip, uv.y.clamp(0.0, 1.0))).collect();
    if mesh.colors.len() != mesh.positions.len() {
        mesh.colors = vec![base; mesh.positions.len()];
    }
    mesh
}
