//! Height fog: extinction constant up to a base altitude and falling off exponentially above
//! it (Infinigen's atmospheric fog: a density and a mapping by altitude), with the optical
//! depth of any straight segment in closed form.

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::preset::Params;

/// A colour with channels in 0..1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct Rgb {
    /// red
    #[param(range = 0.0..=1.0)]
    pub r: f64,
    /// green
    #[param(range = 0.0..=1.0)]
    pub g: f64,
    /// blue
    #[param(range = 0.0..=1.0)]
    pub b: f64,
}

impl Rgb {
    /// The channels clamped into 0..1.
    pub fn channels(&self) -> [f32; 3] {
        let c = self.clamped();
        [c.r, c.g, c.b].map(|c| c as f32)
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
pub struct FogParams {
    /// extinction at and below the base altitude (1/m)
    ///
    /// Extinction at and below the base altitude, 1/m (0.004: about 1 km visibility).
    #[param(range = 0.0..=0.1, default = 0.002)]
    pub density: f64,
    /// height of an e-fold drop above the base (m)
    ///
    /// Height over which the extinction falls by a factor e above the base, m.
    #[param(range = 1.0..=10_000.0, default = 200.0, unit = "m")]
    pub falloff_height: f64,
    /// altitude up to which the fog is full (m)
    #[param(range = -500.0..=9000.0, default = 0.0, unit = "m")]
    pub base_altitude: f64,
    /// Single-scattering albedo per channel, for the render.
    #[param(section, default = Rgb { r: 0.9, g: 0.9, b: 0.92 })]
    pub color: Rgb,
    /// Henyey-Greenstein asymmetry for the render
    #[param(range = -1.0..=1.0, default = 0.2)]
    pub anisotropy: f64,
}

/// The fog as a function of altitude, its parameters clamped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeightFog {
    density: f64,
    scale_height: f64,
    base: f64,
}

impl FogParams {
    pub fn fog(&self) -> HeightFog {
        let p = self.clamped();
        HeightFog {
            density: f64::from(p.density as f32),
            scale_height: f64::from(p.falloff_height as f32),
            base: f64::from(p.base_altitude as f32),
        }
    }
}

impl HeightFog {
    /// Extinction coefficient at altitude z, 1/m.
    pub fn extinction_at(&self, z: f32) -> f32 {
        self.extinction(f64::from(z)) as f32
    }

    fn extinction(&self, z: f64) -> f64 {
        self.density * libm::exp(-((z - self.base).max(0.0)) / self.scale_height)
    }

    /// ∫ extinction ds along the straight segment from `from` to `to` (dimensionless).
    pub fn optical_depth(&self, from: Vec3, to: Vec3) -> f32 {
        let length = f64::from((to - from).length());
        (length * self.mean_extinction(f64::from(from.z), f64::from(to.z))) as f32
    }

    /// The share of light that crosses the segment unscattered: exp(-optical depth).
    pub fn transmittance(&self, from: Vec3, to: Vec3) -> f32 {
        libm::expf(-self.optical_depth(from, to))
    }

    /// The mean extinction over altitudes z0..z1, which is the mean along any straight
    /// segment between them (altitude is linear in the distance along it).
    fn mean_extinction(&self, z0: f64, z1: f64) -> f64 {
        let (lo, hi) = if z0 <= z1 { (z0, z1) } else { (z1, z0) };
        let h = self.scale_height;
        if hi - lo <= 1e-9 * h {
            return self.extinction(0.5 * (lo + hi));
        }
        let below = self.density * (hi.min(self.base) - lo).max(0.0);
        let start = lo.max(self.base);
        // ∫ D e^(-(z-b)/H) dz from start to hi, with expm1 so short spans keep their digits.
        let above = if hi > start { -self.extinction(start) * h * libm::expm1(-(hi - start) / h) } else { 0.0 };
        (below + above) / (hi - lo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fog() -> HeightFog {
        FogParams { density: 0.01, falloff_height: 150.0, base_altitude: 40.0, ..FogParams::default() }.fog()
    }

    fn numeric(fog: &HeightFog, from: Vec3, to: Vec3) -> f64 {
        let steps = 20_000;
        let step = (to - from) / steps as f32;
        (0..steps).map(|i| f64::from(fog.extinction_at((from + step * (i as f32 + 0.5)).z))).sum::<f64>()
            * f64::from(step.length())
    }

    #[test]
    fn extinction_is_full_below_the_base_and_falls_by_e_per_falloff_height() {
        let f = fog();
        assert_eq!(f.extinction_at(-100.0), 0.01);
        assert_eq!(f.extinction_at(40.0), 0.01);
        assert!((f.extinction_at(190.0) - 0.01 / std::f32::consts::E).abs() < 1e-8);
    }

    #[test]
    fn optical_depth_matches_numeric_integration() {
        let f = fog();
        let segments = [
            (Vec3::new(0.0, 0.0, 0.0), Vec3::new(800.0, 100.0, 600.0)), // crosses the base
            (Vec3::new(5.0, 0.0, 900.0), Vec3::new(-300.0, 40.0, 100.0)), // above, downward
            (Vec3::new(0.0, 0.0, 10.0), Vec3::new(100.0, 0.0, 30.0)),   // below the base
            (Vec3::new(0.0, 0.0, 120.0), Vec3::new(500.0, 0.0, 120.0)), // level
            (Vec3::new(0.0, 0.0, 120.0), Vec3::new(500.0, 0.0, 120.001)), // almost level
        ];
        for (a, b) in segments {
            let exact = f64::from(f.optical_depth(a, b));
            let approx = numeric(&f, a, b);
            assert!((exact - approx).abs() < 1e-4 * approx.max(1e-6), "{a} -> {b}: {exact} vs {approx}");
            assert_eq!(f.optical_depth(a, b), f.optical_depth(b, a));
        }
    }

    #[test]
    fn no_density_no_fog() {
        let f = FogParams { density: 0.0, ..FogParams::default() }.fog();
        assert_eq!(f.optical_depth(Vec3::ZERO, Vec3::new(1000.0, 0.0, 50.0)), 0.0);
        assert_eq!(f.transmittance(Vec3::ZERO, Vec3::new(1000.0, 0.0, 50.0)), 1.0);
        assert!(fog().transmittance(Vec3::ZERO, Vec3::new(1000.0, 0.0, 0.0)) < 1e-4);
    }

    #[test]
    fn colour_is_a_checked_section() {
        let params: FogParams = strata_core::preset::from_toml("[color]\nr = 0.5\ng = 0.6\nb = 0.7", "test").unwrap();
        assert_eq!(params.color.channels(), [0.5, 0.6, 0.7]);
        assert_eq!(params.density, FogParams::default().density);
        let error =
            strata_core::preset::from_toml::<FogParams>("[color]\nr = 0.5\ng = 0.6\nb = 1.5", "test").unwrap_err();
        assert_eq!(error.field, "color.b", "{error}");
        let bad = FogParams { color: Rgb { r: 0.5, g: 0.6, b: 1.5 }, ..FogParams::default() };
        assert_eq!(bad.color.channels(), [0.5, 0.6, 1.0]);
    }
}
