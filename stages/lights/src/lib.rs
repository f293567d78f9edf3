//! The lights stage: a sun (DistantLight) and a sky (DomeLight carrying StrataSkyAPI) that
//! agree on where the sun is. Writes `layers/lights.usda`.

use glam::{DVec3, Vec3};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::preset::Params;
use strata_pipeline::paths::CAMERA_PATH;
use strata_pipeline::{Stage, StageContext, StageError, StageReport, provenance};
use strata_usd::tokens;
use strata_usd::{Value, Xform};

pub const SUN_PATH: &str = "/World/Lights/Sun";
pub const SKY_PATH: &str = "/World/Lights/Sky";
/// The lamp is the camera's child, so it follows the camera wherever a later layer moves it.
pub const LAMP_NAME: &str = "Lamp";
/// The flashlight is the camera's child too: a spot that looks where the lens looks.
pub const FLASHLIGHT_NAME: &str = "Flashlight";
const LAMP_RADIUS: f32 = 0.05;
/// A torch's reflector: a few centimetres across.
const FLASHLIGHT_RADIUS: f32 = 0.02;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct LightsParams {
    /// sun height above the horizon, degrees
    #[param(range = 0.5..=90.0, unit = "deg")]
    pub sun_elevation_deg: f64,
    /// random change of elevation per seed, +-degrees
    #[param(range = 0.0..=45.0, unit = "deg")]
    pub sun_elevation_jitter_deg: f64,
    /// direction the sun shines from, degrees counter-clockwise from +x
    #[param(range = -360.0..=360.0, unit = "deg")]
    pub sun_azimuth_deg: f64,
    /// random change of azimuth per seed, +-degrees
    #[param(range = 0.0..=180.0, unit = "deg")]
    pub sun_azimuth_jitter_deg: f64,
    /// DistantLight intensity (irradiance, W/m2 in Blender's terms)
    #[param(range = 0.0..=1000.0)]
    pub sun_intensity: f64,
    /// angular diameter of the sun disc, degrees
    #[param(range = 0.01..=20.0, unit = "deg")]
    pub sun_angle_deg: f64,
    /// sky (DomeLight) intensity multiplier
    #[param(range = 0.0..=100.0)]
    pub sky_intensity: f64,
    /// observer altitude for the sky model, m
    #[param(range = 0.0..=60_000.0, unit = "m")]
    pub altitude: f64,
    /// air (Rayleigh) density relative to Earth's
    #[param(range = 0.0..=10.0)]
    pub air_density: f64,
    /// dust (Mie) density relative to Earth's
    #[param(range = 0.0..=10.0)]
    pub dust_density: f64,
    /// ozone density relative to Earth's
    #[param(range = 0.0..=10.0)]
    pub ozone_density: f64,
    /// lamp carried above the camera, W (0: none)
    ///
    /// Power of a small lamp carried above the camera, W (0: none); lights a cave.
    #[serde(default)]
    #[param(range = 0.0..=100_000.0)]
    pub lamp_power: f64,
    /// A flashlight held beside the camera, shining where it looks (Infinigen's camera light).
    #[serde(default)]
    #[param(section)]
    pub flashlight: Flashlight,
}

/// A spot light at the camera: a SphereLight with UsdLux's ShapingAPI cone.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
pub struct Flashlight {
    /// flashlight beside the camera, W over the sphere (0: none)
    ///
    /// W, as if it shone in every direction (UsdLux's cone only masks; 0: none).
    #[param(range = 0.0..=100_000.0, default = 0.0)]
    pub power: f64,
    /// half-angle of its beam, degrees
    #[param(range = 1.0..=90.0, default = 25.0, unit = "deg")]
    pub cone_deg: f64,
    /// share of the cone over which the beam fades at its edge
    #[param(range = 0.0..=1.0, default = 0.3)]
    pub softness: f64,
}

pub struct LightsStage {
    pub params: LightsParams,
}

impl Stage for LightsStage {
    type Inputs = LightsParams;

    fn name(&self) -> &'static str {
        "lights"
    }

    fn version(&self) -> u32 {
        4
    }

    /// The sun's direction is absolute (from the preset and seed), so nothing is read from
    /// the stage: moving the camera does not move the sun.
    fn gather(&self, _ctx: &StageContext) -> Result<LightsParams, StageError> {
        Ok(self.params.clone())
    }

    fn run(&self, p: LightsParams, ctx: &mut StageContext) -> Result<StageReport, StageError> {
        let (elevation, azimuth) = sun_angles(&p, ctx.seed());

        let w = ctx.layer_writer()?;
        let usd = |e| ctx.error(e);
        w.define("/World", "Xform", None).map_err(usd)?;
        w.define("/World/Lights", "Xform", None).map_err(usd)?;
        w.define(SUN_PATH, "DistantLight", None).map_err(usd)?;
        w.distant_light(SUN_PATH, p.sun_intensity as f32, p.sun_angle_deg as f32, Vec3::ONE).map_err(usd)?;
        let rotate = sun_rotation(elevation, azimuth);
        w.xform(SUN_PATH, &Xform { translate: DVec3::ZERO, rotate_xyz_deg: rotate, scale: None }).map_err(usd)?;
        provenance(&w, SUN_PATH, "sun", self.version(), ctx.seed(), &p, "lights").map_err(usd)?;

        w.define(SKY_PATH, "DomeLight", None).map_err(usd)?;
        w.dome_light(SKY_PATH, p.sky_intensity as f32, Vec3::ONE).map_err(usd)?;
        let f = |v: f64| Value::Float(v as f32);
        let sky = [
            (tokens::sky::MODEL.to_owned(), Value::Token("multipleScattering".into())),
            (tokens::sky::SUN_ELEVATION.to_owned(), f(elevation)),
            (tokens::sky::SUN_AZIMUTH.to_owned(), f(azimuth)),
            (tokens::sky::SUN_ANGULAR_DIAMETER.to_owned(), f(p.sun_angle_deg)),
            (tokens::sky::SUN_INTENSITY.to_owned(), f(1.0)),
            (tokens::sky::SUN_DISC.to_owned(), Value::Bool(true)),
            (tokens::sky::ALTITUDE.to_owned(), f(p.altitude)),
            (tokens::sky::AIR_DENSITY.to_owned(), f(p.air_density)),
            (tokens::sky::DUST_DENSITY.to_owned(), f(p.dust_density)),
            (tokens::sky::OZONE_DENSITY.to_owned(), f(p.ozone_density)),
        ];
        w.apply_api(SKY_PATH, tokens::sky::API, &sky, &[(tokens::sky::SUN, SUN_PATH)]).map_err(usd)?;
        if p.lamp_power > 0.0 {
            // A hand's width above the lens (camera space: +Y is up).
            let lamp = CameraLamp {
                name: LAMP_NAME,
                radius: LAMP_RADIUS,
                color: Vec3::new(1.0, 0.9, 0.8),
                at: DVec3::Y * 0.15,
            };
            lamp.author(&w, p.lamp_power).map_err(usd)?;
        }
        let torch = &p.flashlight;
        if torch.power > 0.0 {
            // A white LED, a little cool, held at the right hand below the lens: its shadows
            // fall visibly beside what it lights.
            let light = CameraLamp {
                name: FLASHLIGHT_NAME,
                radius: FLASHLIGHT_RADIUS,
                color: Vec3::new(0.95, 0.97, 1.0),
                at: DVec3::new(0.2, -0.1, 0.0),
            };
            let path = light.author(&w, torch.power).map_err(usd)?;
            // The cone's axis is the light's -Z, which is where the camera looks.
            let cone = [
                ("inputs:shaping:cone:angle".to_owned(), Value::Float(torch.cone_deg.clamp(1.0, 90.0) as f32)),
                ("inputs:shaping:cone:softness".to_owned(), Value::Float(torch.softness.clamp(0.0, 1.0) as f32)),
            ];
            w.apply_api(&path, "ShapingAPI", &cone, &[]).map_err(usd)?;
        }
        w.save().map_err(usd)?;
        Ok(StageReport::default().with("sun_elevation_deg", elevation).with("sun_azimuth_deg", azimuth))
    }
}

/// The sun's elevation (0.5..=90) and azimuth (0..360), degrees: the preset's, jittered by
/// the stage seed.
pub fn sun_angles(p: &LightsParams, seed: strata_core::Seed) -> (f64, f64) {
    let mut rng = seed.child("sun").rng();
    let mut jitter = |amount: f64| amount * (2.0 * rng.random::<f64>() - 1.0);
    let elevation = (p.sun_elevation_deg + jitter(p.sun_elevation_jitter_deg)).clamp(0.5, 90.0);
    let azimuth = (p.sun_azimuth_deg + jitter(p.sun_azimuth_jitter_deg)).rem_euclid(360.0);
    (elevation, azimuth)
}

/// The DistantLight's rotateXYZ for a sun at `elevation` and `azimuth` (degrees). It shines
/// down its local -Z: tilt +Z from the zenith down to the elevation (towards -Y), then turn
/// -Y to the azimuth.
pub fn sun_rotation(elevation: f64, azimuth: f64) -> Vec3 {
    Vec3::new((90.0 - elevation) as f32, 0.0, (azimuth + 90.0) as f32)
}

/// A small sphere light that rides with the camera (its child), `at` in camera space.
struct CameraLamp {
    name: &'static str,
    radius: f32,
    color: Vec3,
    at: DVec3,
}

impl CameraLamp {
    /// Authors the lamp emitting `power` watts; returns its path.
    fn author(&self, w: &strata_usd::LayerWriter, power: f64) -> Result<String, strata_usd::UsdError> {
        let path = format!("{CAMERA_PATH}/{}", self.name);
        w.over(CAMERA_PATH)?;
        w.define(&path, "SphereLight", None)?;
        // UsdLux intensity is radiance: a sphere of area A at radiance L emits pi * A * L.
        let area = 4.0 * std::f64::consts::PI * f64::from(self.radius).powi(2);
        let radiance = power / (std::f64::consts::PI * area);
        w.sphere_light(&path, radiance as f32, self.radius, self.color)?;
        w.xform(&path, &Xform { translate: self.at, rotate_xyz_deg: Vec3::ZERO, scale: None })?;
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Mat3;

    fn params() -> LightsParams {
        let text = include_str!("../../biomes/plain.toml");
        let table: toml::Table = toml::from_str(text).unwrap();
        table["lights"].clone().try_into().unwrap()
    }

    /// USD's rotateXYZ: X first, then Y, then Z.
    fn rotate_xyz(deg: Vec3) -> Mat3 {
        let r = deg * (std::f32::consts::PI / 180.0);
        Mat3::from_rotation_z(r.z) * Mat3::from_rotation_y(r.y) * Mat3::from_rotation_x(r.x)
    }

    /// The light travels from the sun: its -Z is minus the direction to the sun that the sky
    /// (StrataSkyAPI's elevation and azimuth, counter-clockwise from +x) names.
    #[test]
    fn the_sun_lamp_shines_from_where_the_sky_puts_the_sun() {
        for (elevation, azimuth) in [(45.0, 0.0), (10.0, 90.0), (70.0, 215.0), (0.5, 359.0), (90.0, 30.0)] {
            let (e, a) = (f64::to_radians(elevation) as f32, f64::to_radians(azimuth) as f32);
            let to_sun = Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin());
            let shines = rotate_xyz(sun_rotation(elevation, azimuth)) * -Vec3::Z;
            assert!((shines + to_sun).length() < 1e-5, "{elevation}, {azimuth}: {shines} against {to_sun}");
        }
    }

    /// The jitter stays within its bounds, and the same seed draws the same sun.
    #[test]
    fn the_sun_is_jittered_within_bounds_and_deterministic() {
        let mut p = params();
        (p.sun_elevation_deg, p.sun_elevation_jitter_deg, p.sun_azimuth_deg, p.sun_azimuth_jitter_deg) =
            (40.0, 10.0, 350.0, 30.0);
        let mut spread = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..200 {
            let seed = strata_core::Seed(k);
            let (e, a) = sun_angles(&p, seed);
            assert_eq!((e, a), sun_angles(&p, seed), "deterministic");
            assert!((30.0..=50.0).contains(&e), "elevation {e}");
            let off = (a - 350.0 + 180.0).rem_euclid(360.0) - 180.0;
            assert!(off.abs() <= 30.0 && (0.0..360.0).contains(&a), "azimuth {a}");
            spread = (spread.0.min(e), spread.1.max(e));
        }
        assert!(spread.1 - spread.0 > 15.0, "the jitter is used: {spread:?}");
        // Near the horizon the elevation is clamped above it.
        (p.sun_elevation_deg, p.sun_elevation_jitter_deg) = (1.0, 5.0);
        assert!((0..50).all(|k| sun_angles(&p, strata_core::Seed(k)).0 >= 0.5));
    }
}
