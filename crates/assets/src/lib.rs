//! Procedural asset geometry (boulders, crystal clusters) as plain [`strata_mesh::TriMesh`] data.
//!
//! Each generator is a pure function of its parameters and seed; nothing here knows about
//! USD, so assets are testable and benchmarkable without Python.

mod boulder;
mod crystal;
pub mod icosphere;

pub use boulder::{BoulderParams, boulder};
pub use crystal::{CrystalParams, crystal};
