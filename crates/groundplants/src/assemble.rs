//! Plants put together from parts: empty meshes left out, degenerate faces dropped, and the
//! whole scaled into the size range its generator promises.

use glam::Vec3;
use strata_mesh::TriMesh;
use strata_plants::{Material, Part, Plant, geom};

/// A part, or `None` when its mesh has no triangle left (a plant never has an empty part).
pub fn part(name: &'static str, material: Material, double_sided: bool, mut mesh: TriMesh) -> Option<Part> {
    geom::drop_degenerate(&mut mesh);
    (mesh.triangle_count() > 0).then_some(Part { name, material, double_sided, mesh })
}

/// The plant of the non-empty parts.
pub fn plant(parts: impl IntoIterator<Item = Option<Part>>) -> Plant {
    Plant { parts: parts.into_iter().flatten().collect() }
}

/// Which extent of a plant its size range is about.
#[derive(Clone, Copy, Debug)]
pub enum Measure {
    /// Top above the ground.
    Height,
    /// Largest horizontal extent (lying cones, moss cushions).
    Across,
}

impl Measure {
    pub fn of(self, plant: &Plant) -> f32 {
        let Some((lo, hi)) = plant.bounds() else { return 0.0 };
        match self {
            Measure::Height => hi.z,
            Measure::Across => (hi.x - lo.x).max(hi.y - lo.y),
        }
    }
}

/// Scales `plant` about the origin (uniformly: shapes keep their proportions) so that its
/// `measure` lies within `lo..=hi`; plants already inside are left alone. (Texture
/// coordinates are kept: the scale is never far from 1.)
pub fn fit(plant: &mut Plant, measure: Measure, lo: f32, hi: f32) {
    let size = measure.of(plant);
    if size <= 0.0 || (lo..=hi).contains(&size) {
        return;
    }
    let scale = size.clamp(lo, hi) / size;
    for part in &mut plant.parts {
        for p in &mut part.mesh.positions {
            *p *= scale;
        }
    }
}

/// Lifts or lowers `plant` so that its lowest point rests on z = 0.
pub fn rest_on_ground(plant: &mut Plant) {
    let Some((lo, _)) = plant.bounds() else { return };
    for part in &mut plant.parts {
        for p in &mut part.mesh.positions {
            *p -= Vec3::Z * lo.z;
        }
    }
}
