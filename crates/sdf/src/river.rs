//! A river (supplement Table 10's river scenes): a meandering channel carved into the height
//! field, its bed below the water level and its banks rising to a floodplain above it, so the
//! scene's water fills the channel and nothing else.
//!
//! The channel's height at lateral distance d from the centre line is
//! `bed + (floodplain - bed) * smoothstep((d - bed_half) / span)`, chosen so that it crosses
//! the water level at `width / 2` and reaches the floodplain `bank_width` beyond; the ground is
//! the smooth minimum of the land and that.

use fastnoise_lite::FastNoiseLite;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;

use crate::kernels::{NOISE_SLOPE, smooth_min, smoothstep};
use crate::simplex;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct RiverParams {
    /// heading from the origin to the river, degrees from +x
    ///
    /// Heading from the origin to the river, degrees counter-clockwise from +x; the river
    /// runs across it.
    #[param(range = -360.0..=360.0, unit = "deg")]
    pub heading_deg: f64,
    /// distance from the origin to the centre line, m
    #[param(range = 0.0..=5000.0, unit = "m")]
    pub distance: f64,
    /// width of the water surface, m
    #[param(range = 1.0..=1000.0, unit = "m")]
    pub width: f64,
    /// depth of the bed below the water level, m
    #[param(range = 0.1..=50.0, unit = "m")]
    pub depth: f64,
    /// height of the floodplain above the water, m
    #[param(range = 0.1..=100.0, unit = "m")]
    pub bank_height: f64,
    /// reach of the banks beyond the water's edge, m
    #[param(range = 0.5..=1000.0, unit = "m")]
    pub bank_width: f64,
    /// sideways swing of the meanders, m
    #[param(range = 0.0..=1000.0, unit = "m")]
    pub meander_amplitude: f64,
    /// length of one meander, m
    #[param(range = 10.0..=10_000.0, unit = "m")]
    pub meander_wavelength: f64,
    /// fillet where the banks meet the land, m
    #[param(range = 0.0..=50.0, unit = "m")]
    pub blend: f64,
}

pub struct River {
    /// Unit heading to the river (across it) and along it.
    across: (f32, f32),
    distance: f32,
    meander: FastNoiseLite,
    amplitude: f32,
    bed: f32,
    floodplain: f32,
    bed_half: f32,
    span: f32,
    blend: f32,
    /// Gradient bound of the channel's height.
    pub lipschitz: f32,
}

impl River {
    pub fn new(p: &RiverParams, seed: Seed, level: f32) -> River {
        let h = p.heading_deg.to_radians();
        // The bank's smoothstep reaches the level at the water's edge and the floodplain
        // `bank_width` beyond it; the bed is flat in between what that leaves.
        let (half, depth, rise) = (0.5 * p.width, p.depth, p.bank_height);
        let at_edge = inverse_smoothstep(depth / (depth + rise));
        let inner = (at_edge * p.bank_width / (1.0 - at_edge)).min(half);
        let (bed_half, span) = (half - inner, inner + p.bank_width);
        let meander = simplex(seed.child("meander"), 1.0 / p.meander_wavelength);
        // d = |v - m(u)|: its gradient is at most sqrt(1 + m'^2).
        let swing = p.meander_amplitude * NOISE_SLOPE / p.meander_wavelength;
        let lipschitz = 1.5 * (depth + rise) / span * libm::sqrt(1.0 + swing * swing);
        River {
            across: (libm::cos(h) as f32, libm::sin(h) as f32),
            distance: p.distance as f32,
            meander,
            amplitude: p.meander_amplitude as f32,
            bed: level - depth as f32,
            floodplain: level + rise as f32,
            bed_half: bed_half as f32,
            span: span as f32,
            blend: p.blend as f32,
            lipschitz: lipschitz as f32,
        }
    }

    /// Lateral distance from the meandering centre line, m.
    #[inline]
    pub fn offset(&self, x: f32, y: f32) -> f32 {
        let across = x * self.across.0 + y * self.across.1 - self.distance;
        let along = -x * self.across.1 + y * self.across.0;
        (across - self.amplitude * self.meander.get_noise_2d(along, 0.0)).abs()
    }

    /// The land carved by the channel.
    #[inline]
    pub fn carve(&self, land: f32, x: f32, y: f32) -> f32 {
        let d = self.offset(x, y);
        let channel = self.bed + (self.floodplain - self.bed) * smoothstep((d - self.bed_half) / self.span);
        smooth_min(land, channel, self.blend)
    }
}

/// The t in 0..1 with smoothstep(t) = y.
fn inverse_smoothstep(y: f64) -> f64 {
    0.5 - libm::sin(libm::asin(1.0 - 2.0 * y) / 3.0)
}
