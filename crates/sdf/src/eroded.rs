//! Wind-eroded rocks (supplement §7.2.1): rock masses (mesas, buttes, hoodoos) standing on the
//! ground, whose walls and tops are cut by 3D noise over a domain-warped point, with layered
//! (vertically stretched) noise for ledges and undercuts. Unioned with the ground by a smooth
//! minimum.

use fastnoise_lite::{FastNoiseLite, FractalType};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;

use crate::kernels::{NOISE_SLOPE, NOISE_SLOPE_3D, fractal_slope};
use crate::{fractal, simplex};

/// Wind-eroded rock masses (Table 4 lists no named parameters; these are ours).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct ErodedRockParams {
    /// rock masses per metre
    ///
    /// Rock masses per metre (frequency of the footprint noise).
    #[param(range = 1e-4..=1.0)]
    pub frequency: f64,
    /// share of the land the masses stand on
    #[param(range = 0.01..=0.9)]
    pub coverage: f64,
    /// height of the tops above the ground's datum, m
    #[param(range = 0.5..=1000.0, unit = "m")]
    pub height: f64,
    /// inward lean of the walls, m per m of height
    ///
    /// How much the walls lean inwards: metres of inset per metre of height (hoodoos: large).
    #[param(range = 0.0..=2.0)]
    pub taper: f64,
    /// depth the erosion noise cuts, m
    ///
    /// How deep the erosion noise cuts into walls and tops, m.
    #[param(range = 0.0..=100.0, unit = "m")]
    pub erosion: f64,
    /// erosion noise frequency, per m
    #[param(range = 1e-3..=10.0)]
    pub erosion_frequency: f64,
    /// vertical over horizontal erosion frequency
    ///
    /// Vertical over horizontal frequency of the erosion noise (> 1: horizontal ledges).
    #[param(range = 1.0..=10.0)]
    pub layering: f64,
    /// warp noise frequency, per m
    #[param(range = 1e-4..=10.0)]
    pub warping_frequency: f64,
    /// how far the warp moves, m
    ///
    /// How far the warp moves the erosion noise's input, m.
    #[param(range = 0.0..=100.0, unit = "m")]
    pub warping_strength: f64,
    /// fillet where the masses meet the ground, m
    #[param(range = 0.0..=50.0, unit = "m")]
    pub blend: f64,
    /// radius kept free of rock around the origin, m
    ///
    /// Radius around the origin (where the camera stands) kept free of rock, m; the masses
    /// thin out over as much again beyond it. 0: no clearing.
    #[param(range = 0.0..=5000.0, unit = "m")]
    pub clearing: f64,
}

/// The rock masses as a distance bound.
pub struct ErodedRocks {
    footprint: FastNoiseLite,
    erosion: FastNoiseLite,
    warp: FastNoiseLite,
    /// Footprint noise (0..1) threshold: rock where it exceeds this.
    threshold: f32,
    /// Metres per unit of footprint noise (the inverse of its gradient bound).
    scale: f32,
    height: f32,
    slope: f32,
    footprint_frequency: f32,
    taper: f32,
    depth: f32,
    /// Erosion depth of the tops: small enough that z + top_depth * n stays monotone in z, so
    /// the tops never shed floating slabs.
    top_depth: f32,
    layering: f32,
    strength: f32,
    clearing: f32,
    /// Gradient bounds of the wall and the top fields (they are divided by these).
    wall_lipschitz: f32,
    top_lipschitz: f32,
    pub blend: f32,
    /// The wall field's horizontal part sampled on a grid around the origin, for a lower bound
    /// without noise: it is 1-Lipschitz in (x, y), so W(p) >= W(c) - |p - c|.
    cache: Vec<f32>,
    cache_origin: (f32, f32),
    cache_step: f32,
    cache_dims: usize,
}

impl ErodedRocks {
    /// `ground_slope`: the ground's tilt along +x, which the tops follow.
    pub fn new(p: &ErodedRockParams, seed: Seed, ground_slope: f64) -> ErodedRocks {
        let footprint = fractal(seed.child("footprint"), FractalType::FBm, 3, 2.0, 0.5, p.frequency);
        let erosion = fractal(seed.child("erosion"), FractalType::FBm, 3, 2.0, 0.5, p.erosion_frequency);
        let warp = simplex(seed.child("warp"), p.warping_frequency);
        // The footprint noise mapped to 0..1 has half the raw slope.
        let footprint_slope = 0.5 * NOISE_SLOPE * p.frequency * fractal_slope(3, 2.0, 0.5);
        // The warp moves x and y by strength * 3D noise: Jacobian I + J, |J| <= sqrt(2) g.
        let stretch = 1.0 + std::f64::consts::SQRT_2 * p.warping_strength * NOISE_SLOPE_3D * p.warping_frequency;
        // The erosion noise is sampled at (x, y, layering * z): its gradient grows by layering.
        let erosion_slope = NOISE_SLOPE_3D * p.erosion_frequency * fractal_slope(3, 2.0, 0.5) * p.layering * stretch;
        let slope = ground_slope.abs();
        let top_depth = p.erosion.min(0.9 / erosion_slope);
        // The clearing subtracts up to (1 + margin) footprint units over `clearing` metres.
        let clearing_slope = if p.clearing > 0.0 { 2.0 / p.clearing } else { 0.0 };
        let scale = 1.0 / (footprint_slope + clearing_slope);
        // The threshold that leaves `coverage` of the land under rock: the footprint noise's
        // quantile over a fixed grid of samples (sorted, so the same on every machine).
        let mut samples: Vec<f32> = (0..64 * 64)
            .map(|k| {
                let step = (0.37 / p.frequency) as f32;
                let (x, y) = ((k % 64) as f32 * step, (k / 64) as f32 * step);
                0.5 * (footprint.get_noise_2d(x, y) + 1.0)
            })
            .collect();
        samples.sort_by(f32::total_cmp);
        let at = (((1.0 - p.coverage) * samples.len() as f64) as usize).min(samples.len() - 1);
        let threshold = samples[at];
        ErodedRocks {
            footprint,
            erosion,
            warp,
            threshold,
            scale: scale as f32,
            height: p.height as f32,
            slope: ground_slope as f32,
            footprint_frequency: p.frequency as f32,
            taper: p.taper as f32,
            depth: p.erosion as f32,
            top_depth: top_depth as f32,
            layering: p.layering as f32,
            strength: p.warping_strength as f32,
            clearing: p.clearing as f32,
            wall_lipschitz: (1.0 + p.taper * (1.0 + slope) + p.erosion * erosion_slope) as f32,
            top_lipschitz: (1.0 + slope + top_depth * erosion_slope) as f32,
            blend: p.blend as f32,
            cache: Vec::new(),
            cache_origin: (0.0, 0.0),
            cache_step: 1.0,
            cache_dims: 0,
        }
        .cached()
    }

    fn cached(mut self) -> ErodedRocks {
        // About 20 samples across a footprint feature, at most 768 x 768 of them.
        let step = (0.05 / self.frequency()).clamp(1.0, 100.0);
        let dims = 768usize;
        let half = 0.5 * step * (dims - 1) as f32;
        let mut cache = Vec::with_capacity(dims * dims);
        for j in 0..dims {
            for i in 0..dims {
                cache.push(self.wall_xy(i as f32 * step - half, j as f32 * step - half));
            }
        }
        self.cache = cache;
        self.cache_origin = (-half, -half);
        self.cache_step = step;
        self.cache_dims = dims;
        self
    }

    fn frequency(&self) -> f32 {
        self.footprint_frequency
    }

    /// Upper bound of the masses' height above the datum (slope excluded), m.
    pub fn top(&self) -> f32 {
        self.height + self.top_depth
    }

    /// The horizontal part of the wall field: 1-Lipschitz in (x, y), positive outside a mass.
    #[inline]
    fn wall_xy(&self, x: f32, y: f32) -> f32 {
        let m = 0.5 * (self.footprint.get_noise_2d(x, y) + 1.0);
        let clear = if self.clearing > 0.0 {
            let r = (x * x + y * y).sqrt();
            2.0 * (1.0 - (r - self.clearing) / self.clearing).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (self.threshold - m + clear) * self.scale
    }

    /// The footprint's wall field without erosion, m (positive outside a mass).
    #[inline]
    fn wall(&self, p: Vec3) -> f32 {
        self.wall_xy(p.x, p.y) + self.taper * (p.z - self.slope * p.x)
    }

    /// A lower bound of `distance(p)`: the walls and tops with the erosion noise at its
    /// extreme, and the walls' horizontal part from the cache where it reaches (one lookup),
    /// else from the footprint noise.
    #[inline]
    pub fn lower_bound(&self, p: Vec3) -> f32 {
        let top = (p.z - self.height - self.slope * p.x - self.top_depth) / self.top_lipschitz;
        if top > 0.0 {
            return top;
        }
        let (u, v) = ((p.x - self.cache_origin.0) / self.cache_step, (p.y - self.cache_origin.1) / self.cache_step);
        let last = (self.cache_dims - 1) as f32;
        let wall_xy = if u >= 0.0 && v >= 0.0 && u <= last && v <= last {
            let (i, j) = (u.round(), v.round());
            let (cx, cy) = (i * self.cache_step + self.cache_origin.0, j * self.cache_step + self.cache_origin.1);
            let off = ((p.x - cx) * (p.x - cx) + (p.y - cy) * (p.y - cy)).sqrt();
            self.cache[j as usize * self.cache_dims + i as usize] - off
        } else {
            self.wall_xy(p.x, p.y)
        };
        let wall = wall_xy + self.taper * (p.z - self.slope * p.x);
        top.max((wall - self.depth) / self.wall_lipschitz).max(self.clear(p))
    }

    /// The clearing's hard edge: no rock within `clearing` of the origin (an exact distance to
    /// the outside of that cylinder, so intersecting with it keeps the bound).
    #[inline]
    fn clear(&self, p: Vec3) -> f32 {
        if self.clearing > 0.0 { self.clearing - (p.x * p.x + p.y * p.y).sqrt() } else { f32::NEG_INFINITY }
    }

    /// Signed distance bound to the rock masses (negative inside).
    #[inline]
    pub fn distance(&self, p: Vec3) -> f32 {
        let wx = p.x + self.strength * self.warp.get_noise_3d(p.x, p.y, p.z);
        let wy = p.y + self.strength * self.warp.get_noise_3d(p.x + 517.3, p.y - 211.9, p.z + 93.1);
        let n = self.erosion.get_noise_3d(wx, wy, p.z * self.layering);
        let wall = (self.wall(p) + self.depth * n) / self.wall_lipschitz;
        let top = (p.z - self.height - self.slope * p.x + self.top_depth * n) / self.top_lipschitz;
        wall.max(top).max(self.clear(p))
    }
}
