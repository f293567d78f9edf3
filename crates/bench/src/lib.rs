//! The benchmarks behind `strata bench`: each measures one capability end to end on the
//! built-in biomes and writes its figures as CSV with a PNG chart beside it.

pub mod chart;
pub mod plants;
pub mod terrain;
