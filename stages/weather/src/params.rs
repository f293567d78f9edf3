//! The `[weather]` preset section: the wind, and each element with its chance and the weather
//! crate's parameters for it.

use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_weather::{CloudParams, CloudType, FogParams, OceanParams, PrecipitationParams, Wind};

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
#[params(no_default)]
pub struct WeatherParams {
    /// frames with time samples (0 or 1: a still image)
    ///
    /// Frames with time samples (1: a still image); particles and waves move across them.
    #[param(range = 0..=10_000)]
    pub frames: i64,
    #[param(section)]
    pub wind: WindParams,
    #[param(section)]
    pub clouds: CloudsParams,
    #[param(section)]
    pub fog: FogChoice,
    #[param(section)]
    pub precipitation: PrecipitationChoice,
    #[param(section)]
    pub ocean: OceanChoice,
}

/// The one wind every element shares, varied per seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
pub struct WindParams {
    /// wind speed, m/s
    #[param(range = 0.0..=40.0, default = 4.0, unit = "m/s")]
    pub speed: f64,
    /// random change of speed per seed, +-m/s
    #[param(range = 0.0..=40.0, default = 2.0)]
    pub speed_jitter: f64,
    /// direction it blows toward, degrees from +x
    #[param(range = -360.0..=360.0, default = 0.0, unit = "deg")]
    pub direction_deg: f64,
    /// random change per seed, +-degrees
    #[param(range = 0.0..=180.0, default = 180.0, unit = "deg")]
    pub direction_jitter_deg: f64,
}

impl WindParams {
    pub fn draw(&self, seed: Seed) -> Wind {
        use rand::RngExt;
        let mut rng = seed.rng();
        let mut jitter = |amount: f64| amount * (2.0 * rng.random::<f64>() - 1.0);
        let speed = (self.speed + jitter(self.speed_jitter)).clamp(0.0, 40.0);
        let direction_deg = (self.direction_deg + jitter(self.direction_jitter_deg)).rem_euclid(360.0);
        Wind { speed, direction_deg }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
pub struct CloudsParams {
    /// chance that a seed has clouds
    #[param(range = 0.0..=1.0, default = 0.0)]
    pub chance: f64,
    #[param(skip, default = CloudType::Cumulus)]
    pub kind: CloudType,
    /// side of the square of sky they cover, m
    ///
    /// Side of the square of sky the clouds cover, centred on the camera, m.
    #[param(range = 500.0..=100_000.0, default = 30_000.0, unit = "m")]
    pub extent: f64,
    /// voxels along the grid's longest side
    #[param(range = 16..=1024, default = 256)]
    pub voxels: i64,
    #[param(section)]
    pub params: CloudParams,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
#[params(no_default)]
pub struct FogChoice {
    /// chance that a seed has fog
    #[param(range = CloudsParams::CHANCE)]
    pub chance: f64,
    #[param(section)]
    pub params: FogParams,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
pub struct PrecipitationChoice {
    /// chance that a seed has this rain, snow, dust or leaves
    #[param(range = CloudsParams::CHANCE, default = 0.0)]
    pub chance: f64,
    #[param(section)]
    pub params: PrecipitationParams,
    /// how wet surfaces are in rain (0 dry, 1 soaked)
    ///
    /// How wet every surface is while it rains, 0 (dry) to 1 (soaked).
    #[param(range = 0.0..=1.0, default = 0.8)]
    pub wetness: f64,
    /// share of upward faces snow covers while it snows
    ///
    /// How much of the upward faces snow covers while it snows, 0 to 1.
    #[param(range = 0.0..=1.0, default = 0.7)]
    pub snow_cover: f64,
    /// dust: distance at which its haze halves contrast, m (0: none)
    ///
    /// Dust's haze: the distance at which it halves a far surface's contrast, m (0: none).
    #[param(range = 0.0..=100_000.0, default = 800.0)]
    pub haze_distance: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
pub struct OceanChoice {
    /// chance of waves where the terrain has water
    #[param(range = CloudsParams::CHANCE, default = 0.0)]
    pub chance: f64,
    /// waves reach this far from the camera, m
    ///
    /// Waves reach this far from the camera; the water beyond stays flat, m.
    #[param(range = 10.0..=100_000.0, default = 2000.0, unit = "m")]
    pub view_distance: f64,
    /// cells around the camera (their angular size)
    ///
    /// Segments around the camera: the cells' angular size, so their size grows with distance.
    #[param(range = 16..=4096, default = 256)]
    pub segments: i64,
    #[param(section)]
    pub params: OceanParams,
}
