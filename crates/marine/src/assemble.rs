//! Sea life put together from parts: empty meshes left out, degenerate faces dropped, the
//! whole scaled to the size its generator promises and set on the ground (or centred).

use glam::{Affine3A, Vec3};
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

/// Which extent of an asset its size range is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measure {
    /// Top above the ground (kelp, seaweed).
    Height,
    /// Largest side of the bounding box (shells, snails).
    Longest,
    /// Largest horizontal extent of one part (an urchin's body without spines, a jellyfish's cap).
    PartAcross(&'static str),
}

impl Measure {
    pub fn of(self, plant: &Plant) -> f32 {
        let bounds = match self {
            Measure::PartAcross(name) => plant.parts.iter().find(|p| p.name == name).and_then(|p| p.mesh.bounds()),
            _ => plant.bounds(),
        };
        let Some((lo, hi)) = bounds else { return 0.0 };
        let extent = hi - lo;
        match self {
            Measure::Height => hi.z,
            Measure::Longest => extent.max_element(),
            Measure::PartAcross(_) => extent.x.max(extent.y),
        }
    }
}

/// Scales `plant` about the origin (uniformly, texture coordinates kept) so that its
/// `measure` is `target`.
pub fn scale_to(plant: &mut Plant, measure: Measure, target: f32) {
    let size = measure.of(plant);
    if size > 0.0 && size.is_finite() {
        move_by(plant, Affine3A::from_scale(Vec3::splat(target / size)));
    }
}

/// Every part moved by `to`.
pub fn move_by(plant: &mut Plant, to: Affine3A) {
    for part in &mut plant.parts {
        part.mesh = geom::transformed(&part.mesh, to);
    }
}

/// Lifts or lowers `plant` so that its lowest point rests on z = 0.
pub fn rest_on_ground(plant: &mut Plant) {
    if let Some((lo, _)) = plant.bounds() {
        move_by(plant, Affine3A::from_translation(-Vec3::Z * lo.z));
    }
}

/// Moves `plant` so that the centre of its bounds is the origin (floating animals).
pub fn centre(plant: &mut Plant) {
    if let Some((lo, hi)) = plant.bounds() {
        move_by(plant, Affine3A::from_translation(-0.5 * (lo + hi)));
    }
}
