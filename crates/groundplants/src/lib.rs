//! Procedural ground plants on the shared [`strata_plants::Plant`] form: grass tufts, ferns,
//! flowers, mushrooms, cacti, pine cones and moss cushions. Each generator is a
//! [`strata_plants::Species`]: typed, range-checked parameters (clamped again inside the
//! generator, so no input gives invalid geometry) and a pure function of (parameters, seed,
//! detail). Every plant stands on the origin, z up, metres.
//!
//! | generator | class | parts |
//! | --- | --- | --- |
//! | `grass` | grass | `Blades` |
//! | `fern` | fern | `Stem` (rachises), `Leaves` |
//! | `daisy`, `tulip`, `bellflower` | flower | `Stem`, `Leaves`, `Petals`, `Center` (not bellflower) |
//! | `mushroom` | mushroom | `Cap`, `Gills` (Near only), `Stem` |
//! | `cactus_columnar`, `cactus_globular`, `cactus_prickly_pear` | cactus | `Body`, `Spines` |
//! | `pine_cone` | pine_cone | `Scales`, `Stem` (stalk) |
//! | `moss` | moss | `Moss` (mound), `Strands` (Near only) |
//! | `agave`, `banana_plant`, `taro`, `veratrum` | monocot | `Leaves`, `Stem` (with stalks), `Ear` (veratrum) |
//! | `tall_grass`, `maize`, `wheat`, `tussock` | grass | `Leaves`, `Stem`, `Ear` (not tussock) |
//! | `fallen_tree`, `hollow_tree`, `rotten_tree`, `stump` | dead_wood | `Bark` (one closed solid) |
//! | `dandelion` | flower | `Stem`, `Leaves`, `Center` (the head's core), `Pappus` (seeds) |
//! | `pebbles`, `boulder_pile` | pebbles, boulder | `Stones` (closed stones) |
//! | `lichen` | lichen | `Thallus` |
//! | `ivy` | ivy | `Stem`, `Leaves` |
//! | `slime_mold` | slime_mold | `Plasmodium` |
//! | `shelf_fungus` | mushroom | `Cap` (closed brackets) |
//!
//! Thin surfaces (blades, leaves, petals, gills) are double-sided; bodies (cactus bodies, caps,
//! cone scales, the moss mound, flower centres) are closed manifolds. `Detail::Far` keeps the
//! silhouette with at most a quarter of Near's triangles. Moss is a cushion instance for the
//! scatter stage to place on rocks and ground, not a shell grown over one rock: instances
//! follow any surface the scatter samples, and one mesh serves every rock.

mod assemble;
mod cactus;
mod cover;
mod dandelion;
mod deadwood;
mod fern;
mod flower;
mod grass;
mod loft;
mod look;
mod monocot;
mod moss;
mod mushroom;
mod paths;
mod pine_cone;
mod stones;

pub use assemble::Measure;
pub use cactus::columnar::ColumnarParams;
pub use cactus::globular::GlobularParams;
pub use cactus::prickly_pear::PricklyPearParams;
pub use cactus::spines::SpineParams;
pub use cover::{ivy::IvyParams, lichen::LichenParams, shelf_fungus::ShelfFungusParams, slime_mold::SlimeMoldParams};
pub use dandelion::DandelionParams;
pub use deadwood::DeadWoodParams;
pub use fern::FernParams;
pub use flower::bellflower::BellflowerParams;
pub use flower::daisy::DaisyParams;
pub use flower::stem::StemParams;
pub use flower::tulip::TulipParams;
pub use grass::GrassParams;
pub use monocot::MonocotParams;
pub use moss::MossParams;
pub use mushroom::MushroomParams;
pub use pine_cone::PineConeParams;
pub use stones::StonesParams;

use strata_plants::PlantGenerator;
// The plant crates share one set of draws.
use strata_plants::random;

/// Every ground-plant generator, in a fixed order.
pub fn generators() -> Vec<Box<dyn PlantGenerator>> {
    let mut all: Vec<Box<dyn PlantGenerator>> = vec![
        Box::new(grass::species()),
        Box::new(fern::species()),
        Box::new(flower::daisy::species()),
        Box::new(flower::tulip::species()),
        Box::new(flower::bellflower::species()),
        Box::new(mushroom::species()),
        Box::new(cactus::columnar::species()),
        Box::new(cactus::globular::species()),
        Box::new(cactus::prickly_pear::species()),
        Box::new(pine_cone::species()),
        Box::new(moss::species()),
        Box::new(dandelion::species()),
        Box::new(stones::pebbles()),
        Box::new(stones::boulder_pile()),
        Box::new(cover::lichen::species()),
        Box::new(cover::ivy::species()),
        Box::new(cover::slime_mold::species()),
        Box::new(cover::shelf_fungus::species()),
    ];
    all.extend(monocot::species().into_iter().map(|s| Box::new(s) as Box<dyn PlantGenerator>));
    all.extend(deadwood::species().into_iter().map(|s| Box::new(s) as Box<dyn PlantGenerator>));
    all
}

/// The size range each generator promises (by name): which extent, and its bounds in metres.
pub fn size_range(name: &str) -> Option<(Measure, f32, f32)> {
    let (measure, (lo, hi)) = match name {
        "grass" => (Measure::Height, grass::HEIGHT),
        "daisy" | "tulip" | "bellflower" => (Measure::Height, flower::HEIGHT),
        "fern" => (Measure::Height, fern::HEIGHT),
        "mushroom" => (Measure::Height, mushroom::HEIGHT),
        "cactus_columnar" => (Measure::Height, cactus::columnar::HEIGHT_RANGE),
        "cactus_globular" => (Measure::Height, cactus::globular::HEIGHT_RANGE),
        "cactus_prickly_pear" => (Measure::Height, cactus::prickly_pear::HEIGHT_RANGE),
        "pine_cone" => (Measure::Across, pine_cone::LENGTH),
        "moss" => (Measure::Across, moss::ACROSS),
        "dandelion" => (Measure::Height, dandelion::HEIGHT),
        // What the parameters' ranges allow.
        "pebbles" | "boulder_pile" => (Measure::Across, (0.005, 30.0)),
        "lichen" => (Measure::Across, (0.005, 1.6)),
        "ivy" => (Measure::Across, (0.01, 12.0)),
        "slime_mold" => (Measure::Across, (0.005, 4.0)),
        "shelf_fungus" => (Measure::Height, (0.005, 2.0)),
        other => match monocot::height(other) {
            Some(range) => (Measure::Height, range),
            None => deadwood::height(other)?,
        },
    };
    Some((measure, lo, hi))
}

#[cfg(test)]
mod tests {
    use serde::Serialize;
    use serde::de::DeserializeOwned;
    use strata_core::Seed;
    use strata_core::preset::Params;
    use strata_plants::{Detail, Species};

    /// Every number of `table` (recursively) replaced by `float`, every integer by `int`.
    fn wild(table: &mut toml::Table, float: f64, int: i64) {
        for (_, value) in table.iter_mut() {
            match value {
                toml::Value::Float(f) => *f = float,
                toml::Value::Integer(i) => *i = int,
                toml::Value::Table(t) => wild(t, float, int),
                _ => {}
            }
        }
    }

    /// Out-of-range and NaN parameters (which validation would reject, but a caller may build
    /// directly) are clamped: the geometry stays finite and valid.
    fn survives<P: Params + Serialize + DeserializeOwned + Clone + Send + Sync>(species: Species<P>) {
        for (float, int) in [(f64::NAN, i64::MIN), (-1e9, -1_000_000_000), (1e9, 1_000_000_000)] {
            let mut table = toml::Table::try_from(&species.params).unwrap();
            wild(&mut table, float, int);
            let params: P = toml::Value::Table(table).try_into().unwrap();
            for detail in Detail::ALL {
                let plant = (species.build)(&params, Seed(9), detail);
                assert!(!plant.parts.is_empty(), "{}: no parts with {float}", species.name);
                for part in &plant.parts {
                    part.mesh.check().unwrap_or_else(|e| panic!("{} {}: {e} with {float}", species.name, part.name));
                    assert!(part.mesh.triangle_count() > 0);
                }
                assert!(plant.triangle_count() <= 60_000, "{}: {} triangles", species.name, plant.triangle_count());
            }
        }
    }

    #[test]
    fn wild_parameters_are_clamped() {
        survives(super::grass::species());
        survives(super::fern::species());
        survives(super::flower::daisy::species());
        survives(super::flower::tulip::species());
        survives(super::flower::bellflower::species());
        survives(super::mushroom::species());
        survives(super::cactus::columnar::species());
        survives(super::cactus::globular::species());
        survives(super::cactus::prickly_pear::species());
        survives(super::pine_cone::species());
        survives(super::moss::species());
        for species in super::monocot::species() {
            survives(species);
        }
        for species in super::deadwood::species() {
            survives(species);
        }
        survives(super::dandelion::species());
        survives(super::stones::pebbles());
        survives(super::stones::boulder_pile());
        survives(super::cover::lichen::species());
        survives(super::cover::ivy::species());
        survives(super::cover::slime_mold::species());
        survives(super::cover::shelf_fungus::species());
    }
}
