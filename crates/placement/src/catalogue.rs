//! Every generator the scatter stage can place, by name: boulders, crystal clusters and the
//! plants of both plant crates. The one place that knows them all (`strata params`,
//! `strata asset`).

use glam::Vec3;
use strata_assets::{BoulderParams, CrystalParams, boulder, crystal};
use strata_core::Seed;
use strata_plants::{Detail, Material, Part, Plant, PlantGenerator, Species};

/// All generators in a fixed order: boulders, crystals, trees and litter, then ground plants, corals and the other sea life.
pub fn catalogue() -> Vec<Box<dyn PlantGenerator>> {
    let mut all: Vec<Box<dyn PlantGenerator>> = vec![
        Box::new(Species {
            name: "boulder",
            class: "boulder",
            description: "a faceted, noise-displaced stone of radius 1 resting on its flat base",
            params: BoulderParams::default(),
            build: boulder_plant,
        }),
        Box::new(Species {
            name: "crystal",
            class: "crystal",
            description: "a cluster of glowing hexagonal crystals with pointed tips, a cave's light",
            params: CrystalParams::default(),
            build: crystal_plant,
        }),
    ];
    all.extend(strata_plants::generators());
    all.extend(strata_groundplants::generators());
    all.extend(strata_corals::generators());
    all.extend(strata_marine::generators());
    all
}

/// The generator called `name`, or an error listing the known ones.
pub fn find(name: &str) -> Result<Box<dyn PlantGenerator>, String> {
    let all = catalogue();
    let known: Vec<&str> = all.iter().map(|g| g.name()).collect();
    let list = known.join(", ");
    all.into_iter().find(|g| g.name() == name).ok_or_else(|| format!("unknown generator `{name}` (one of {list})"))
}

/// A boulder as a one-part plant; far away it is two icosphere levels coarser.
fn boulder_plant(params: &BoulderParams, seed: Seed, detail: Detail) -> Plant {
    let params = match detail {
        Detail::Near => params.clone(),
        Detail::Far => BoulderParams { detail: (params.detail - 2).max(1), ..params.clone() },
    };
    // One of the rock families per variant; a preset's `material` may choose instead.
    const STONES: [&str; 4] = ["granite", "limestone", "basalt", "slate"];
    let stone = Material {
        family: STONES[(seed.child("stone").0 % STONES.len() as u64) as usize],
        base_color: Vec3::new(0.32, 0.30, 0.28),
        roughness: 0.8,
        translucency: 0.0,
        params: Vec::new(),
    };
    Plant { parts: vec![Part { name: "Mesh", material: stone, double_sided: false, mesh: boulder(&params, seed) }] }
}

/// A crystal cluster as a one-part plant; far away its edges are not bevelled (a quarter of
/// the triangles).
fn crystal_plant(params: &CrystalParams, seed: Seed, detail: Detail) -> Plant {
    let params = match detail {
        Detail::Near => params.clone(),
        Detail::Far => CrystalParams { bevel: 0.0, ..params.clone() },
    };
    // The family's own colour and glow vary per seed (it has no `baseColor`, so the part's
    // colour only names the default); it takes the part's roughness as given.
    let glass = Material {
        family: "crystal",
        base_color: Vec3::new(0.26, 0.10, 0.58),
        roughness: 0.08,
        translucency: 0.0,
        params: Vec::new(),
    };
    Plant { parts: vec![Part { name: "Mesh", material: glass, double_sided: false, mesh: crystal(&params, seed) }] }
}
