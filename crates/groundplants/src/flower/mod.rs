//! Flowers: a stem (tube) with a few stem leaves, shared by every kind, and a head of bent
//! petal surfaces that each kind builds in its own frame (origin at the receptacle, +z out of
//! the stem). Kinds: daisy, tulip, bellflower.

pub mod bellflower;
pub mod daisy;
pub mod stem;
pub mod tulip;

use glam::{Affine3A, Quat, Vec3};
use strata_mesh::TriMesh;
use strata_plants::geom;

/// Flowers stand this tall (metres).
pub const HEIGHT: (f32, f32) = (0.2, 0.7);

/// `head` (built about the origin, +z forward) moved to sit at `at`, facing `forward`.
pub fn placed(head: &TriMesh, at: Vec3, forward: Vec3) -> TriMesh {
    let turn = Quat::from_rotation_arc(Vec3::Z, forward.normalize_or(Vec3::Z));
    geom::transformed(head, Affine3A::from_rotation_translation(turn, at))
}
