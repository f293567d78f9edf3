//! Weather as geometry: what the weather stage needs to author its layer, computed as plain
//! Rust data from named parameters and a seed.
//!
//! - [`wind`]: the one horizontal wind every element shares.
//! - [`ocean`]: a JONSWAP wave spectrum over a periodic tile (Tessendorf), heights, choppy
//!   displacement and foam by FFT, or exactly by the direct sum at sample points.
//! - [`clouds`]: cumulus, cumulonimbus, stratocumulus and altocumulus as noise-carved density
//!   fields and their dense voxel grids.
//! - [`precipitation`]: rain, snow, dust and windy leaves as particles with stable ids,
//!   present only in the camera's view volume.
//! - [`fog`]: height fog with closed-form optical depth.
//!
//! What it is not: nothing here writes USD, OpenVDB or any file, or calls Python. The weather
//! stage turns these grids, tiles and particles into `layers/weather.usdc` and its VDBs.
//!
//! Determinism: every value that can land in a file depends only on the parameters and the
//! seed. Transcendental functions come from `libm`; parallel loops only map independent
//! items (rows of an FFT, slices of a grid, particle templates) and never reduce floats
//! across threads; the FFT is this crate's own (its module says why not `rustfft`).

pub mod clouds;
mod fft;
pub mod fog;
pub mod names;
pub mod ocean;
pub mod precipitation;
pub mod wind;

pub use clouds::{CloudField, CloudParams, CloudType, DenseGrid, suggested_voxel_size, voxelize};
pub use fog::{FogParams, HeightFog, Rgb};
pub use names::UnknownName;
pub use ocean::{OceanParams, OceanSpectrum, OceanTile};
pub use precipitation::{Frame, Precipitation, PrecipitationKind, PrecipitationParams, ViewVolume};
pub use wind::Wind;

#[cfg(test)]
mod determinism;
