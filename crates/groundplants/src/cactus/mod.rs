//! Cacti: ribbed (star cross-section) bodies swept along paths, flat pads, and the spines
//! placed on their areoles, shared by the columnar, globular and prickly-pear generators.

pub mod body;
pub mod columnar;
pub mod globular;
pub mod prickly_pear;
pub mod spines;

use glam::Vec3;

/// Cactus skin colours (linear albedo): a waxy green family, varied per plant.
pub const SKIN: Vec3 = Vec3::new(0.07, 0.14, 0.06);
/// Spine colour: pale straw.
pub const SPINE: Vec3 = Vec3::new(0.55, 0.5, 0.38);
