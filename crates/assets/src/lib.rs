//! Procedural asset geometry (boulders, ...) as plain [`strata_mesh::TriMesh`] data.
//!
//! Each generator is a pure function of its parameters and seed; nothing here knows about
//! USD, so assets are testable and benchmarkable without Python.

mod boulder;
mod icosphere;

pub use boulder::{BoulderParams, boulder};
