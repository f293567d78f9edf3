//! The weather stage: clouds as OpenVDB volumes, fog as a medium the render side maps to
//! Cycles, rain, snow and dust as particles in the camera's view, and waves on the terrain's
//! water. Each element appears with the chance its preset gives, decided per seed. Writes
//! `layers/weather.usdc` and `assets/weather/*.vdb`.

mod clouds;
mod leaves;
pub mod ocean;
mod params;
pub mod particles;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_pipeline::{Frames, Stage, StageContext, StageError, StageReport, TerrainWater, provenance};
use strata_usd::tokens;
use strata_usd::{StageCamera, Value};
use strata_weather::{PrecipitationKind, Wind};

pub use params::{CloudsParams, FogChoice, OceanChoice, PrecipitationChoice, WeatherParams, WindParams};

pub const WEATHER_PATH: &str = "/World/Weather";
pub const FOG_PATH: &str = "/World/Weather/Fog";

pub struct WeatherStage {
    pub params: WeatherParams,
}

/// What the stage reads: its preset, the cameras, the image height (how far a particle stays
/// above one pixel), and the water's level and extent from the terrain layer.
#[derive(Serialize, Deserialize)]
pub struct WeatherInputs {
    params: WeatherParams,
    /// The scene's frame range: the layer samples every frame of it and the one after.
    frames: (i64, i64),
    cameras: Vec<Vec<f64>>,
    height_px: u32,
    water: Option<TerrainWater>,
    #[serde(skip)]
    views: Vec<StageCamera>,
}

/// What one seed draws: which elements appear, and the wind they share.
#[derive(Clone, Debug, PartialEq)]
pub struct Draw {
    pub wind: Wind,
    pub clouds: bool,
    pub fog: bool,
    pub precipitation: bool,
    pub ocean: bool,
}

impl WeatherParams {
    /// The elements this seed shows, each by its own chance, and the seed's wind.
    pub fn draw(&self, seed: strata_core::Seed, has_water: bool) -> Draw {
        use rand::RngExt;
        let roll = |label: &str, chance: f64| seed.child(label).rng().random::<f64>() < chance;
        Draw {
            wind: self.wind.draw(seed.child("wind")),
            clouds: roll("clouds", self.clouds.chance),
            fog: roll("fog", self.fog.chance),
            precipitation: roll("precipitation", self.precipitation.chance),
            ocean: has_water && roll("ocean", self.ocean.chance),
        }
    }
}

impl Stage for WeatherStage {
    type Inputs = WeatherInputs;

    fn name(&self) -> &'static str {
        "weather"
    }

    fn version(&self) -> u32 {
        3
    }

    fn gather(&self, ctx: &StageContext) -> Result<WeatherInputs, StageError> {
        let stage = ctx.composed()?;
        // The first frame's camera comes first: the weather is laid out around it.
        let views = ctx.cameras_over_frames(&stage)?;
        let height_px = stage.render_resolution().map_err(|e| ctx.error(e))?.map_or(1080, |r| r.height);
        let water = TerrainWater::read(&stage).map_err(|e| ctx.error(e))?;
        Ok(WeatherInputs {
            params: self.params.clone(),
            frames: ctx.frames(),
            cameras: views.iter().map(StageCamera::fingerprint).collect(),
            height_px,
            water,
            views,
        })
    }

    fn run(&self, inputs: WeatherInputs, ctx: &mut StageContext) -> Result<StageReport, StageError> {
        let p = &inputs.params;
        let seed = ctx.seed();
        let draw = p.draw(seed, inputs.water.is_some());
        let camera = inputs.views.first().ok_or_else(|| ctx.error("the stage has no camera"))?;
        let frames = Frames::new(inputs.frames, p.frames, ctx.fps());
        let mut report = StageReport::default();

        // Files the layer names are written first: a failure leaves no layer behind.
        let clouds = if draw.clouds {
            let made = clouds::write_clouds(ctx, &p.clouds, seed.child("clouds"), camera)?;
            report = report.with("cloud_voxels", made.active_voxels).with("vdb_bytes", made.bytes);
            Some(made)
        } else {
            None
        };

        let w = ctx.layer_writer()?;
        let usd = |e| ctx.error(e);
        w.define("/World", "Xform", None).map_err(usd)?;
        w.define(WEATHER_PATH, "Scope", None).map_err(usd)?;
        let wind = draw.wind;
        let velocity = wind.velocity();
        w.apply_api(
            WEATHER_PATH,
            tokens::weather::API,
            &[
                // Doubles: the wind with these digits makes the same waves and particles again.
                (tokens::weather::WIND_SPEED.to_owned(), Value::Double(wind.speed)),
                (tokens::weather::WIND_DIRECTION.to_owned(), Value::Double(wind.direction_deg)),
                (tokens::weather::WIND_VELOCITY.to_owned(), Value::Vector3(velocity)),
            ],
            &[],
        )
        .map_err(usd)?;
        provenance(&w, WEATHER_PATH, "weather", self.version(), seed, p, "weather").map_err(usd)?;

        if let Some(made) = &clouds {
            clouds::author(&w, made, &p.clouds).map_err(usd)?;
        }
        let kind = draw.precipitation.then_some(p.precipitation.params.kind);
        let haze = (kind == Some(PrecipitationKind::Dust) && p.precipitation.haze_distance > 0.0)
            .then(|| dust_haze(p.precipitation.haze_distance, camera.position().z));
        if let Some(f) = draw.fog.then_some(&p.fog.params).or(haze.as_ref()) {
            w.define(FOG_PATH, "Scope", None).map_err(usd)?;
            w.apply_api(
                FOG_PATH,
                tokens::fog::API,
                &[
                    (tokens::fog::DENSITY.to_owned(), Value::Float(f.density as f32)),
                    (tokens::fog::FALLOFF_HEIGHT.to_owned(), Value::Float(f.falloff_height as f32)),
                    (tokens::fog::BASE_ALTITUDE.to_owned(), Value::Float(f.base_altitude as f32)),
                    (tokens::fog::ALBEDO.to_owned(), Value::Color3(Vec3::from(f.color.channels()))),
                    (tokens::fog::ANISOTROPY.to_owned(), Value::Float(f.anisotropy as f32)),
                ],
                &[],
            )
            .map_err(usd)?;
            w.semantic_label(FOG_PATH, "fog").map_err(usd)?;
        }
        // Surfaces under the weather: wet in rain, snow on their upward faces while it snows.
        // Attributes on the weather prim, so any stronger layer can dry or whiten a scene.
        let (wetness, snow) = match kind {
            Some(PrecipitationKind::Rain) => (p.precipitation.wetness, 0.0),
            Some(PrecipitationKind::Snow) => (0.0, p.precipitation.snow_cover),
            _ => (0.0, 0.0),
        };
        w.set_attrs(
            WEATHER_PATH,
            &[
                (tokens::weather::WETNESS.to_owned(), Value::Float(wetness as f32)),
                (tokens::weather::SNOW_COVER.to_owned(), Value::Float(snow as f32)),
            ],
        )
        .map_err(usd)?;
        if draw.precipitation {
            let files = leaves::LayerFiles { scene_dir: ctx.scene_dir(), layer_file: ctx.layer_file() };
            let counts =
                particles::author(&w, &files, &p.precipitation.params, &wind, seed, camera, inputs.height_px, &frames)
                    .map_err(|e| ctx.error(e))?;
            report = report.with("particles_per_frame", counts);
        }
        if let (true, Some(water)) = (draw.ocean, &inputs.water) {
            let vertices = ocean::author(&w, &p.ocean, &wind, seed.child("ocean"), camera, water, &frames)
                .map_err(|e| ctx.error(e))?;
            report = report.with("ocean_vertices", vertices);
        }
        w.save().map_err(usd)?;
        let shown: Vec<String> = [
            (draw.clouds, p.clouds.kind.to_string()),
            (draw.fog, "fog".to_owned()),
            (draw.precipitation, p.precipitation.params.kind.to_string()),
            (draw.ocean, "waves".to_owned()),
        ]
        .into_iter()
        .filter_map(|(on, name)| on.then_some(name))
        .collect();
        Ok(report.with("elements", shown).with("wind_speed", wind.speed).with("wind_direction_deg", wind.direction_deg))
    }
}

/// Dust's haze as height fog: pale tan, at full density up to a little above the camera, with
/// the extinction that halves a surface's contrast `distance` metres away.
fn dust_haze(distance: f64, camera_z: f64) -> strata_weather::FogParams {
    strata_weather::FogParams {
        density: std::f64::consts::LN_2 / distance,
        falloff_height: 150.0,
        base_altitude: camera_z + 20.0,
        color: strata_weather::Rgb { r: 0.86, g: 0.76, b: 0.6 },
        anisotropy: 0.5,
    }
}
