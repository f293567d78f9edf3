//! Where one generator's instances go: Poisson-disk points on the terrain field, gated by
//! noise patches and by masks (slope, altitude, water, snow, beach, surface kind, camera
//! clearance, nearness to another generator), each with its own variant, size and pose.
//!
//! Everything here is a function of the seed, the preset and the terrain field: never of the
//! output resolution or the terrain mesh, so the same seed gives the same instances at any
//! resolution. Culling and level of detail (`cull.rs`) are decided afterwards.

use fastnoise_lite::{FastNoiseLite, FractalType, NoiseType};
use glam::{Quat, Vec2, Vec3};
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};
use strata_plants::PlantGenerator;
use strata_scatter::{TILE_FACTOR, poisson_disk};
use strata_sdf::{Attributes, Element, TerrainSdf};
use strata_usd::StageCamera;

use crate::catalogue;

/// The kind of surface a generator grows on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Surface {
    /// Open ground: the height field (not rocks, not cave floors).
    Ground,
    /// Rock on the terrain: Voronoi rocks and wind-eroded rock masses.
    Rock,
    /// The floor of the caves, under the cave's roof.
    CaveFloor,
}

/// One generator's placement in a preset (`[scatter.generators.<name>]`), plus the
/// generator's own parameters to change (`shape`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, try_from = "RawPlacement")]
#[params(rules = Self::rules_and_shape, no_default)]
pub struct Placement {
    /// The generator's name (`strata params` lists them).
    #[param(skip)]
    pub generator: String,
    /// Poisson-disk spacing: no two instances closer, m
    #[param(range = 0.05..=1000.0, unit = "m")]
    pub min_distance: f64,
    /// fraction of Poisson-disk points kept before masks
    #[param(range = 0.0..=1.0)]
    pub keep_fraction: f64,
    /// distinct shapes (prototypes) drawn from
    #[param(range = 1..=64)]
    pub variants: i64,
    /// smallest scale of the generator's asset
    #[param(range = 0.01..=100.0)]
    pub scale_min: f64,
    /// largest scale (log-uniform between)
    #[param(range = 0.01..=100.0)]
    pub scale_max: f64,
    /// sunk into the ground by this times the scale, m
    #[param(range = 0.0..=0.9, unit = "m")]
    pub sink: f64,
    /// floating: lowest height above the ground, m
    ///
    /// Height above the ground floating instances (jellyfish, fish) are lifted to, drawn
    /// between these, m; under water, never above the surface.
    #[param(range = 0.0..=1000.0, unit = "m")]
    pub float_min: f64,
    /// floating: highest height above the ground, m
    #[param(range = 0.0..=1000.0, unit = "m")]
    pub float_max: f64,
    /// largest random tilt, degrees
    #[param(range = 0.0..=90.0, unit = "deg")]
    pub max_tilt_deg: f64,
    /// 0 stands upright, 1 along the ground's normal
    #[param(range = 0.0..=1.0)]
    pub align: f64,
    /// none farther from every camera, m
    #[param(range = 1.0..=100_000.0, unit = "m")]
    pub max_distance: f64,
    /// kept this far outside the view (shadows), m
    #[param(range = 0.0..=1000.0, unit = "m")]
    pub cull_margin: f64,
    /// none within this of a camera, m (xy)
    #[param(range = 0.0..=100.0)]
    pub camera_clearance: f64,
    /// feature size of the noise that clusters them, m
    #[param(range = 0.5..=10_000.0, unit = "m")]
    pub patch_size: f64,
    /// share of the ground in patches (1: everywhere)
    #[param(range = 0.0..=1.0)]
    pub patch_cover: f64,
    /// feature size of the noise that picks the variant (0: random), m
    ///
    /// Feature size of the noise that picks the variant (0: each instance's own draw), m:
    /// neighbours share a variant, so a grass's dry and green tufts come in clumps.
    #[param(range = 0.0..=10_000.0, unit = "m")]
    pub variant_patch_size: f64,
    /// none on flatter ground, degrees
    #[param(range = 0.0..=90.0, unit = "deg")]
    pub slope_min_deg: f64,
    /// none on steeper ground, degrees
    #[param(range = 0.0..=90.0, unit = "deg")]
    pub slope_max_deg: f64,
    /// none lower, m
    #[param(range = -1.0e5..=1.0e5, unit = "m")]
    pub altitude_min: f64,
    /// none higher (a tree line), m
    #[param(range = -1.0e5..=1.0e5, unit = "m")]
    pub altitude_max: f64,
    /// none closer above the water level, m
    #[param(range = -1.0e5..=1.0e5, unit = "m")]
    pub above_water_min: f64,
    /// none farther above the water level, m
    #[param(range = -1.0e5..=1.0e5, unit = "m")]
    pub above_water_max: f64,
    /// none where the snow cover is less
    #[param(range = 0.0..=1.0)]
    pub snow_min: f64,
    /// none where the snow cover is more
    #[param(range = 0.0..=1.0)]
    pub snow_max: f64,
    /// none where the beach attribute is more
    #[param(range = 0.0..=1.0)]
    pub beach_max: f64,
    #[param(skip)]
    pub surface: Surface,
    /// Only near instances of this other entry (litter under trees), within `near_radius`.
    #[param(skip)]
    pub near: Option<String>,
    /// with `near`: within this of one of those, m
    #[param(range = 0.1..=1000.0, unit = "m")]
    pub near_radius: f64,
    /// the far detail below this many pixels tall
    #[param(range = 0.0..=100_000.0)]
    pub far_pixels: f64,
    /// The generator's parameters to change from its defaults.
    #[param(skip)]
    pub shape: toml::Table,
    /// A library material family for every part instead of the generator's own (boulders of
    /// sandstone in a desert).
    #[param(skip)]
    pub material: Option<String>,
}

/// `Placement` as written, with defaults; resolved and checked into a [`Placement`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlacement {
    generator: String,
    min_distance: f64,
    #[serde(default = "one")]
    keep_fraction: f64,
    #[serde(default = "four")]
    variants: i64,
    #[serde(default = "one")]
    scale_min: f64,
    #[serde(default = "one")]
    scale_max: f64,
    #[serde(default = "default_sink")]
    sink: f64,
    #[serde(default)]
    float_min: f64,
    #[serde(default)]
    float_max: f64,
    #[serde(default)]
    max_tilt_deg: f64,
    #[serde(default)]
    align: f64,
    #[serde(default = "default_max_distance")]
    max_distance: f64,
    #[serde(default = "default_cull_margin")]
    cull_margin: f64,
    #[serde(default = "default_clearance")]
    camera_clearance: f64,
    #[serde(default = "default_patch_size")]
    patch_size: f64,
    #[serde(default = "one")]
    patch_cover: f64,
    #[serde(default)]
    variant_patch_size: f64,
    #[serde(default)]
    slope_min_deg: f64,
    #[serde(default = "default_slope_max")]
    slope_max_deg: f64,
    #[serde(default = "low")]
    altitude_min: f64,
    #[serde(default = "high")]
    altitude_max: f64,
    #[serde(default = "low")]
    above_water_min: f64,
    #[serde(default = "high")]
    above_water_max: f64,
    #[serde(default)]
    snow_min: f64,
    #[serde(default = "one")]
    snow_max: f64,
    #[serde(default = "one")]
    beach_max: f64,
    #[serde(default = "default_surface")]
    surface: Surface,
    #[serde(default)]
    near: Option<String>,
    #[serde(default = "default_near_radius")]
    near_radius: f64,
    #[serde(default = "default_far_pixels")]
    far_pixels: f64,
    #[serde(default)]
    shape: toml::Table,
    #[serde(default)]
    material: Option<String>,
}

fn one() -> f64 {
    1.0
}
fn four() -> i64 {
    4
}
fn default_sink() -> f64 {
    0.02
}
fn default_max_distance() -> f64 {
    1500.0
}
fn default_cull_margin() -> f64 {
    2.0
}
fn default_clearance() -> f64 {
    1.0
}
fn default_patch_size() -> f64 {
    30.0
}
fn default_slope_max() -> f64 {
    90.0
}
fn low() -> f64 {
    -1.0e5
}
fn high() -> f64 {
    1.0e5
}
fn default_surface() -> Surface {
    Surface::Ground
}
fn default_near_radius() -> f64 {
    6.0
}
fn default_far_pixels() -> f64 {
    150.0
}

impl TryFrom<RawPlacement> for Placement {
    type Error = String;

    fn try_from(r: RawPlacement) -> Result<Placement, String> {
        // The generator must exist and take the overrides; ranges are checked by `visit`.
        catalogue::find(&r.generator)?.with_overrides(&r.shape).map_err(|e| format!("shape.{e}"))?;
        if let Some(family) = &r.material {
            strata_materials::find(family).map_err(|e| format!("material: {e}"))?;
        }
        Ok(Placement {
            generator: r.generator,
            min_distance: r.min_distance,
            keep_fraction: r.keep_fraction,
            variants: r.variants,
            scale_min: r.scale_min,
            scale_max: r.scale_max,
            sink: r.sink,
            float_min: r.float_min,
            float_max: r.float_max,
            max_tilt_deg: r.max_tilt_deg,
            align: r.align,
            max_distance: r.max_distance,
            cull_margin: r.cull_margin,
            camera_clearance: r.camera_clearance,
            patch_size: r.patch_size,
            patch_cover: r.patch_cover,
            variant_patch_size: r.variant_patch_size,
            slope_min_deg: r.slope_min_deg,
            slope_max_deg: r.slope_max_deg,
            altitude_min: r.altitude_min,
            altitude_max: r.altitude_max,
            above_water_min: r.above_water_min,
            above_water_max: r.above_water_max,
            snow_min: r.snow_min,
            snow_max: r.snow_max,
            beach_max: r.beach_max,
            surface: r.surface,
            near: r.near,
            near_radius: r.near_radius,
            far_pixels: r.far_pixels,
            shape: r.shape,
            material: r.material,
        })
    }
}

impl Placement {
    /// The generator with this placement's parameter changes.
    pub fn generator(&self) -> Box<dyn PlantGenerator> {
        catalogue::find(&self.generator)
            .and_then(|g| g.with_overrides(&self.shape))
            .expect("checked when the preset was read")
    }

    /// The rules across fields, then the generator's own parameters (known by its name only).
    fn rules_and_shape(&self, v: &mut dyn Visitor) {
        v.rule("scale_max", self.scale_min <= self.scale_max, "scale_min <= scale_max");
        v.rule("float_max", self.float_min <= self.float_max, "float_min <= float_max");
        v.rule("slope_max_deg", self.slope_min_deg <= self.slope_max_deg, "slope_min_deg <= slope_max_deg");
        v.rule("altitude_max", self.altitude_min <= self.altitude_max, "altitude_min <= altitude_max");
        v.rule("above_water_max", self.above_water_min <= self.above_water_max, "above_water_min <= above_water_max");
        v.section("shape", self.generator().params());
    }
}

/// One placed instance: its stable id (the Poisson sample's), variant, pose and size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placed {
    pub id: i64,
    pub variant: u32,
    pub position: Vec3,
    pub orientation: Quat,
    pub scale: f32,
}

/// The scene's cameras: where they stand (for each generator's reach and clearance) and what
/// they look at (only chunks of ground that a frustum could see are sampled).
pub struct Eyes<'a> {
    pub points: &'a [Vec3],
    /// Frusta to sample within; empty samples all ground within reach.
    pub cameras: &'a [StageCamera],
}

/// Chunks are this many Poisson tiles wide (and at least 32 m), so that the tiles sampled
/// around a chunk cost little next to the chunk itself. Samples do not depend on it.
const CHUNK_TILES: f32 = 16.0;

/// Places one generator's instances around the cameras, in id order. `near` holds the
/// positions of the entry named by `p.near` (already placed), if any.
pub fn place(p: &Placement, seed: Seed, field: &TerrainSdf, eyes: &Eyes, near: Option<&[Vec3]>) -> Vec<Placed> {
    let reach = p.max_distance as f32;
    let Some((lo, hi)) = eyes.points.iter().map(|e| e.truncate()).fold(None, |b: Option<(Vec2, Vec2)>, e| {
        let (l, h) = b.unwrap_or((e, e));
        Some((l.min(e), h.max(e)))
    }) else {
        return Vec::new();
    };
    let (lo, hi) = (lo - Vec2::splat(reach), hi + Vec2::splat(reach));
    let patches = patch_noise(seed.child("patches"), p.patch_size as f32);
    let variant_patches =
        (p.variant_patch_size > 0.0).then(|| patch_noise(seed.child("variant_patches"), p.variant_patch_size as f32));
    let noise = Noise { patches: &patches, variants: variant_patches.as_ref() };
    let near_grid = near.map(|points| NearGrid::new(points, p.near_radius as f32));
    let chunk = (CHUNK_TILES * TILE_FACTOR * p.min_distance as f32).max(32.0);
    // Chunks in a fixed order, each independent; the sampler's tiles make the samples the
    // same whatever the chunking, and the reduction keeps id order.
    let nx = ((hi.x - lo.x) / chunk).ceil().max(1.0) as usize;
    let ny = ((hi.y - lo.y) / chunk).ceil().max(1.0) as usize;
    let chunks: Vec<(Vec2, Vec2)> = (0..ny)
        .flat_map(|j| (0..nx).map(move |i| (i, j)))
        .map(|(i, j)| {
            let a = lo + Vec2::new(i as f32, j as f32) * chunk;
            (a, (a + Vec2::splat(chunk)).min(hi))
        })
        .filter(|&(a, b)| {
            let within_reach = eyes.points.iter().any(|e| e.truncate().clamp(a, b).distance(e.truncate()) <= reach);
            within_reach && (eyes.cameras.is_empty() || in_some_frustum(eyes.cameras, field, a, b, p))
        })
        .collect();
    let mut out: Vec<Placed> = chunks
        .par_iter()
        .flat_map_iter(|&(a, b)| {
            // A sample on a shared edge comes from both chunks, with one id: deduplicated below.
            poisson_disk(seed, p.min_distance as f32, a, b)
                .into_iter()
                .filter_map(|s| settle(p, s, field, eyes, &noise, near_grid.as_ref()))
                .collect::<Vec<_>>()
        })
        .collect();
    out.sort_by_key(|b| b.id);
    out.dedup_by_key(|b| b.id);
    out
}

/// Whether any camera's frustum, grown by the chunk's half-diagonal and a margin for tall
/// instances and their shadows, can hold a point of the ground over the chunk `a..b`. The
/// ground there lies within the field's slope bound of its height at the centre (or up on a
/// rock mass, or down on a cave floor); that column is tested at steps of the margin.
fn in_some_frustum(cameras: &[StageCamera], field: &TerrainSdf, a: Vec2, b: Vec2, p: &Placement) -> bool {
    let centre = 0.5 * (a + b);
    let half = 0.5 * (b - a).length();
    let h = field.height(centre.x, centre.y);
    let spread = (field.lipschitz() + 1.0) * half;
    let mut z_lo = h - spread;
    let mut z_hi = h + spread;
    match p.surface {
        Surface::Ground => {}
        Surface::Rock => z_hi = z_hi.max(field.top_ground()),
        Surface::CaveFloor => z_lo = z_lo.min(field.camera_anchor().z - 200.0),
    }
    let margin = f64::from(half) + 50.0 + p.cull_margin;
    let steps = ((z_hi - z_lo) / half.max(1.0)).ceil().clamp(1.0, 64.0) as usize;
    (0..=steps).any(|k| {
        let z = z_lo + (z_hi - z_lo) * k as f32 / steps as f32;
        let point = Vec3::new(centre.x, centre.y, z).as_dvec3();
        cameras.iter().any(|c| c.sees(point, margin))
    })
}

/// The noise fields of one entry: its patches, and the one that picks variants, if any.
struct Noise<'a> {
    patches: &'a FastNoiseLite,
    variants: Option<&'a FastNoiseLite>,
}

impl Noise<'_> {
    /// The variant at `xy`: the noise's level cut into `variants` bands (stretched, since
    /// fBm rarely nears its extremes), or the instance's own draw `own`.
    fn variant(&self, xy: Vec2, variants: u32, own: u32) -> u32 {
        self.variants.map_or(own, |n| {
            let level = (0.5 + 0.8 * n.get_noise_2d(xy.x, xy.y)).clamp(0.0, 0.999);
            (level * variants as f32) as u32
        })
    }
}

/// The sample's instance if every mask lets it stand there.
fn settle(
    p: &Placement,
    s: strata_scatter::Sample,
    field: &TerrainSdf,
    eyes: &Eyes,
    noise: &Noise,
    near: Option<&NearGrid>,
) -> Option<Placed> {
    let mut rng = s.seed.rng();
    // Draw everything first, in a fixed order, so that no mask changes another's draws.
    let keep: f64 = rng.random();
    let gate: f32 = rng.random();
    let variants = p.variants.max(1) as u32;
    let variant = noise.variant(s.position, variants, rng.random_range(0..variants));
    let scale = (p.scale_min * libm::pow(p.scale_max / p.scale_min, rng.random::<f64>())) as f32;
    let spin = rng.random::<f32>() * std::f32::consts::TAU;
    let tilt_axis = Vec3::new(rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5, 0.0).normalize_or(Vec3::X);
    let tilt = (p.max_tilt_deg as f32).to_radians() * rng.random::<f32>();
    let float = p.float_min + (p.float_max - p.float_min) * rng.random::<f64>();

    if keep >= p.keep_fraction {
        return None;
    }
    let xy = s.position;
    if p.patch_cover < 1.0 {
        // Noise in -1..1 mapped to a share of the ground; a soft edge, dithered by `gate`.
        let n = 0.5 * (noise.patches.get_noise_2d(xy.x, xy.y) + 1.0);
        let edge = 0.08;
        let inside = ((p.patch_cover as f32 + edge - n) / (2.0 * edge)).clamp(0.0, 1.0);
        if gate >= inside {
            return None;
        }
    }
    let reach = p.max_distance as f32;
    let clear = p.camera_clearance as f32;
    let flat_distance = |e: &Vec3| e.truncate().distance(xy);
    if eyes.points.iter().any(|e| flat_distance(e) < clear) || !eyes.points.iter().any(|e| flat_distance(e) <= reach) {
        return None;
    }
    if let Some(grid) = near
        && !grid.any_within(xy)
    {
        return None;
    }
    let (ground, a) = surface_point(p.surface, field, xy)?;
    let normal = field_normal(field, ground);
    // The terrain mesh carries the field's detail; stand where it is, at full detail (the
    // camera's near ground, where a float would show), held near the cameras as the mesh is.
    let ground = ground
        + normal
            * field.detail().map_or(0.0, |d| {
                let distance = eyes.points.iter().map(|e| e.distance(ground)).fold(f32::INFINITY, f32::min);
                d.offset_seen_from(ground, normal, 0.0, distance)
            });
    let slope = libm::acosf(normal.z.clamp(-1.0, 1.0)).to_degrees();
    if slope < p.slope_min_deg as f32 || slope > p.slope_max_deg as f32 {
        return None;
    }
    let z = f64::from(ground.z);
    if z < p.altitude_min || z > p.altitude_max {
        return None;
    }
    if let Some(w) = field.water_level() {
        let above = z - f64::from(w);
        if above < p.above_water_min || above > p.above_water_max {
            return None;
        }
    } else if p.above_water_max < 1.0e5 {
        // A generator that lives by the water has none to live by.
        return None;
    }
    if a.under_water > 0.0 && p.above_water_min >= 0.0 {
        return None;
    }
    let snow = f64::from(a.snow);
    if snow < p.snow_min || snow > p.snow_max || f64::from(a.beach) > p.beach_max {
        return None;
    }
    let up = Vec3::Z.lerp(normal, p.align as f32).normalize_or(Vec3::Z);
    let stand = Quat::from_rotation_arc(Vec3::Z, up);
    let orientation = (stand * Quat::from_axis_angle(tilt_axis, tilt) * Quat::from_rotation_z(spin)).normalize();
    let mut position = ground - up * (p.sink as f32 * scale);
    if float > 0.0 {
        // Under water, a floating instance stays a body's size below the surface.
        let ceiling = field.water_level().filter(|&w| w > ground.z).map_or(f32::INFINITY, |w| w - ground.z - scale);
        position.z += (float as f32).min(ceiling.max(0.0));
    }
    Some(Placed { id: s.id, variant, position, orientation, scale })
}

/// The point of the chosen kind of surface at `xy`, if there is one, with its attributes
/// (evaluated once: they decide the kind and then the masks).
fn surface_point(surface: Surface, field: &TerrainSdf, xy: Vec2) -> Option<(Vec3, Attributes)> {
    let on_height_field = |z: f32| {
        let p = Vec3::new(xy.x, xy.y, z);
        // The height field is the surface here only if no 3D element covers or carves it.
        (field.distance(p).abs() < 0.02).then_some(p)
    };
    let (p, kinds): (Vec3, &[Element]) = match surface {
        Surface::Ground => (
            on_height_field(field.height(xy.x, xy.y))?,
            &[Element::Ground, Element::Mountains, Element::Dunes, Element::Landscape],
        ),
        // Rock surfaces: the Voronoi rocks on the height field, or the top of an eroded
        // mass, found by tracing down from above everything that stands on the ground.
        Surface::Rock => (
            field.floor_below(Vec3::new(xy.x, xy.y, field.top_ground() + 10.0)).ok()?.0,
            &[Element::Rocks, Element::ErodedRocks],
        ),
        Surface::CaveFloor => {
            let start = Vec3::new(xy.x, xy.y, field.camera_anchor().z);
            if field.distance(start) <= 0.0 {
                return None;
            }
            (field.floor_below(start).ok()?.0, &[Element::Cave])
        }
    };
    let a = field.attributes(p);
    kinds.contains(&a.element).then_some((p, a))
}

/// The field's outward unit normal at `p` (central differences of the distance bound).
fn field_normal(field: &TerrainSdf, p: Vec3) -> Vec3 {
    let e = 0.05;
    let d = |o: Vec3| field.distance(p + o) - field.distance(p - o);
    Vec3::new(d(Vec3::X * e), d(Vec3::Y * e), d(Vec3::Z * e)).normalize_or(Vec3::Z)
}

fn patch_noise(seed: Seed, size: f32) -> FastNoiseLite {
    let mut n = FastNoiseLite::with_seed(seed.0 as i32);
    n.set_noise_type(Some(NoiseType::OpenSimplex2));
    n.set_fractal_type(Some(FractalType::FBm));
    n.set_fractal_octaves(Some(3));
    n.set_frequency(Some(1.0 / size));
    n
}

/// Buckets of points for "is any within r" queries.
struct NearGrid {
    cell: f32,
    cells: std::collections::BTreeMap<(i32, i32), Vec<Vec2>>,
}

impl NearGrid {
    fn new(points: &[Vec3], radius: f32) -> NearGrid {
        let mut cells: std::collections::BTreeMap<(i32, i32), Vec<Vec2>> = Default::default();
        for p in points {
            let k = ((p.x / radius).floor() as i32, (p.y / radius).floor() as i32);
            cells.entry(k).or_default().push(p.truncate());
        }
        NearGrid { cell: radius, cells }
    }

    fn any_within(&self, q: Vec2) -> bool {
        let (cx, cy) = ((q.x / self.cell).floor() as i32, (q.y / self.cell).floor() as i32);
        (cx - 1..=cx + 1).any(|x| {
            (cy - 1..=cy + 1)
                .any(|y| self.cells.get(&(x, y)).is_some_and(|ps| ps.iter().any(|p| p.distance(q) <= self.cell)))
        })
    }
}
