//! Terrain as a pure function of (scene seed, preset terrain section): signed-distance
//! elements (Infinigen supplement §7.2.1, Table 4) composed by min and max. The camera stage
//! sphere-traces it directly and the terrain stage meshes it, so both see the same ground.
//!
//! Every distance here is a bound: it never exceeds the true distance to the surface, so
//! sphere tracing and the mesher's block pruning are safe.

pub mod caves;
pub mod cliff;
pub mod detail;
pub mod eroded;
pub mod islands;
pub mod kernels;
pub mod river;
pub mod rocks;
pub mod tiles;

use fastnoise_lite::{FastNoiseLite, FractalType, NoiseType};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};

pub use caves::{CaveParams, Caves};
pub use cliff::{Cliff, CliffParams};
pub use detail::{DetailParams, SurfaceDetail};
pub use eroded::{ErodedRockParams, ErodedRocks};
pub use islands::{IslandParams, Islands};
use kernels::{NOISE_SLOPE, dune_profile, fractal_slope, smooth_max, smooth_min, smoothstep};
pub use river::{River, RiverParams};
pub use rocks::{VoronoiRockParams, VoronoiRocks};
pub use tiles::{TileParams, Tiles};

/// The terrain section of a preset: which elements make the ground, with their parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default, rules = Self::rules)]
pub struct TerrainShape {
    #[param(section)]
    pub ground: GroundParams,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[param(section)]
    pub mountains: Option<MountainParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[param(section)]
    pub dunes: Option<DuneParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[param(section)]
    pub caves: Option<CaveParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[param(section)]
    pub water: Option<WaterParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[param(section)]
    pub tiles: Option<TileParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[param(section)]
    pub voronoi_rocks: Option<VoronoiRockParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[param(section)]
    pub eroded_rocks: Option<ErodedRockParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[param(section)]
    pub islands: Option<IslandParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[param(section)]
    pub snow: Option<SnowParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[param(section)]
    pub cliff: Option<CliffParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[param(section)]
    pub river: Option<RiverParams>,
    /// Relief below the field's scales, displaced into the mesh (not in `distance`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[param(section)]
    pub detail: Option<DetailParams>,
}

impl TerrainShape {
    /// Only the ground: every other element left out.
    pub fn ground_only(ground: GroundParams) -> TerrainShape {
        TerrainShape {
            ground,
            mountains: None,
            dunes: None,
            caves: None,
            water: None,
            tiles: None,
            voronoi_rocks: None,
            eroded_rocks: None,
            islands: None,
            snow: None,
            cliff: None,
            river: None,
            detail: None,
        }
    }
}

impl TerrainShape {
    fn rules(&self, v: &mut dyn Visitor) {
        if self.river.is_some() {
            v.rule("river", self.water.is_some(), "a river needs [terrain.shape.water] for its level");
        }
    }
}

/// Ground with slope: fractal noise over a tilted plane.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct GroundParams {
    /// height of the largest features, m
    #[param(range = 0.0..=500.0, unit = "m")]
    pub amplitude: f64,
    /// wavelength of the largest features, m
    #[param(range = 1.0..=5000.0, unit = "m")]
    pub feature_size: f64,
    /// noise octaves (finer detail with more)
    #[param(range = 1..=10)]
    pub octaves: i64,
    /// frequency ratio between octaves
    #[param(range = 1.5..=3.0)]
    pub lacunarity: f64,
    /// amplitude ratio between octaves
    #[param(range = 0.1..=0.9)]
    pub gain: f64,
    /// rise per metre along +x
    #[param(range = -0.5..=0.5)]
    pub slope: f64,
}

/// Mountains: multi-scale ridged noise (Table 4: mountain frequency, number of scales).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct MountainParams {
    /// mountain frequency: ridges per metre, largest scale
    #[param(range = 1e-5..=0.1)]
    pub frequency: f64,
    /// number of noise scales
    #[param(range = 1..=10)]
    pub num_scales: i64,
    /// peak height above the ground, m
    #[param(range = 0.0..=5000.0, unit = "m")]
    pub height: f64,
    /// share of the land the mountains rise from
    #[param(range = 0.05..=1.0)]
    pub coverage: f64,
    /// fillet where mountains meet the ground, m
    #[param(range = 0.0..=500.0, unit = "m")]
    pub blend: f64,
}

/// Sand dunes (Table 4: dune frequency, warping frequency).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct DuneParams {
    /// dune frequency: dunes per metre along the wind
    #[param(range = 1e-3..=1.0)]
    pub frequency: f64,
    /// warping frequency of the crests, per m
    ///
    /// Frequency of the noise that bends the dune crests, per metre.
    #[param(range = 1e-4..=1.0)]
    pub warping_frequency: f64,
    /// how far the crests bend, m
    #[param(range = 0.0..=1000.0, unit = "m")]
    pub warping_strength: f64,
    /// dune height, m
    #[param(range = 0.0..=200.0, unit = "m")]
    pub height: f64,
    /// wind heading, degrees from +x
    #[param(range = -360.0..=360.0, unit = "deg")]
    pub wind_deg: f64,
}

/// Still water and ocean: a level surface, meshed separately (Table 4: water level).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct WaterParams {
    /// water level, m
    ///
    /// Height of the water surface, m.
    #[param(range = -5000.0..=5000.0, unit = "m")]
    pub level: f64,
    /// how high above the water the beach reaches, m
    #[serde(default = "default_beach_height")]
    #[param(range = 0.0..=50.0, unit = "m")]
    pub beach_height: f64,
}

fn default_beach_height() -> f64 {
    1.5
}

/// Snow by altitude and slope (Table 4: snow), where the tiled landscape's simulated snow does
/// not already say; the `snow` attribute takes the larger of the two.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct SnowParams {
    /// altitude of the snow line, m
    #[param(range = -5000.0..=10_000.0, unit = "m")]
    pub line: f64,
    /// height over which the cover fades in, m
    ///
    /// Height over which the cover goes from none to full, m.
    #[param(range = 0.1..=2000.0, unit = "m")]
    pub fade: f64,
    /// steepest slope holding snow, rise per m
    #[param(range = 0.05..=10.0)]
    pub max_slope: f64,
}

/// Which element a surface point belongs to (the `element` primvar).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Element {
    Ground = 0,
    Mountains = 1,
    Dunes = 2,
    Cave = 3,
    /// Voronoi rocks (the grains alone do not count).
    Rocks = 4,
    ErodedRocks = 5,
    Islands = 6,
    /// The tiled landscape.
    Landscape = 7,
    Cliff = 8,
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
    /// Snow cover, 0..1: from the tiled landscape's snow, or by altitude and slope.
    pub snow: f32,
    /// Snow depth on the tiled landscape, m.
    pub snow_depth: f32,
    /// Beach, 0..1: near and just above the water level on gentle slopes.
    pub beach: f32,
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
    beach_height: f32,
    tiles: Option<Tiles>,
    rocks: Option<VoronoiRocks>,
    eroded: Option<ErodedRocks>,
    islands: Option<Islands>,
    snow: Option<SnowParams>,
    cliff: Option<Cliff>,
    river: Option<River>,
    detail: Option<SurfaceDetail>,
    /// Upper bound of |grad h| of the combined height field (without the Voronoi rocks).
    lipschitz: f32,
    /// 1 / sqrt(1 + lipschitz^2): the height field's distance scale.
    bare_scale: f32,
    /// 1 / sqrt(1 + L^2) for the height field with the Voronoi rocks (kept at most 2/3 of the
    /// bare field's, so that the rocks are only evaluated in a band near the ground).
    rock_scale: f32,
    /// The band around the base height where the rocks are evaluated: (below, above), m.
    rock_band: (f32, f32),
    /// Upper bound of the ground-bound elements' height, m (islands excluded).
    top_ground: f32,
    /// Upper bound of the terrain's height, m.
    top: f32,
    cave_camera: bool,
}

pub(crate) fn fold(seed: Seed) -> i32 {
    // FastNoise Lite takes an i32 seed; fold the 64 bits so every bit matters.
    (seed.0 ^ (seed.0 >> 32)) as u32 as i32
}

pub(crate) fn fractal(
    seed: Seed,
    kind: FractalType,
    octaves: i64,
    lacunarity: f64,
    gain: f64,
    frequency: f64,
) -> FastNoiseLite {
    let mut n = FastNoiseLite::with_seed(fold(seed));
    n.set_noise_type(Some(NoiseType::OpenSimplex2));
    n.set_fractal_type(Some(kind));
    n.set_fractal_octaves(Some(octaves as i32));
    n.set_fractal_lacunarity(Some(lacunarity as f32));
    n.set_fractal_gain(Some(gain as f32));
    n.set_frequency(Some(frequency as f32));
    n
}

/// A single-octave OpenSimplex2 noise, the warps' building block.
pub(crate) fn simplex(seed: Seed, frequency: f64) -> FastNoiseLite {
    let mut n = FastNoiseLite::with_seed(fold(seed));
    n.set_noise_type(Some(NoiseType::OpenSimplex2));
    n.set_fractal_type(Some(FractalType::None));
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
        let tiles = shape.tiles.as_ref().map(|t| {
            let tiles = Tiles::new(t, seed.child("tiles"));
            base_slope += f64::from(tiles.lipschitz);
            top += f64::from(tiles.max_height);
            tiles
        });
        let mut lipschitz = base_slope;
        let river = shape.river.as_ref().map(|r| {
            let level = shape.water.as_ref().map_or(0.0, |w| w.level as f32);
            let river = River::new(r, seed.child("river"), level);
            lipschitz = lipschitz.max(f64::from(river.lipschitz));
            river
        });
        let mountains = shape.mountains.as_ref().map(|m| {
            let noise = fractal(seed.child("mountains"), FractalType::Ridged, m.num_scales, 2.0, 0.5, m.frequency);
            // Ridged octaves double the slope of |n|; mapping to 0..1 halves it again.
            let slope = NOISE_SLOPE * m.frequency * fractal_slope(m.num_scales, 2.0, 0.5) * m.height / m.coverage;
            lipschitz = lipschitz.max(slope);
            top = top.max(m.height);
            Mountains { noise, height: m.height as f32, coverage: m.coverage as f32, blend: m.blend as f32 }
        });
        let rocks = shape.voronoi_rocks.as_ref().map(|r| VoronoiRocks::new(r, seed.child("voronoi_rocks")));
        let bare = libm::sqrt(1.0 + lipschitz * lipschitz);
        let rock_scale = rocks.as_ref().map_or(1.0 / bare, |r| {
            let l = lipschitz + f64::from(r.lipschitz);
            1.0 / libm::sqrt(1.0 + l * l).max(1.5 * bare)
        });
        // See `rock_union`: with k = rock_scale * sqrt(1 + L^2) <= 2/3, the rocks cannot change
        // the distance above h + M / (1 - k) or below h - M k / (1 - k).
        let rock_band = rocks.as_ref().map_or((0.0, 0.0), |r| {
            let k = rock_scale * bare;
            let m = f64::from(r.max_height);
            ((m * k / (1.0 - k)) as f32 * 1.001 + 1e-3, (m / (1.0 - k)) as f32 * 1.001 + 1e-3)
        });
        let mut top_ground = top + rocks.as_ref().map_or(0.0, |r| f64::from(r.max_height));
        let eroded = shape.eroded_rocks.as_ref().map(|e| ErodedRocks::new(e, seed.child("eroded_rocks"), g.slope));
        if let Some(e) = &eroded {
            top_ground = top_ground.max(f64::from(e.top()));
        }
        let islands = shape.islands.as_ref().map(|i| Islands::new(i, seed.child("islands")));
        let top_all = islands.as_ref().map_or(top_ground, |i| top_ground.max(f64::from(i.top())));
        let mut field = TerrainSdf {
            ground,
            amplitude: g.amplitude as f32,
            slope: g.slope as f32,
            mountains,
            dunes,
            caves: None,
            water_level: shape.water.as_ref().map(|w| w.level as f32),
            beach_height: shape.water.as_ref().map_or(0.0, |w| w.beach_height as f32),
            tiles,
            rocks,
            eroded,
            islands,
            snow: shape.snow.clone(),
            cliff: None,
            river,
            detail: shape.detail.as_ref().map(|d| SurfaceDetail::new(d, seed.child("detail"))),
            lipschitz: lipschitz as f32,
            bare_scale: (1.0 / bare) as f32,
            rock_scale: rock_scale as f32,
            rock_band,
            top_ground: top_ground as f32,
            top: top_all as f32,
            cave_camera: shape.caves.as_ref().is_some_and(|c| c.camera_inside == 1),
        };
        if let Some(c) = &shape.cliff {
            let cliff = Cliff::new(c, seed.child("cliff"), |x, y| field.base_height(x, y));
            field.top_ground = field.top_ground.max(cliff.top());
            field.top = field.top.max(cliff.top());
            field.cliff = Some(cliff);
        }
        if let Some(c) = &shape.caves {
            let caves = Caves::new(c, seed.child("caves"), |x, y| f64::from(field.height(x as f32, y as f32)));
            field.caves = Some(caves);
        }
        field
    }

    fn ground_height(&self, x: f32, y: f32) -> f32 {
        let tile = self.tiles.as_ref().map_or(0.0, |t| t.height(x, y));
        self.amplitude * self.ground.get_noise_2d(x, y) + self.slope * x + tile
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

    /// Height of the height-field elements but the Voronoi rocks (ground, tiled landscape,
    /// dunes, mountains) at (x, y); `lipschitz`-Lipschitz.
    pub fn base_height(&self, x: f32, y: f32) -> f32 {
        let base = self.ground_height(x, y) + self.dune_height(x, y);
        let land = match (self.mountain_height(x, y), &self.mountains) {
            (Some(m), Some(mp)) => smooth_max(base, m, mp.blend),
            _ => base,
        };
        self.river.as_ref().map_or(land, |r| r.carve(land, x, y))
    }

    /// Height of the open-sky height field (the base with the Voronoi rocks and grains on it)
    /// at (x, y). The 3D elements (eroded rocks, islands, caves) are not in it.
    pub fn height(&self, x: f32, y: f32) -> f32 {
        let base = self.base_height(x, y);
        self.rocks.as_ref().map_or(base, |r| base + r.height(x, y).0)
    }

    /// An upper bound of the terrain's height, floating islands included (the slope term
    /// excluded).
    pub fn top(&self) -> f32 {
        self.top
    }

    /// An upper bound of the height of everything that stands on the ground (the islands
    /// excluded; the slope term excluded).
    pub fn top_ground(&self) -> f32 {
        self.top_ground
    }

    /// Whether any snow can lie: settled on the tiled landscape, or by altitude.
    pub fn has_snow(&self) -> bool {
        self.snow.is_some() || self.tiles.as_ref().is_some_and(|t| t.snow.iter().any(|&s| s > 0.0))
    }

    pub fn tiles(&self) -> Option<&Tiles> {
        self.tiles.as_ref()
    }

    pub fn islands(&self) -> Option<&Islands> {
        self.islands.as_ref()
    }

    /// Upper bound of |grad| of `base_height`.
    pub fn lipschitz(&self) -> f32 {
        self.lipschitz
    }

    /// The base height field (height `h` at p) unioned with the Voronoi rocks on it, and the
    /// rocks' (height, is a rock) where they were evaluated.
    ///
    /// With b = (z - h) / sqrt(1 + L^2) the bare field, r = (z - h - lump) * rock_scale the
    /// rocks' height field and g = (z - h - M) / sqrt(1 + L^2) (M: the lumps' top; a bound of
    /// the distance to the union too, since the union lies under the graph of h + M), the
    /// union is min(b, max(r, g)): a max and a min of 1-Lipschitz bounds. Far above the
    /// ground r <= g for sure, and far below r >= b, so the result is g or b there exactly,
    /// without evaluating the rocks.
    #[inline]
    fn rock_union(&self, p: Vec3, h: f32) -> (f32, Option<(f32, bool)>) {
        // height_field(z, h, L), with its scale computed once.
        let above = p.z - h;
        let bare = above * self.bare_scale;
        let Some(r) = &self.rocks else { return (bare, None) };
        let g = (above - r.max_height) * self.bare_scale;
        if above >= self.rock_band.1 {
            return (g, None);
        }
        if above <= -self.rock_band.0 {
            return (bare, None);
        }
        let (lump, rock) = r.height(p.x, p.y);
        (bare.min(((above - lump) * self.rock_scale).max(g)), Some((lump, rock)))
    }

    /// The height field with the Voronoi rocks, the eroded rocks and the islands: each element
    /// is skipped where a cheap lower bound of its distance shows it cannot change the result,
    /// which gives exactly the same value as evaluating it.
    #[inline]
    fn open_distance(&self, p: Vec3) -> f32 {
        let h = self.base_height(p.x, p.y);
        let mut d = self.rock_union(p, h).0;
        if let Some(e) = &self.eroded
            && e.lower_bound(p) < d + e.blend
        {
            d = smooth_min(d, e.distance(p), e.blend);
        }
        if let Some(c) = &self.cliff {
            d = smooth_min(d, c.distance(p), c.blend);
        }
        if let Some(i) = &self.islands {
            d = i.union(p, d).0;
        }
        d
    }

    pub fn cliff(&self) -> Option<&Cliff> {
        self.cliff.as_ref()
    }

    /// The relief the mesh is displaced by, below the field's own scales.
    pub fn detail(&self) -> Option<&SurfaceDetail> {
        self.detail.as_ref()
    }

    pub fn river(&self) -> Option<&River> {
        self.river.as_ref()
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
        let d = self.open_distance(p);
        match &self.caves {
            Some(c) => d.max(-c.distance(p)),
            None => d,
        }
    }

    /// Steepness of the ground under any Voronoi rocks (`base_height`) at (x, y), rise per
    /// metre (central differences).
    pub fn slope_at(&self, x: f32, y: f32) -> f32 {
        let e = 0.25;
        let gx = (self.base_height(x + e, y) - self.base_height(x - e, y)) / (2.0 * e);
        let gy = (self.base_height(x, y + e) - self.base_height(x, y - e)) / (2.0 * e);
        (gx * gx + gy * gy).sqrt()
    }

    /// What a point near the surface is: its element, cave, water, snow, beach, altitude.
    pub fn attributes(&self, p: Vec3) -> Attributes {
        let base = self.base_height(p.x, p.y);
        let (field, rocks) = self.rock_union(p, base);
        let rock = rocks.is_some_and(|r| r.1);
        let eroded = self.eroded.as_ref().map_or(f32::INFINITY, |e| e.distance(p));
        let island = self.islands.as_ref().map_or(f32::INFINITY, |i| i.union(p, f32::INFINITY).0);
        let cliff = self.cliff.as_ref().map_or(f32::INFINITY, |c| c.distance(p));
        let open = smooth_min(field, eroded, self.eroded.as_ref().map_or(0.0, |e| e.blend)).min(island).min(cliff);
        let carved = self.caves.as_ref().map_or(f32::NEG_INFINITY, |c| -c.distance(p));
        let in_cave = carved > open;
        let element = if in_cave {
            Element::Cave
        } else if island < field.min(eroded) {
            Element::Islands
        } else if cliff < field.min(eroded) {
            Element::Cliff
        } else if eroded < field {
            Element::ErodedRocks
        } else if rock {
            Element::Rocks
        } else if let Some(m) = self.mountain_height(p.x, p.y)
            && m > self.ground_height(p.x, p.y) + self.dune_height(p.x, p.y)
        {
            Element::Mountains
        } else if self.tiles.is_some() {
            Element::Landscape
        } else if self.dunes.is_some() {
            Element::Dunes
        } else {
            Element::Ground
        };
        let on_field = matches!(
            element,
            Element::Ground | Element::Mountains | Element::Dunes | Element::Rocks | Element::Landscape
        );
        // The slope only where snow by altitude or a beach can be.
        let by_altitude = self.snow.as_ref().map_or(0.0, |s| smoothstep((p.z - s.line as f32) / s.fade as f32 + 0.5));
        let near_water = self.water_level.is_some_and(|w| p.z > w - 0.5 && p.z < w + self.beach_height);
        let slope = if on_field && (by_altitude > 0.0 || near_water) { self.slope_at(p.x, p.y) } else { 0.0 };
        let snow_depth = match &self.tiles {
            Some(t) if on_field => t.snow_depth(p.x, p.y),
            _ => 0.0,
        };
        let mut snow = smoothstep(snow_depth / 0.15);
        if let Some(s) = &self.snow
            && !in_cave
        {
            let steep = s.max_slope as f32;
            let holds = 1.0 - smoothstep((slope - steep) / (0.25 * steep) + 0.5);
            snow = snow.max(by_altitude * holds);
        }
        let under_water = self.water_level.map_or(0.0, |w| f32::from(u8::from(p.z < w)));
        let beach = match self.water_level {
            Some(w) if on_field && self.beach_height > 0.0 => {
                let above = p.z - w;
                let near = smoothstep((above + 0.5) / 0.5) * (1.0 - smoothstep(above / self.beach_height));
                let gentle = 1.0 - smoothstep((slope - 0.1) / 0.15);
                near * gentle
            }
            _ => 0.0,
        };
        Attributes {
            element,
            cave: f32::from(u8::from(in_cave)),
            under_water,
            altitude: p.z,
            snow: if under_water > 0.0 { 0.0 } else { snow },
            snow_depth,
            beach,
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
            _ => {
                // Above everything that stands on the ground, under any floating island: the
                // camera then lands on the ground, not on an island's top.
                let margin = self.slope.abs() * 10.0 + 10.0;
                let low = Vec3::new(0.0, 0.0, self.top_ground + margin);
                if self.islands.is_none() || self.distance(low) > 0.0 {
                    low
                } else {
                    Vec3::new(0.0, 0.0, self.top + margin)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests;
