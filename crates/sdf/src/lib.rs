//! Terrain as a pure function of seed and preset. For now a noise height field (the
//! placeholder the SDF element library replaces); the camera sphere-traces it directly and
//! the terrain stage meshes it, so both see exactly the same ground.

use fastnoise_lite::{FastNoiseLite, FractalType, NoiseType};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};

/// The shape of the ground: fractal noise over a gentle slope.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainShape {
    /// Height of the largest features, metres.
    pub amplitude: f64,
    /// Wavelength of the largest features, metres.
    pub feature_size: f64,
    pub octaves: i64,
    pub lacunarity: f64,
    pub gain: f64,
    /// Rise per metre along +x.
    pub slope: f64,
}

impl Params for TerrainShape {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("amplitude", self.amplitude, 0.0..=500.0, "height of the largest features, m");
        v.number("feature_size", self.feature_size, 1.0..=5000.0, "wavelength of the largest features, m");
        v.integer("octaves", self.octaves, 1..=10, "noise octaves (finer detail with more)");
        v.number("lacunarity", self.lacunarity, 1.5..=3.0, "frequency ratio between octaves");
        v.number("gain", self.gain, 0.1..=0.9, "amplitude ratio between octaves");
        v.number("slope", self.slope, -0.5..=0.5, "rise per metre along +x");
    }
}

/// A height field `z = h(x, y)`, signed distance approximated by `z - h` scaled by its
/// Lipschitz bound.
pub struct HeightField {
    noise: FastNoiseLite,
    amplitude: f32,
    slope: f32,
    /// Upper bound of |grad h|, so that `(z - h) / sqrt(1 + L^2)` never overestimates distance.
    lipschitz: f32,
}

impl HeightField {
    /// The ground of a scene. The camera and terrain stages both build it this way, so they
    /// see the same field.
    pub fn for_scene(shape: &TerrainShape, scene_seed: Seed) -> HeightField {
        HeightField::new(shape, scene_seed.child("terrain").child("ground"))
    }

    pub fn new(shape: &TerrainShape, seed: Seed) -> HeightField {
        // FastNoise Lite takes an i32 seed; fold the 64 bits so every bit matters.
        let folded = (seed.0 ^ (seed.0 >> 32)) as u32 as i32;
        let mut noise = FastNoiseLite::with_seed(folded);
        noise.set_noise_type(Some(NoiseType::OpenSimplex2));
        noise.set_fractal_type(Some(FractalType::FBm));
        noise.set_fractal_octaves(Some(shape.octaves as i32));
        noise.set_fractal_lacunarity(Some(shape.lacunarity as f32));
        noise.set_fractal_gain(Some(shape.gain as f32));
        noise.set_frequency(Some(1.0 / shape.feature_size as f32));
        // OpenSimplex2's gradient stays below ~8 per unit of frequency (the test measures it);
        // FBm normalises the octave sum, and each octave's slope grows by lacunarity * gain.
        let (mut bound, mut weight, mut total) = (0.0f64, 1.0f64, 0.0f64);
        for i in 0..shape.octaves {
            bound += weight * shape.lacunarity.powi(i as i32);
            total += weight;
            weight *= shape.gain;
        }
        let lipschitz = 8.0 * shape.amplitude * bound / total / shape.feature_size + shape.slope.abs();
        HeightField { noise, amplitude: shape.amplitude as f32, slope: shape.slope as f32, lipschitz: lipschitz as f32 }
    }

    pub fn height(&self, x: f32, y: f32) -> f32 {
        self.amplitude * self.noise.get_noise_2d(x, y) + self.slope * x
    }

    /// Signed distance bound: positive above ground, negative below, never larger than the
    /// true distance.
    pub fn distance(&self, p: Vec3) -> f32 {
        (p.z - self.height(p.x, p.y)) / (1.0 + self.lipschitz * self.lipschitz).sqrt()
    }

    /// Sphere-traces a ray; returns the distance along the unit direction `dir` to the ground,
    /// or `None` if it does not hit within `max_distance`. Errors if the origin is underground.
    pub fn trace(&self, origin: Vec3, dir: Vec3, max_distance: f32) -> Result<Option<f32>, Underground> {
        let start = self.distance(origin);
        if start < 0.0 {
            return Err(Underground { depth: self.height(origin.x, origin.y) - origin.z });
        }
        let mut t = 0.0f32;
        for _ in 0..4096 {
            let d = self.distance(origin + dir * t);
            if d < 1e-4 * (1.0 + t) {
                return Ok(Some(t));
            }
            t += d.max(1e-3);
            if t > max_distance {
                return Ok(None);
            }
        }
        Ok(None)
    }
}

/// The camera (or a ray origin) is below the ground surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Underground {
    pub depth: f32,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape() -> TerrainShape {
        TerrainShape { amplitude: 12.0, feature_size: 120.0, octaves: 5, lacunarity: 2.0, gain: 0.5, slope: 0.02 }
    }

    #[test]
    fn lipschitz_bound_holds() {
        let field = HeightField::new(&shape(), Seed(9));
        let h = 0.01f32;
        let mut worst = 0.0f32;
        for i in 0..200 {
            for j in 0..200 {
                let (x, y) = (i as f32 * 1.37 - 100.0, j as f32 * 1.91 - 150.0);
                let gx = (field.height(x + h, y) - field.height(x - h, y)) / (2.0 * h);
                let gy = (field.height(x, y + h) - field.height(x, y - h)) / (2.0 * h);
                worst = worst.max((gx * gx + gy * gy).sqrt());
            }
        }
        assert!(worst < field.lipschitz, "gradient {worst} exceeds bound {}", field.lipschitz);
    }

    #[test]
    fn trace_lands_on_the_surface() {
        let field = HeightField::new(&shape(), Seed(3));
        let origin = Vec3::new(0.0, 0.0, field.height(0.0, 0.0) + 2.0);
        let dir = Vec3::new(1.0, 0.3, -0.25).normalize();
        let t = field.trace(origin, dir, 500.0).unwrap().expect("a downward ray hits the ground");
        let p = origin + dir * t;
        assert!((p.z - field.height(p.x, p.y)).abs() < 0.01, "{} vs {}", p.z, field.height(p.x, p.y));
    }

    #[test]
    fn upward_ray_misses_and_underground_is_an_error() {
        let field = HeightField::new(&shape(), Seed(3));
        let z = field.height(5.0, 5.0);
        assert_eq!(field.trace(Vec3::new(5.0, 5.0, z + 1.0), Vec3::Z, 100.0), Ok(None));
        assert!(field.trace(Vec3::new(5.0, 5.0, z - 1.0), Vec3::X, 100.0).is_err());
    }

    #[test]
    fn seeds_change_the_ground() {
        let a = HeightField::new(&shape(), Seed(1));
        let b = HeightField::new(&shape(), Seed(2));
        assert_ne!(a.height(10.0, 20.0), b.height(10.0, 20.0));
        assert_eq!(a.height(10.0, 20.0), HeightField::new(&shape(), Seed(1)).height(10.0, 20.0));
    }
}
