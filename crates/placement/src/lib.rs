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
use strata_core::preset::{Params, Visitor, name_rule};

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

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default, rules = Self::entries)]
pub struct ScatterParams {
    /// leave out instances the terrain hides from every camera
    ///
    /// Leave out instances that the terrain hides from every camera (and whose shadow it
    /// hides too). Off gives the same image and ground truth with more instances.
    #[serde(default = "yes")]
    #[param]
    pub cull_occluded: bool,
    /// One entry per instancer, by name (conventionally the generator's).
    #[param(skip)]
    pub generators: BTreeMap<String, Placement>,
}

fn yes() -> bool {
    true
}

impl ScatterParams {
    /// The entries, keyed by a name of their own (the listing's dynamic part).
    fn entries(&self, v: &mut dyn Visitor) {
        v.section("generators", &Entries(&self.generators));
    }
}

struct Entries<'a>(&'a BTreeMap<String, Placement>);

impl Params for Entries<'_> {
    fn visit(&self, v: &mut dyn Visitor) {
        for (name, p) in self.0 {
            name_rule(v, name);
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
