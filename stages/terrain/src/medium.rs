//! The water as a medium (`[terrain.medium]`): absorption and scattering per colour channel,
//! and the caustics the waves focus onto what lies below. Written as `strata:water:*` on the
//! water prim: the render side fills the water below the surface with a volume of these
//! coefficients and projects the caustics; ground truth integrates the extinction.

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::preset::Params;
use strata_usd::Value;
use strata_usd::tokens;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct WaterMedium {
    /// red absorption, 1/m
    ///
    /// Absorption coefficient per channel, 1/m: sea water takes red first.
    #[param(range = 0.0..=10.0, unit = "1/m")]
    pub absorption_red: f64,
    /// green absorption, 1/m
    #[param(range = 0.0..=10.0, unit = "1/m")]
    pub absorption_green: f64,
    /// blue absorption, 1/m
    #[param(range = 0.0..=10.0, unit = "1/m")]
    pub absorption_blue: f64,
    /// red scattering, 1/m
    ///
    /// Scattering coefficient per channel, 1/m: suspended particles and plankton.
    #[param(range = 0.0..=10.0, unit = "1/m")]
    pub scattering_red: f64,
    /// green scattering, 1/m
    #[param(range = 0.0..=10.0, unit = "1/m")]
    pub scattering_green: f64,
    /// blue scattering, 1/m
    #[param(range = 0.0..=10.0, unit = "1/m")]
    pub scattering_blue: f64,
    /// forward (>0) or backward (<0) scattering
    ///
    /// Henyey-Greenstein anisotropy of the scattering (sea water scatters forward).
    #[param(range = -0.95..=0.95)]
    pub anisotropy: f64,
    /// contrast of the caustic pattern below the water
    ///
    /// Contrast of the caustic pattern on lit surfaces below the water, 0 (none) to 1.
    #[param(range = 0.0..=1.0)]
    pub caustics: f64,
    /// size of the caustic cells, m
    #[param(range = 0.05..=20.0, unit = "m")]
    pub caustic_scale: f64,
}

impl WaterMedium {
    pub fn absorption(&self) -> [f64; 3] {
        [self.absorption_red, self.absorption_green, self.absorption_blue]
    }

    pub fn scattering(&self) -> [f64; 3] {
        [self.scattering_red, self.scattering_green, self.scattering_blue]
    }

    pub fn attributes(&self) -> Vec<(String, Value)> {
        let rgb = |c: [f64; 3]| Value::Color3(Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32));
        vec![
            (tokens::water_medium::ABSORPTION.to_owned(), rgb(self.absorption())),
            (tokens::water_medium::SCATTERING.to_owned(), rgb(self.scattering())),
            (tokens::water_medium::ANISOTROPY.to_owned(), Value::Float(self.anisotropy as f32)),
            (tokens::water_medium::CAUSTICS.to_owned(), Value::Float(self.caustics as f32)),
            (tokens::water_medium::CAUSTIC_SCALE.to_owned(), Value::Float(self.caustic_scale as f32)),
        ]
    }
}
