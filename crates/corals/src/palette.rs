//! The colours and material every coral shares, however it grew.

use glam::Vec3;
use strata_plants::Material;

/// The material family of coral bodies and tentacles.
pub const FAMILY: &str = "coral";

/// Living coral colours, linear albedo: pink, orange, purple, tan, yellow-green, cream.
pub const PALETTE: [Vec3; 6] = [
    Vec3::new(0.62, 0.22, 0.3),
    Vec3::new(0.7, 0.3, 0.09),
    Vec3::new(0.3, 0.1, 0.36),
    Vec3::new(0.46, 0.33, 0.19),
    Vec3::new(0.4, 0.45, 0.13),
    Vec3::new(0.68, 0.58, 0.42),
];

/// A coral part's material: the family with its colour, roughness and translucency.
pub fn material(color: Vec3, roughness: f32, translucency: f32) -> Material {
    Material { family: FAMILY, base_color: color, roughness, translucency, params: Vec::new() }
}
