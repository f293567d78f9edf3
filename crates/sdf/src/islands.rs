//! Floating islands (supplement §7.2.1): a ridged mountain glued onto an upside-down, tapering
//! mountain, floating at an altitude. A finite number of them, placed by the seed within an
//! extent, each unioned with the rest of the terrain.

use fastnoise_lite::{FastNoiseLite, FractalType};
use glam::Vec3;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;

use crate::kernels::{NOISE_SLOPE, box_distance, fractal_slope};
use crate::{fractal, simplex};

/// Table 4's floating islands: mountain frequency, number of scales; and their placement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct IslandParams {
    /// number of floating islands
    ///
    /// How many islands float over the scene.
    #[param(range = 1..=64)]
    pub count: i64,
    /// half-size of the square the islands float over, m
    ///
    /// Half-size of the square the island centres are drawn in, m.
    #[param(range = 0.0..=20_000.0, unit = "m")]
    pub extent: f64,
    /// altitude of the islands' rims, m
    ///
    /// Altitude of the rim where the two mountains meet, m.
    #[param(range = -1000.0..=5000.0, unit = "m")]
    pub altitude: f64,
    /// altitude variation either way, m
    ///
    /// Each island's altitude varies by up to this much either way, m.
    #[param(range = 0.0..=2000.0, unit = "m")]
    pub altitude_spread: f64,
    /// typical island radius, m
    ///
    /// Typical island radius, m (each one 60 to 140 % of it).
    #[param(range = 1.0..=2000.0, unit = "m")]
    pub radius: f64,
    /// peak height above the rim, m
    #[param(range = 0.0..=1000.0, unit = "m")]
    pub height: f64,
    /// depth of the underside below the rim, m
    #[param(range = 1.0..=2000.0, unit = "m")]
    pub depth: f64,
    /// mountain frequency: ridges per metre
    #[param(range = 1e-4..=1.0)]
    pub frequency: f64,
    /// number of noise scales
    #[param(range = 1..=8)]
    pub num_scales: i64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Island {
    pub centre: Vec3,
    pub radius: f32,
    /// Noise offset, so that each island has its own mountains.
    offset: (f32, f32),
    /// Height-field scales of the top and underside: 1 / sqrt(1 + L^2).
    top_scale: f32,
    bottom_scale: f32,
    pub lo: Vec3,
    pub hi: Vec3,
}

/// The outline warp: unit-radius coordinates move by up to WARP, with noise of WARP_FREQUENCY
/// cycles per radius, so that the islands are not round.
const WARP: f32 = 0.2;
const WARP_FREQUENCY: f32 = 1.2;

pub struct Islands {
    pub islands: Vec<Island>,
    noise: FastNoiseLite,
    warp: FastNoiseLite,
    height: f32,
    depth: f32,
    lo: Vec3,
    hi: Vec3,
}

impl Islands {
    pub fn new(p: &IslandParams, seed: Seed) -> Islands {
        let noise = fractal(seed.child("mountains"), FractalType::Ridged, p.num_scales, 2.0, 0.5, p.frequency);
        let noise_slope = NOISE_SLOPE * p.frequency * fractal_slope(p.num_scales, 2.0, 0.5);
        let warp = simplex(seed.child("outline"), 1.0);
        // rho = |u + WARP n(WARP_FREQUENCY u)| with u = (p - c) / R: its Jacobian in u is at
        // most 1 + sqrt(2) WARP WARP_FREQUENCY NOISE_SLOPE, so |grad rho| <= stretch / R.
        let stretch = 1.0 + std::f64::consts::SQRT_2 * f64::from(WARP * WARP_FREQUENCY) * NOISE_SLOPE;
        let mut rng = seed.child("placement").rng();
        let mut islands = Vec::new();
        for _ in 0..p.count {
            let x = (2.0 * rng.random::<f64>() - 1.0) * p.extent;
            let y = (2.0 * rng.random::<f64>() - 1.0) * p.extent;
            let z = p.altitude + (2.0 * rng.random::<f64>() - 1.0) * p.altitude_spread;
            let radius = p.radius * (0.6 + 0.8 * rng.random::<f64>());
            let offset = (rng.random::<f64>() * 1.0e4, rng.random::<f64>() * 1.0e4);
            // top = rim + height (0.3 + 0.7 n) u(rho), u = 1 - rho^2 (|du/drho| <= 2 sqrt 2)
            // bottom = rim - depth (0.5 + 0.5 n') v(rho), v = 1 - rho (|dv/drho| = 1)
            let lt = p.height * (0.7 * noise_slope + 2.0 * std::f64::consts::SQRT_2 * stretch / radius);
            let lb = p.depth * (0.5 * noise_slope + stretch / radius);
            let centre = Vec3::new(x as f32, y as f32, z as f32);
            // The warp moves the outline out by up to WARP radii.
            let r = radius as f32 * (1.0 + WARP);
            let radius = radius as f32;
            islands.push(Island {
                centre,
                radius,
                offset: (offset.0 as f32, offset.1 as f32),
                top_scale: (1.0 / libm::sqrt(1.0 + lt * lt)) as f32,
                bottom_scale: (1.0 / libm::sqrt(1.0 + lb * lb)) as f32,
                lo: centre - Vec3::new(r, r, p.depth as f32),
                hi: centre + Vec3::new(r, r, p.height as f32),
            });
        }
        let lo = islands.iter().fold(Vec3::splat(f32::INFINITY), |m, i| m.min(i.lo));
        let hi = islands.iter().fold(Vec3::splat(f32::NEG_INFINITY), |m, i| m.max(i.hi));
        Islands { islands, noise, warp, height: p.height as f32, depth: p.depth as f32, lo, hi }
    }

    /// Highest point of any island, m.
    pub fn top(&self) -> f32 {
        self.hi.z
    }

    /// Lowest point of any island, m.
    pub fn bottom(&self) -> f32 {
        self.lo.z
    }

    #[inline]
    fn ridges(&self, x: f32, y: f32) -> f32 {
        0.5 * (self.noise.get_noise_2d(x, y) + 1.0)
    }

    /// Distance bound to one island, never below the distance to its box (so that skipping
    /// islands whose box is farther than the current distance changes nothing).
    #[inline]
    pub fn island_distance(&self, i: &Island, p: Vec3) -> f32 {
        self.bounded(i, p, box_distance(p, i.lo, i.hi))
    }

    /// `island_distance` given the distance `outside` to the island's box. Inside the box the
    /// bound is left alone (it can be negative there); on the box it is never negative, so
    /// the max with the box distance outside is continuous.
    #[inline]
    fn bounded(&self, i: &Island, p: Vec3, outside: f32) -> f32 {
        let (ux, uy) = ((p.x - i.centre.x) / i.radius, (p.y - i.centre.y) / i.radius);
        let (sx, sy) = (ux * WARP_FREQUENCY + i.offset.0, uy * WARP_FREQUENCY + i.offset.1);
        let wx = ux + WARP * self.warp.get_noise_2d(sx, sy);
        let wy = uy + WARP * self.warp.get_noise_2d(sy + 71.3, sx - 17.9);
        let rho = (wx * wx + wy * wy).sqrt();
        let u = (1.0 - rho * rho).clamp(-1.0, 1.0);
        let v = (1.0 - rho).clamp(-1.0, 1.0);
        let top = i.centre.z + self.height * (0.3 + 0.7 * self.ridges(p.x + i.offset.0, p.y + i.offset.1)) * u;
        let bottom =
            i.centre.z - self.depth * (0.5 + 0.5 * self.ridges(p.x - i.offset.1, p.y + i.offset.0 + 333.0)) * v;
        let d = ((p.z - top) * i.top_scale).max((bottom - p.z) * i.bottom_scale);
        if outside > 0.0 { d.max(outside) } else { d }
    }

    /// The union of `d` with every island near enough to matter; also which island won.
    #[inline]
    pub fn union(&self, p: Vec3, d: f32) -> (f32, bool) {
        // Outside a box, an island's distance is at least the box's; inside, anything goes.
        let outside = box_distance(p, self.lo, self.hi);
        if outside > 0.0 && outside >= d {
            return (d, false);
        }
        let (mut best, mut hit) = (d, false);
        for i in &self.islands {
            let outside = box_distance(p, i.lo, i.hi);
            if outside <= 0.0 || outside < best {
                let di = self.bounded(i, p, outside);
                if di < best {
                    best = di;
                    hit = true;
                }
            }
        }
        (best, hit)
    }
}
