//! Voronoi rocks and grains (supplement §7.2.1): cellular noise makes cells on the surface of
//! the other elements, with noisy gaps between them; covered cells rise as rock lumps, and a
//! second, finer scale adds sand grains and pebbles. A union with the ground's height field.

use fastnoise_lite::FastNoiseLite;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};

use crate::kernels::{NOISE_SLOPE, unit, voronoi};
use crate::{fold, simplex};

/// Table 4's Voronoi rocks and grains: rock frequency, warping frequency; and their sizes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(rules = Self::rules, no_default)]
pub struct VoronoiRockParams {
    /// rock frequency: rock cells per metre
    #[param(range = 1e-3..=10.0)]
    pub frequency: f64,
    /// warping frequency of the cells, per m
    ///
    /// Frequency of the noise that bends the cell shapes, per metre.
    #[param(range = 1e-4..=10.0)]
    pub warping_frequency: f64,
    /// how far the cells bend, m
    ///
    /// How far the cell shapes are bent, m.
    #[param(range = 0.0..=100.0, unit = "m")]
    pub warping_strength: f64,
    /// height of the tallest rocks, m
    ///
    /// Height of the tallest rocks above the surface they lie on, m.
    #[param(range = 0.0..=50.0, unit = "m")]
    pub height: f64,
    /// share of the cells that hold a rock
    #[param(range = 0.0..=1.0)]
    pub coverage: f64,
    /// gap between rocks, in cells
    ///
    /// Width of the gaps between neighbouring rocks, in cells.
    #[param(range = 0.0..=0.5)]
    pub gap: f64,
    /// width of a rock's rounded rim, in cells
    ///
    /// Width of a rock's rounded rim, in cells (larger: rounder, lower rocks).
    #[param(range = 0.05..=1.0)]
    pub roundness: f64,
    /// grain cells per metre
    ///
    /// Grain cells per metre (the second, finer scale).
    #[param(range = 0.01..=100.0)]
    pub grain_frequency: f64,
    /// height of the grains, m
    #[param(range = 0.0..=1.0, unit = "m")]
    pub grain_height: f64,
}

impl VoronoiRockParams {
    fn rules(&self, v: &mut dyn Visitor) {
        v.rule("grain_frequency", self.grain_frequency >= self.frequency, "grain_frequency >= frequency");
    }
}

/// The rock and grain lumps as a height over the surface they lie on.
pub struct VoronoiRocks {
    warp: FastNoiseLite,
    seed: u32,
    grain_seed: u32,
    frequency: f32,
    strength: f32,
    height: f32,
    coverage: f32,
    gap: f32,
    roundness: f32,
    grain_frequency: f32,
    grain_height: f32,
    /// Upper bound of the lump height, m.
    pub max_height: f32,
    /// Upper bound of the lumps' |grad|.
    pub lipschitz: f32,
}

/// A lump over one Voronoi cell: zero in the gaps (so the cell's own random height never jumps
/// at a border), rising over the rim to a flat top: `s (2 - s)`, slope at most 2 / roundness.
#[inline]
fn lump(f1: f32, f2: f32, gap: f32, roundness: f32) -> f32 {
    let s = ((f2 - f1 - gap) / roundness).clamp(0.0, 1.0);
    s * (2.0 - s)
}

impl VoronoiRocks {
    pub fn new(p: &VoronoiRockParams, seed: Seed) -> VoronoiRocks {
        let warp = simplex(seed.child("warp"), p.warping_frequency);
        // The warped point moves by at most strength * grad per axis: its Jacobian is I + J
        // with |J| <= sqrt(2) * strength * NOISE_SLOPE * warping_frequency.
        let stretch = 1.0 + std::f64::consts::SQRT_2 * p.warping_strength * NOISE_SLOPE * p.warping_frequency;
        // F2 - F1 is 2-Lipschitz in cell units; a lump rises by 2 / roundness per unit of it.
        let rock_slope = p.height * 2.0 / p.roundness * 2.0 * p.frequency * stretch;
        let grain_slope = p.grain_height * 2.0 / p.roundness * 2.0 * p.grain_frequency;
        VoronoiRocks {
            warp,
            seed: fold(seed.child("cells")) as u32,
            grain_seed: fold(seed.child("grains")) as u32,
            frequency: p.frequency as f32,
            strength: p.warping_strength as f32,
            height: p.height as f32,
            coverage: p.coverage as f32,
            gap: p.gap as f32,
            roundness: p.roundness as f32,
            grain_frequency: p.grain_frequency as f32,
            grain_height: p.grain_height as f32,
            max_height: (p.height + p.grain_height) as f32,
            lipschitz: (rock_slope + grain_slope) as f32,
        }
    }

    /// Height of the rocks and grains over the surface at (x, y), m, and whether a rock (not
    /// only grains) is there.
    #[inline]
    pub fn height(&self, x: f32, y: f32) -> (f32, bool) {
        let mut rock = 0.0;
        if self.height > 0.0 && self.coverage > 0.0 {
            let (wx, wy) = if self.strength > 0.0 {
                (
                    x + self.strength * self.warp.get_noise_2d(x, y),
                    y + self.strength * self.warp.get_noise_2d(x + 517.3, y - 211.9),
                )
            } else {
                (x, y)
            };
            let (f1, f2, id) = voronoi(wx * self.frequency, wy * self.frequency, self.seed);
            if unit(id) < self.coverage {
                // Each rock its own height, 40 to 100 % of the tallest.
                let h = self.height * (0.4 + 0.6 * unit(id.rotate_left(7)));
                rock = h * lump(f1, f2, self.gap, self.roundness);
            }
        }
        let mut grain = 0.0;
        if self.grain_height > 0.0 {
            let (f1, f2, id) = voronoi(x * self.grain_frequency, y * self.grain_frequency, self.grain_seed);
            grain = self.grain_height * (0.3 + 0.7 * unit(id)) * lump(f1, f2, self.gap, self.roundness);
        }
        (rock + grain, rock > 0.05 * self.height)
    }
}
