//! Sea life besides corals on the shared [`strata_plants::Plant`] form: kelp and seaweed bent
//! by the current, shells and snails swept along growth spirals, urchins and jellyfish
//! (after Infinigen's supplement 7.3.7 and 7.5, Table 7's parameters). Each generator is a
//! [`strata_plants::Species`]: typed, range-checked parameters (clamped again inside the
//! generator, so no input gives invalid geometry) and a pure function of (parameters, seed,
//! detail). Every asset stands on the origin, z up, metres, except the jellyfish, which
//! floats and is centred on it.
//!
//! | generator | class | parts (material family) |
//! | --- | --- | --- |
//! | `kelp` | kelp | `Stem`, `Leaves` (kelp) |
//! | `seaweed` | seaweed | `Fronds` (kelp) |
//! | `scallop`, `clam`, `mussel` | shell | `Shell` (shell) |
//! | `conch`, `auger`, `volute`, `nautilus` | shell | `Shell` (shell) |
//! | `urchin` | urchin | `Body`, `Spines` (urchin) |
//! | `jellyfish` | jellyfish | `Cap`, `Arms`, `Tentacles` (jellyfish) |
//!
//! Blades, fronds and ribbons are double-sided; shells, the urchin's body and spines and the
//! jellyfish's bell are closed manifolds. Shells carry texture coordinates with u along
//! growth (hinge or apex 0 to rim or lip 1) and v along the rim or around the section, for
//! the `shell` material's growth bands. The current (kelp, seaweed) flows toward
//! `current_heading` in the asset's frame: a scene with one current gives every instance
//! the same heading and does not turn instances about z.

mod assemble;
mod current;
mod jellyfish;
mod kelp;
mod look;
mod seaweed;
mod shell;
mod snail;
mod surface;
mod urchin;

pub use assemble::Measure;
pub use jellyfish::JellyfishParams;
pub use kelp::KelpParams;
pub use seaweed::SeaweedParams;
pub use shell::ShellParams;
pub use snail::SnailParams;
pub use urchin::UrchinParams;

use strata_plants::PlantGenerator;
use strata_plants::random;

/// Every marine generator, in a fixed order.
pub fn generators() -> Vec<Box<dyn PlantGenerator>> {
    vec![
        Box::new(kelp::species()),
        Box::new(seaweed::species()),
        Box::new(shell::scallop()),
        Box::new(shell::clam()),
        Box::new(shell::mussel()),
        Box::new(snail::conch()),
        Box::new(snail::auger()),
        Box::new(snail::volute()),
        Box::new(snail::nautilus()),
        Box::new(urchin::species()),
        Box::new(jellyfish::species()),
    ]
}

/// The size range each generator promises (by name): which extent, and its bounds in metres.
pub fn size_range(name: &str) -> Option<(Measure, f32, f32)> {
    let (measure, (lo, hi)) = match name {
        "kelp" => (Measure::Height, kelp::HEIGHT),
        "seaweed" => (Measure::Height, seaweed::HEIGHT),
        "scallop" | "clam" | "mussel" => (Measure::Longest, shell::SIZE),
        "conch" | "auger" | "volute" | "nautilus" => (Measure::Longest, snail::SIZE),
        "urchin" => (Measure::PartAcross("Body"), urchin::SIZE),
        "jellyfish" => (Measure::PartAcross("Cap"), jellyfish::SIZE),
        _ => return None,
    };
    Some((measure, lo, hi))
}
