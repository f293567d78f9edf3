//! Foundations shared by every generator and stage: portable seed derivation, the one RNG,
//! typed preset loading with field-path errors, content digests and progress reporting.

// The derives name `::strata_core::preset`, here too.
extern crate self as strata_core;

pub mod digest;
pub mod memory;
pub mod preset;
pub mod progress;
pub mod seed;

pub use digest::Digest;
pub use preset::{PresetError, Validate, Violations};
pub use seed::{Rng, Seed};
