//! Fluids as geometry: what the fluids stage needs to author its layer, computed as plain Rust
//! data from named parameters, a bed and a seed.
//!
//! - [`shallow`]: depth-averaged shallow water over a bed (rivers, cascades, lava), finite
//!   volumes with wetting and drying.
//! - [`surface`]: one frame's liquid surface as a mesh with velocities and foam.
//! - [`whitewater`]: foam and spray particles emitted where the flow is white.
//! - [`smoke`]: fire and smoke on a voxel grid by stable fluids.
//! - [`grid`]: the square cells they share.
//!
//! Why shallow water and not FLIP: a river, a cascade and a lava flow are shallow (depth far
//! below length), where the depth-averaged equations are exact to the flow's own accuracy and
//! cost a 2D grid instead of a 3D one with some eight particles a cell. Written here, the
//! solver is deterministic by construction (see [`shallow`]) and needs no Blender process,
//! so the stage's digest caches it like any other.
//!
//! What it is not: nothing here writes USD, OpenVDB or any file.

pub mod grid;
pub mod shallow;
pub mod smoke;
pub mod surface;
pub mod whitewater;

pub use grid::Grid;
pub use shallow::{Edge, Edges, FlowParams, ShallowWater, Source, State};
pub use smoke::{Smoke, SmokeParams, VoxelBox};
pub use surface::{FlowFrame, Surface, surface};
pub use whitewater::{Whitewater, WhitewaterParams};

/// A simulation that cannot go on.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FluidError {
    #[error("the simulation blew up at t = {time:.3} s near ({x:.1}, {y:.1}): {what}")]
    BlowUp { time: f64, x: f64, y: f64, what: String },
}

#[cfg(test)]
mod tests;
