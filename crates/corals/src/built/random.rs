//! Small uniform draws the built corals and their tentacles make.

use rand::RngExt;
use strata_core::Rng;

/// Uniform in 0..1.
pub fn unit(rng: &mut Rng) -> f32 {
    rng.random::<f32>()
}

/// Uniform in -1..1.
pub fn signed(rng: &mut Rng) -> f32 {
    2.0 * rng.random::<f32>() - 1.0
}

/// Uniform in lo..hi.
pub fn between(rng: &mut Rng, lo: f32, hi: f32) -> f32 {
    lo + (hi - lo) * rng.random::<f32>()
}
