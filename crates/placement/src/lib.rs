//! Where every scattered instance stands: the catalogue of generators, each preset entry's
//! placements on the terrain field (Poisson disk, masks, patches, settling), the obstacles a
//! camera or a creature must keep clear of, and what a camera can see of an instance. A pure
//! function of the scene seed, the preset and the field, so the camera, creatures and fluids
//! stages ask it where trees and rocks will stand before the scatter stage writes them, and
//! scatter's seed is derived here alone.

mod added;
mod catalogue;
mod cull;
mod obstacles;
mod placement;

pub use added::ADDED_FOR_INFINIGEN;
pub use catalogue::{catalogue, find};
pub use cull::{CameraView, Sphere};
pub use obstacles::{BLOCKING_CLASSES, Obstacle, obstacles};
pub use placement::{Eyes, Placed, Placement, Surface, place};

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};

/// The stage whose seed the placements draw from.
pub const STAGE: &str = "scatter";

/// The scatter stage's seed in a scene: every reader of placements derives it here.
pub fn scatter_seed(scene_seed: Seed) -> Seed {
    strata_pipeline::stage_seed(scene_seed, STAGE)
}

/// The seed of one variant of one entry: the same whatever else the preset holds.
pub fn variant_seed(stage_seed: Seed, entry: &str, variant: u32) -> Seed {
    stage_seed.child(entry).child("variant").index(u64::from(variant))
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScatterParams {
    /// Leave out instances that the terrain hides from every camera (and whose shadow it
    /// hides too). Off gives the same image and ground truth with more instances.
    #[serde(default = "yes")]
    pub cull_occluded: bool,
    /// One entry per instancer, by name (conventionally the generator's).
    pub generators: BTreeMap<String, Placement>,
}

fn yes() -> bool {
    true
}

impl Params for ScatterParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.flag("cull_occluded", self.cull_occluded, "leave out instances the terrain hides from every camera");
        v.section("generators", &Entries(&self.generators));
    }
}

struct Entries<'a>(&'a BTreeMap<String, Placement>);

impl Params for Entries<'_> {
    fn visit(&self, v: &mut dyn Visitor) {
        for (name, p) in self.0 {
            v.rule(
                name,
                name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                    && name.starts_with(|c: char| c.is_ascii_alphabetic()),
                "a name of letters, digits and underscores, starting with a letter",
            );
            if let Some(other) = &p.near {
                let ok = self.0.get(other).is_some_and(|o| o.near.is_none());
                v.rule(&format!("{name}.near"), ok, "names another entry, one without a `near` of its own");
            }
            v.section(name, p);
        }
    }
}

#[cfg(test)]
mod tests;
