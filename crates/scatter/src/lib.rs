//! Placement of instances on a terrain surface: region-independent Poisson-disk samples and a
//! fast vertical ray caster over triangle meshes.
//!
//! Plain Rust data in and out; nothing here knows about USD.

mod locator;
mod poisson;

pub use locator::{SurfaceHit, SurfaceLocator};
pub use poisson::{Sample, TILE_FACTOR, poisson_disk, unpack_id};
