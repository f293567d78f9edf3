//! Crown volumes for space colonisation: where the attractor points are scattered, and so
//! the outline a tree or a pruned bush grows into.

use glam::Vec3;
use rand::RngExt;
use strata_core::Rng;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CrownShape {
    Ellipsoid,
    Cone,
    Cylinder,
    Ball,
    Cube,
}

impl CrownShape {
    pub fn from_index(i: u32) -> CrownShape {
        [CrownShape::Ellipsoid, CrownShape::Cone, CrownShape::Cylinder, CrownShape::Ball, CrownShape::Cube]
            [i.min(4) as usize]
    }
}

/// A crown between heights `bottom` and `top` of horizontal radius `radius`.
#[derive(Clone, Copy, Debug)]
pub struct Crown {
    pub shape: CrownShape,
    pub bottom: f32,
    pub top: f32,
    pub radius: f32,
}

impl Crown {
    /// Whether `p` (in the unit box: x, y in -1..1, z in 0..1 from bottom to top) is inside.
    fn contains_unit(&self, x: f32, y: f32, z: f32) -> bool {
        let r2 = x * x + y * y;
        let h = 2.0 * z - 1.0;
        match self.shape {
            CrownShape::Ellipsoid => r2 + h * h <= 1.0,
            CrownShape::Cone => r2.sqrt() <= 1.0 - z,
            CrownShape::Cylinder => r2 <= 1.0,
            // A ball keeps its roundness whatever the height: the smaller extent rules.
            CrownShape::Ball => r2 + h * h <= 1.0,
            CrownShape::Cube => true,
        }
    }

    /// `count` points uniformly inside the crown (rejection sampling, bounded tries).
    pub fn attractors(&self, rng: &mut Rng, count: u32) -> Vec<Vec3> {
        let (mut radius, mut bottom, mut top) = (self.radius.max(0.05), self.bottom, self.top.max(self.bottom + 0.05));
        if self.shape == CrownShape::Ball {
            let d = (top - bottom).min(2.0 * radius);
            radius = 0.5 * d;
            bottom = top - d;
            top = bottom + d;
        }
        let mut out = Vec::with_capacity(count as usize);
        for _ in 0..count * 8 {
            if out.len() as u32 >= count {
                break;
            }
            let (x, y, z) = (2.0 * rng.random::<f32>() - 1.0, 2.0 * rng.random::<f32>() - 1.0, rng.random::<f32>());
            if self.contains_unit(x, y, z) {
                out.push(Vec3::new(x * radius, y * radius, bottom + z * (top - bottom)));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_core::Seed;

    #[test]
    fn attractors_fill_each_shape_inside_its_bounds() {
        for i in 0..5 {
            let crown = Crown { shape: CrownShape::from_index(i), bottom: 2.0, top: 10.0, radius: 3.0 };
            let points = crown.attractors(&mut Seed(i as u64).rng(), 500);
            assert_eq!(points.len(), 500, "{:?}", crown.shape);
            for p in &points {
                assert!((2.0..=10.0).contains(&p.z) && p.truncate().length() <= 3.0 * 2f32.sqrt() + 1e-4);
            }
            if crown.shape == CrownShape::Cone {
                // A cone narrows upward: its top half is thinner than its bottom half.
                let width = |up: bool| {
                    points.iter().filter(|p| (p.z > 6.0) == up).map(|p| p.truncate().length()).fold(0.0, f32::max)
                };
                assert!(width(true) < width(false));
            }
        }
    }
}
