//! The `[weather]` preset section: the wind, and each element with its chance and the weather
//! crate's parameters for it.

use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};
use strata_weather::{CloudParams, CloudType, FogParams, OceanParams, PrecipitationParams, Wind};

const CHANCE: std::ops::RangeInclusive<f64> = 0.0..=1.0;

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WeatherParams {
    /// Frames with time samples (1: a still image); particles and waves move across them.
    pub frames: i64,
    pub wind: WindParams,
    pub clouds: CloudsParams,
    pub fog: FogChoice,
    pub precipitation: PrecipitationChoice,
    pub ocean: OceanChoice,
}

/// The one wind every element shares, varied per seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WindParams {
    pub speed: f64,
    pub speed_jitter: f64,
    pub direction_deg: f64,
    pub direction_jitter_deg: f64,
}

impl Default for WindParams {
    fn default() -> Self {
        WindParams { speed: 4.0, speed_jitter: 2.0, direction_deg: 0.0, direction_jitter_deg: 180.0 }
    }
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

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CloudsParams {
    pub chance: f64,
    pub kind: CloudType,
    /// Side of the square of sky the clouds cover, centred on the camera, m.
    pub extent: f64,
    /// Voxels along the grid's longest side.
    pub voxels: i64,
    pub params: CloudParams,
}

impl Default for CloudsParams {
    fn default() -> Self {
        CloudsParams {
            chance: 0.0,
            kind: CloudType::Cumulus,
            // A deck 1-2 km up reaches the horizon's last few degrees 15 km out.
            extent: 30_000.0,
            voxels: 256,
            params: CloudParams::default(),
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FogChoice {
    pub chance: f64,
    pub params: FogParams,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PrecipitationChoice {
    pub chance: f64,
    pub params: PrecipitationParams,
    /// How wet every surface is while it rains, 0 (dry) to 1 (soaked).
    pub wetness: f64,
    /// How much of the upward faces snow covers while it snows, 0 to 1.
    pub snow_cover: f64,
    /// Dust's haze: the distance at which it halves a far surface's contrast, m (0: none).
    pub haze_distance: f64,
}

impl Default for PrecipitationChoice {
    fn default() -> Self {
        PrecipitationChoice {
            chance: 0.0,
            params: PrecipitationParams::default(),
            wetness: 0.8,
            snow_cover: 0.7,
            haze_distance: 800.0,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OceanChoice {
    /// Chance of waves where the terrain has water.
    pub chance: f64,
    /// Waves reach this far from the camera; the water beyond stays flat, m.
    pub view_distance: f64,
    /// Segments around the camera: the cells' angular size, so their size grows with distance.
    pub segments: i64,
    pub params: OceanParams,
}

impl Default for OceanChoice {
    fn default() -> Self {
        OceanChoice { chance: 0.0, view_distance: 2000.0, segments: 256, params: OceanParams::default() }
    }
}

impl Params for WeatherParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.integer("frames", self.frames, 0..=10_000, "frames with time samples (0 or 1: a still image)");
        v.section("wind", &self.wind);
        v.section("clouds", &self.clouds);
        v.section("fog", &self.fog);
        v.section("precipitation", &self.precipitation);
        v.section("ocean", &self.ocean);
    }
}

impl Params for WindParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("speed", self.speed, 0.0..=40.0, "wind speed, m/s");
        v.number("speed_jitter", self.speed_jitter, 0.0..=40.0, "random change of speed per seed, +-m/s");
        v.number("direction_deg", self.direction_deg, -360.0..=360.0, "direction it blows toward, degrees from +x");
        v.number("direction_jitter_deg", self.direction_jitter_deg, 0.0..=180.0, "random change per seed, +-degrees");
    }
}

impl Params for CloudsParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("chance", self.chance, CHANCE, "chance that a seed has clouds");
        v.number("extent", self.extent, 500.0..=100_000.0, "side of the square of sky they cover, m");
        v.integer("voxels", self.voxels, 16..=1024, "voxels along the grid's longest side");
        v.section("params", &self.params);
    }
}

impl Params for FogChoice {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("chance", self.chance, CHANCE, "chance that a seed has fog");
        v.section("params", &self.params);
    }
}

impl Params for PrecipitationChoice {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("chance", self.chance, CHANCE, "chance that a seed has this rain, snow, dust or leaves");
        v.section("params", &self.params);
        v.number("wetness", self.wetness, 0.0..=1.0, "how wet surfaces are in rain (0 dry, 1 soaked)");
        v.number("snow_cover", self.snow_cover, 0.0..=1.0, "share of upward faces snow covers while it snows");
        v.number(
            "haze_distance",
            self.haze_distance,
            0.0..=100_000.0,
            "dust: distance at which its haze halves contrast, m (0: none)",
        );
    }
}

impl Params for OceanChoice {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("chance", self.chance, CHANCE, "chance of waves where the terrain has water");
        v.number("view_distance", self.view_distance, 10.0..=100_000.0, "waves reach this far from the camera, m");
        v.integer("segments", self.segments, 16..=4096, "cells around the camera (their angular size)");
        v.section("params", &self.params);
    }
}
