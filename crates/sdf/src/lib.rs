//! Terrain as a pure function of (scene seed, preset terrain section): signed-distance
//! elements (Infinigen supplement §7.2.1, Table 4) composed by min and max. The camera stage
//! sphere-traces it directly and the terrain stage meshes it, so both see the same ground.
//!
//! Every distance here is a bound: it never exceeds the true distance to the surface, so
//! sphere tracing and the mesher's block pruning are safe.

pub mod caves;
pub mod kernels;

use fastnoise_lite::{FastNoiseLite, FractalType, NoiseType};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};

pub use caves::{CaveParams, Caves};
use kernels::{NOISE_SLOPE, dune_profile, fractal_slope, height_field, smooth_max};

/// The terrain section of a preset: which elements make the ground, with their parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainShape {
    pub ground: GroundParams,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mountains: Option<MountainParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dunes: Option<DuneParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub caves: Option<CaveParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub water: Option<WaterParams>,
}

impl Params for TerrainShape {
    fn visit(&self, v: &mut dyn Visitor) {
        v.section("ground", &self.ground);
        if let Some(m) = &self.mountains {
            v.section("mountains", m);
        }
        if let Some(d) = &self.dunes {
            v.section("dunes", d);
        }
        if let Some(c) = &self.caves {
            v.section("caves", c);
        }
        if let Some(w) = &self.water {
            v.section("water", w);
        }
    }
}

/// Ground with slope: fractal noise over a tilted plane.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundParams {
    /// Height of the largest features, metres.
    pub amplitude: f64,
    /// Wavelength of the largest features, metres.
    pub feature_size: f64,
    pub octaves: i64,
    pub lacunarity: f64,
    pub gain: f64,
    /// Rise per metre along +x.
    pub slope: f64,
}

impl Params for GroundParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("amplitude", self.amplitude, 0.0..=500.0, "height of the largest features, m");
        v.number("feature_size", self.feature_size, 1.0..=5000.0, "wavelength of the largest features, m");
        v.integer("octaves", self.octaves, 1..=10, "noise octaves (finer detail with more)");
        v.number("lacunarity", self.lacunarity, 1.5..=3.0, "frequency ratio between octaves");
        v.number("gain", self.gain, 0.1..=0.9, "amplitude ratio between octaves");
        v.number("slope", self.slope, -0.5..=0.5, "rise per metre along +x");
    }
}

/// Mountains: multi-scale ridged noise (Table 4: mountain frequency, number of scales).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountainParams {
    /// Ridges per metre of the largest scale.
    pub frequency: f64,
    pub num_scales: i64,
    /// Peak height above the ground, m.
    pub height: f64,
    /// Share of the land the mountains rise from (smaller: separate peaks).
    pub coverage: f64,
    /// Width of the fillet where mountains meet the ground, m.
    pub blend: f64,
}

impl Params for MountainParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("frequency", self.frequency, 1e-5..=0.1, "mountain frequency: ridges per metre, largest scale");
        v.integer("num_scales", self.num_scales, 1..=10, "number of noise scales");
        v.number("height", self.height, 0.0..=5000.0, "peak height above the ground, m");
        v.number("coverage", self.coverage, 0.05..=1.0, "share of the land the mountains rise from");
        v.number("blend", self.blend, 0.0..=500.0, "fillet where mountains meet the ground, m");
    }
}

/// Sand dunes (Table 4: dune frequency, warping frequency).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DuneParams {
    /// Dunes per metre along the wind.
    pub frequency: f64,
    /// Frequency of the noise that bends the dune crests, per metre.
    pub warping_frequency: f64,
    /// How far the crests are bent, m.
    pub warping_strength: f64,
    pub height: f64,
    /// Wind heading, degrees counter-clockwise from +x.
    pub wind_deg: f64,
}

impl Params for DuneParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("frequency", self.frequency, 1e-3..=1.0, "dune frequency: dunes per metre along the wind");
        v.number("warping_frequency", self.warping_frequency, 1e-4..=1.0, "warping frequency of the crests, per m");
        v.number("warping_strength", self.warping_strength, 0.0..=1000.0, "how far the crests bend, m");
        v.number("height", self.height, 0.0..=200.0, "dune height, m");
        v.number("wind_deg", self.wind_deg, -360.0..=360.0, "wind heading, degrees from +x");
    }
}

/// Still water and ocean: a level surface, meshed separately (Table 4: water level).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaterParams {
    /// Height of the water surface, m.
    pub level: f64,
}

impl Params for WaterParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("level", self.level, -5000.0..=5000.0, "water level, m");
    }
}

/// Which element a surface point belongs to (the `element` primvar).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Element {
    Ground = 0,
    Mountains = 1,
    Dunes = 2,
    Cave = 3,
}

/// Per-point terrain attributes, for primvars (masks for materials and scattering).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attributes {
    pub element: Element,
    /// 1 on cave walls, floors and ceilings.
    pub cave: f32,
    /// 1 below the water level.
    pub under_water: f32,
    /// Height, m.
    pub altitude: f32,
}

struct Mountains {
    noise: FastNoiseLite,
    height: f32,
    coverage: f32,
    blend: f32,
}

struct Dunes {
    warp: FastNoiseLite,
    frequency: f32,
    strength: f32,
    height: f32,
    wind: (f32, f32),
}

/// The terrain of a scene: evaluate, trace, and attribute.
pub struct TerrainSdf {
    ground: FastNoiseLite,
    amplitude: f32,
    slope: f32,
    mountains: Option<Mountains>,
    dunes: Option<Dunes>,
    caves: Option<Caves>,
    water_level: Option<f32>,
    /// Upper bound of |grad h| of the combined height field.
    lipschitz: f32,
    /// Upper bound of the height field, m.
    top: f32,
    cave_camera: bool,
}

fn fold(seed: Seed) -> i32 {
    // FastNoise Lite takes an i32 seed; fold the 64 bits so every bit matters.
    (seed.0 ^ (seed.0 >> 32)) as u32 as i32
}

fn fractal(seed: Seed, kind: FractalType, octaves: i64, lacunarity: f64, gain: f64, frequency: f64) -> FastNoiseLite {
    let mut n = FastNoiseLite::with_seed(fold(seed));
    n.set_noise_type(Some(NoiseType::OpenSimplex2));
    n.set_fractal_type(Some(kind));
    n.set_fractal_octaves(Some(octaves as i32));
    n.set_fractal_lacunarity(Some(lacunarity as f32));
    n.set_fractal_gain(Some(gain as f32));
    n.set_frequency(Some(frequency as f32));
    n
}

/// The camera (or a ray origin) is inside the terrain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Underground {
    pub depth: f32,
}

impl TerrainSdf {
    /// The terrain of a scene. The camera and terrain stages both build it this way, so they
    /// see the same field.
    pub fn for_scene(shape: &TerrainShape, scene_seed: Seed) -> TerrainSdf {
        TerrainSdf::new(shape, scene_seed.child("terrain"))
    }

    pub fn new(shape: &TerrainShape, seed: Seed) -> TerrainSdf {
        let g = &shape.ground;
        let ground =
            fractal(seed.child("ground"), FractalType::FBm, g.octaves, g.lacunarity, g.gain, 1.0 / g.feature_size);
        let mut base_slope =
            NOISE_SLOPE * g.amplitude * fractal_slope(g.octaves, g.lacunarity, g.gain) / g.feature_size + g.slope.abs();
        let mut top = g.amplitude;
        let dunes = shape.dunes.as_ref().map(|d| {
            let warp = fractal(seed.child("dunes"), FractalType::FBm, 2, 2.0, 0.5, d.warping_frequency);
            let phase_slope = d.frequency
                * (1.0 + d.warping_strength * NOISE_SLOPE * fractal_slope(2, 2.0, 0.5) * d.warping_frequency);
            base_slope += d.height * 4.0 * phase_slope;
            top += d.height;
            let w = d.wind_deg.to_radians();
            Dunes {
                warp,
                frequency: d.frequency as f32,
                strength: d.warping_strength as f32,
                height: d.height as f32,
                wind: (libm::cos(w) as f32, libm::sin(w) as f32),
            }
        });
        let mut lipschitz = base_slope;
        let mountains = shape.mountains.as_ref().map(|m| {
            let noise = fractal(seed.child("mountains"), FractalType::Ridged, m.num_scales, 2.0, 0.5, m.frequency);
            // Ridged octaves double the slope of |n|; mapping to 0..1 halves it again.
            let slope = NOISE_SLOPE * m.frequency * fractal_slope(m.num_scales, 2.0, 0.5) * m.height / m.coverage;
            lipschitz = lipschitz.max(slope);
            top = top.max(m.height);
            Mountains { noise, height: m.height as f32, coverage: m.coverage as f32, blend: m.blend as f32 }
        });
        let mut field = TerrainSdf {
            ground,
            amplitude: g.amplitude as f32,
            slope: g.slope as f32,
            mountains,
            dunes,
            caves: None,
            water_level: shape.water.as_ref().map(|w| w.level as f32),
            lipschitz: lipschitz as f32,
            top: top as f32,
            cave_camera: shape.caves.as_ref().is_some_and(|c| c.camera_inside == 1),
        };
        if let Some(c) = &shape.caves {
            let caves = Caves::new(c, seed.child("caves"), |x, y| f64::from(field.height(x as f32, y as f32)));
            field.caves = Some(caves);
        }
        field
    }

    fn ground_height(&self, x: f32, y: f32) -> f32 {
        self.amplitude * self.ground.get_noise_2d(x, y) + self.slope * x
    }

    fn dune_height(&self, x: f32, y: f32) -> f32 {
        self.dunes.as_ref().map_or(0.0, |d| {
            let along = x * d.wind.0 + y * d.wind.1;
            let bend = d.strength * d.warp.get_noise_2d(x, y);
            d.height * dune_profile(d.frequency * (along + bend))
        })
    }

    fn mountain_height(&self, x: f32, y: f32) -> Option<f32> {
        self.mountains.as_ref().map(|m| {
            let r = 0.5 * (m.noise.get_noise_2d(x, y) + 1.0);
            m.height * (r - (1.0 - m.coverage)) / m.coverage
        })
    }

    /// Height of the open-sky surface (all elements but the caves) at (x, y).
    pub fn height(&self, x: f32, y: f32) -> f32 {
        let base = self.ground_height(x, y) + self.dune_height(x, y);
        match (self.mountain_height(x, y), &self.mountains) {
            (Some(m), Some(mp)) => smooth_max(base, m, mp.blend),
            _ => base,
        }
    }

    /// An upper bound of the terrain's height (the slope term excluded).
    pub fn top(&self) -> f32 {
        self.top
    }

    /// An upper bound of the surface's slope (rise per metre), slope term included.
    pub fn max_slope(&self) -> f32 {
        self.lipschitz
    }

    pub fn caves(&self) -> Option<&Caves> {
        self.caves.as_ref()
    }

    pub fn water_level(&self) -> Option<f32> {
        self.water_level
    }

    /// Signed distance bound: positive in the air, negative in rock, never larger than the
    /// true distance.
    #[inline]
    pub fn distance(&self, p: Vec3) -> f32 {
        let d = height_field(p.z, self.height(p.x, p.y), self.lipschitz);
        match &self.caves {
            Some(c) => d.max(-c.distance(p)),
            None => d,
        }
    }

    /// What a point near the surface is: its element, cave, water, altitude.
    pub fn attributes(&self, p: Vec3) -> Attributes {
        let open = height_field(p.z, self.height(p.x, p.y), self.lipschitz);
        let carved = self.caves.as_ref().map_or(f32::NEG_INFINITY, |c| -c.distance(p));
        let in_cave = carved > open;
        let element = if in_cave {
            Element::Cave
        } else if let Some(m) = self.mountain_height(p.x, p.y)
            && m > self.ground_height(p.x, p.y) + self.dune_height(p.x, p.y)
        {
            Element::Mountains
        } else if self.dunes.is_some() {
            Element::Dunes
        } else {
            Element::Ground
        };
        Attributes {
            element,
            cave: f32::from(u8::from(in_cave)),
            under_water: self.water_level.map_or(0.0, |w| f32::from(u8::from(p.z < w))),
            altitude: p.z,
        }
    }

    /// Sphere-traces a ray; the distance along the unit direction `dir` to the terrain, or
    /// `None` if it does not hit within `max_distance`. Errors if the origin is in rock.
    pub fn trace(&self, origin: Vec3, dir: Vec3, max_distance: f32) -> Result<Option<f32>, Underground> {
        let start = self.distance(origin);
        if start < 0.0 {
            return Err(Underground { depth: -start });
        }
        let mut t = 0.0f32;
        for _ in 0..8192 {
            let d = self.distance(origin + dir * t);
            if d < 1e-4 * (1.0 + t) {
                return Ok(Some(t));
            }
            t += d.max(1e-4 * (1.0 + t));
            if t > max_distance {
                return Ok(None);
            }
        }
        Ok(Some(t))
    }

    /// Where a camera stands: the floor found straight below `from`, and the free height
    /// above it (to the ceiling, or unbounded under open sky).
    pub fn floor_below(&self, from: Vec3) -> Result<(Vec3, f32), Underground> {
        let reach = (from.z - (-self.top - 1.0e4)).max(1.0);
        let down = self.trace(from, -Vec3::Z, reach)?.unwrap_or(reach);
        let floor = from - Vec3::Z * down;
        let up = self.trace(from, Vec3::Z, 1.0e4)?.map_or(f32::INFINITY, |u| u + down);
        Ok((floor, up))
    }

    /// Where the camera stands: on the ground under the origin, or in the first cavern when
    /// the caves say so.
    pub fn camera_anchor(&self) -> Vec3 {
        match &self.caves {
            Some(c) if !c.segments.is_empty() && self.distance(c.start) > 0.0 && self.cave_camera => c.start,
            _ => Vec3::new(0.0, 0.0, self.top + self.slope.abs() * 10.0 + 10.0),
        }
    }
}

#[cfg(test)]
mod tests;
