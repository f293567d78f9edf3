//! Sea life besides corals on the shared [`strata_plants::Plant`] form: kelp and seaweed bent
//! by the current, shells and snails swept along growth spirals, urchins and jellyfish.
//! Every asset stands on the origin, z up, metres; a pure function of (parameters, seed, detail).

use strata_plants::PlantGenerator;

/// Every marine generator, in a fixed order.
pub fn generators() -> Vec<Box<dyn PlantGenerator>> {
    Vec::new()
}
