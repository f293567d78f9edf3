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
//!
//! Thin surfaces (blades, leaves, petals, gills) are double-sided; bodies (cactus bodies, caps,
//! cone scales, the moss mound, flower centres) are closed manifolds. `Detail::Far` keeps the
//! silhouette with at most a quarter of Near's triangles. Moss is a cushion instance for the
//! scatter stage to place on rocks and ground, not a shell grown over one rock: instances
//! follow any surface the scatter samples, and one mesh serves every rock.

mod assemble;
mod cactus;
mod fern;
mod flower;
mod grass;
mod loft;
mod look;
mod moss;
mod mushroom;
mod paths;
mod pine_cone;

pub use assemble::Measure;
pub use cactus::columnar::ColumnarParams;
pub use cactus::globular::GlobularParams;
pub use cactus::prickly_pear::PricklyPearParams;
pub use cactus::spines::SpineParams;
pub use fern::FernParams;
pub use flower::bellflower::BellflowerParams;
pub use flower::daisy::DaisyParams;
pub use flower::stem::StemParams;
pub use flower::tulip::TulipParams;
pub use grass::GrassParams;
pub use moss::MossParams;
pub use mushroom::MushroomParams;
pub use pine_cone::PineConeParams;

use strata_plants::PlantGenerator;
// The plant crates share one set of draws.
use strata_plants::random;

/// Every ground-plant generator, in a fixed order.
pub fn generators() -> Vec<Box<dyn PlantGenerator>> {
    vec![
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
    ]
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
        _ => return None,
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
    }
}
