//! The benchmarks behind `strata bench`: each measures one capability end to end on the
//! built-in biomes and writes its figures as CSV with a PNG chart beside it.

use std::path::Path;

pub mod chart;
pub mod fluids;
pub mod frame;
pub mod gt;
pub mod materials;
pub mod mitsuba;
pub mod plants;
pub mod render;
pub mod stability;
pub mod terrain;

/// Written beside the target and renamed, so an interrupted run leaves the old figures whole.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    strata_imagefiles::write_file(path, bytes).map_err(|e| e.to_string())
}
