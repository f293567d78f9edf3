//! Procedural plants as plain [`strata_mesh::TriMesh`] data: trees by path growth and space
//! colonisation, leaves as bent surfaces, twigs, and the litter that falls from them.
//!
//! A generator is a pure function of (named parameters, seed, detail). Nothing here knows
//! about USD: the scatter stage writes each [`Plant`]'s parts as meshes with a material each.
//! Other plant crates (ground plants) build on the same [`Plant`], [`Species`] and [`geom`].

pub mod contract;
mod crown;
pub mod geom;
pub mod leaves;
mod litter;
mod palm;
pub mod params;
mod presets;
pub mod random;
pub mod skeleton;
mod species;
mod trees;
mod twigs;

pub use presets::generators;
pub use species::{PlantGenerator, Species};

use glam::Vec3;
use strata_mesh::TriMesh;

/// How much of a plant to model: `Near` for the camera's foreground, `Far` where a plant
/// covers few pixels (fewer segments, leaves thinned or merged into fewer, larger ones).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Detail {
    Near,
    Far,
}

impl Detail {
    pub const ALL: [Detail; 2] = [Detail::Near, Detail::Far];

    pub fn name(self) -> &'static str {
        match self {
            Detail::Near => "near",
            Detail::Far => "far",
        }
    }
}

/// The material a part is drawn with: a StrataMaterialAPI family and its base colour (linear
/// albedo, before per-vertex variation in the mesh's `colors`).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Family name: `bark`, `leaf`, `petal`, `stem`, `cactus`, `mushroom`, `spine`, `moss`, ...
    pub family: &'static str,
    pub base_color: Vec3,
    pub roughness: f32,
    /// Light let through a thin part (leaves, petals, blades), 0..1.
    pub translucency: f32,
    /// Extra named parameters of the family (bark furrow scale, ...), for the render side.
    pub params: Vec<(&'static str, f32)>,
}

/// One mesh of a plant with its material: a tree's bark, its leaves; a flower's petals.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// Prim name in the asset layer (`Bark`, `Leaves`, `Petals`, ...), unique within a plant.
    pub name: &'static str,
    pub material: Material,
    /// Thin, open surfaces (leaves, blades, petals) are seen from both sides.
    pub double_sided: bool,
    pub mesh: TriMesh,
}

/// A plant standing on the origin, z up, in metres. Parts are never empty meshes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Plant {
    pub parts: Vec<Part>,
}

impl Plant {
    pub fn triangle_count(&self) -> usize {
        self.parts.iter().map(|p| p.mesh.triangle_count()).sum()
    }

    /// Bounds over all parts, or `None` when there is no vertex.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.parts.iter().filter_map(|p| p.mesh.bounds()).reduce(|(a, b), (c, d)| (a.min(c), b.max(d)))
    }
}
