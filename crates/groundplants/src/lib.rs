//! Procedural ground plants on the shared [`strata_plants::Plant`] form.

use strata_plants::PlantGenerator;

/// Every ground-plant generator, in a fixed order.
pub fn generators() -> Vec<Box<dyn PlantGenerator>> {
    Vec::new()
}
