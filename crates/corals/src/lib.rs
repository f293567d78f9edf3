//! Corals on the shared [`strata_plants::Plant`] form, each class grown by its own method
//! (after Infinigen's eight coral templates, supplement 7.3.6):
//!
//! - `simulated`: differential growth of a colony (leather, table), Gray-Scott
//!   reaction-diffusion on a grown surface (brain, honeycomb), Laplacian (dendritic) growth
//!   (cauliflower);
//! - `built`: tree corals by branching (bush, twig), tube corals by extrusion, and tentacles
//!   scattered over a coral's surface.
//!
//! Every coral stands on the origin, z up, metres; a pure function of (parameters, seed, detail).

mod built;
mod palette;
mod simulated;

pub use built::tentacles::{TentacleParams, tentacles};
use strata_plants::PlantGenerator;

/// Every coral generator, in a fixed order.
pub fn generators() -> Vec<Box<dyn PlantGenerator>> {
    let mut all = simulated::generators();
    all.extend(built::generators());
    all
}
