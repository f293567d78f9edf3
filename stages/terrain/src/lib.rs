//! The terrain stage: meshes the terrain field over the ground the cameras see, with cells
//! sized from the camera's pixel footprint, and writes `layers/terrain.usdc`.
//!
//! A placeholder: a uniform height grid. The SDF element library and spherical marching cubes
//! replace it; the stage contract (reads cameras, writes one layer) stays.

use glam::{DVec3, Vec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor};
use strata_mesh::{TriMesh, grid_from_heights, grid_point};
use strata_pipeline::{Stage, StageContext, StageError, StageReport, provenance};
use strata_sdf::{HeightField, TerrainShape};
use strata_usd::{PreviewMaterial, StageCamera, Value};

pub const TERRAIN_PATH: &str = "/World/Terrain";
pub const GROUND_PATH: &str = "/World/Terrain/Ground";
const LOOK_PATH: &str = "/World/Looks/TerrainGround";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainParams {
    pub shape: TerrainShape,
    pub mesh: MeshParams,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshParams {
    /// Ground farther than this from every camera is left out.
    pub view_distance: f64,
    /// Grid cell size in pixels, at the median distance of the ground in view.
    pub pixels_per_cell: f64,
    pub max_triangles: i64,
    /// Extra ground around the visible footprint, for shadows and reflections.
    pub margin: f64,
}

impl Params for TerrainParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.section("shape", &self.shape);
        v.section("mesh", &self.mesh);
    }
}

impl Params for MeshParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number(
            "view_distance",
            self.view_distance,
            10.0..=100_000.0,
            "ground farther from the camera is left out, m",
        );
        v.number(
            "pixels_per_cell",
            self.pixels_per_cell,
            0.25..=256.0,
            "grid cell size in pixels at the median view distance",
        );
        v.integer("max_triangles", self.max_triangles, 2..=50_000_000, "upper bound on terrain triangles");
        v.number("margin", self.margin, 0.0..=10_000.0, "ground kept around the visible footprint, m");
    }
}

/// Ground colours for the vertex-colour primvar: grass on the flat, earth on slopes.
const GRASS: Vec3 = Vec3::new(0.16, 0.22, 0.07);
const EARTH: Vec3 = Vec3::new(0.24, 0.18, 0.12);

pub struct TerrainStage {
    pub params: TerrainParams,
}

#[derive(Serialize)]
pub struct TerrainInputs {
    params: TerrainParams,
    /// What the stage reads of each camera: it meshes for these views.
    cameras: Vec<Vec<f64>>,
    resolution: (u32, u32),
    #[serde(skip)]
    views: Vec<StageCamera>,
}

impl Stage for TerrainStage {
    type Inputs = TerrainInputs;

    fn name(&self) -> &'static str {
        "terrain"
    }

    fn version(&self) -> u32 {
        1
    }

    fn gather(&self, ctx: &StageContext) -> Result<TerrainInputs, StageError> {
        let stage = ctx.composed()?;
        let views = stage.cameras().map_err(|e| ctx.error(e))?;
        if views.is_empty() {
            return Err(ctx.error("the stage below has no camera to mesh for"));
        }
        let resolution =
            stage.render_resolution().map_err(|e| ctx.error(e))?.map_or((1920, 1080), |r| (r.width, r.height));
        Ok(TerrainInputs {
            params: self.params.clone(),
            cameras: views.iter().map(StageCamera::fingerprint).collect(),
            resolution,
            views,
        })
    }

    fn run(&self, inputs: TerrainInputs, ctx: &mut StageContext) -> Result<StageReport, StageError> {
        let p = &inputs.params;
        let field = HeightField::for_scene(&p.shape, ctx.scene_seed());
        let plan = plan_grid(&field, &inputs.views, inputs.resolution.0, &p.mesh);
        let progress = ctx.progress(u64::from(plan.cells.1) + 1);
        // Rows in parallel, each computed whole, collected in order: any thread count gives
        // the same heights.
        let field = &field;
        let heights: Vec<f32> = (0..=plan.cells.1)
            .into_par_iter()
            .flat_map_iter(|j| {
                progress.inc(1);
                (0..=plan.cells.0).map(move |i| {
                    let (x, y) = grid_point(plan.origin, plan.size, plan.cells, i, j);
                    field.height(x, y)
                })
            })
            .collect();
        progress.finish();
        let mut mesh = grid_from_heights(plan.origin, plan.size, plan.cells, &heights);
        mesh.compute_normals();
        colour_by_slope(&mut mesh);

        let w = ctx.layer_writer()?;
        let usd = |e| ctx.error(e);
        w.define("/World", "Xform", None).map_err(usd)?;
        w.define(TERRAIN_PATH, "Xform", Some("component")).map_err(usd)?;
        w.semantic_label(TERRAIN_PATH, "terrain").map_err(usd)?;
        provenance(&w, TERRAIN_PATH, "height_field", self.version(), ctx.seed(), p).map_err(usd)?;
        w.mesh(GROUND_PATH, &mesh).map_err(usd)?;
        w.define("/World/Looks", "Scope", None).map_err(usd)?;
        let look = PreviewMaterial {
            diffuse: GRASS,
            roughness: 0.95,
            metallic: 0.0,
            color_primvar: Some("displayColor".into()),
        };
        w.preview_material(LOOK_PATH, &look).map_err(usd)?;
        let family = [
            ("strata:material:family".to_owned(), Value::Token("terrainGround".into())),
            ("strata:material:seed".to_owned(), Value::UInt64(ctx.seed().child("ground_material").0)),
            ("strata:material:params:grassColor".to_owned(), Value::Color3(GRASS)),
            ("strata:material:params:earthColor".to_owned(), Value::Color3(EARTH)),
        ];
        w.apply_api(LOOK_PATH, "StrataMaterialAPI", &family, &[]).map_err(usd)?;
        w.bind_material(GROUND_PATH, LOOK_PATH).map_err(usd)?;
        w.save().map_err(usd)?;
        Ok(StageReport::default()
            .with("triangles", mesh.triangle_count())
            .with("cell_size", plan.cell_size)
            .with("extent", vec![plan.size.0, plan.size.1]))
    }
}

struct GridPlan {
    origin: (f32, f32),
    size: (f32, f32),
    cells: (u32, u32),
    cell_size: f32,
}

/// The ground footprint of the views (where rays through the image hit the ground, or the
/// view distance where they do not), and the cell size that gives the asked pixels per cell
/// at the footprint's median distance, coarsened if it would exceed the triangle budget.
fn plan_grid(field: &HeightField, views: &[StageCamera], width_px: u32, mesh: &MeshParams) -> GridPlan {
    const RAYS: usize = 17;
    let reach = mesh.view_distance;
    let mut points = Vec::new();
    let mut distances = Vec::new();
    let mut pixel_angle = f64::INFINITY;
    for cam in views {
        let origin = cam.position();
        points.push(origin);
        pixel_angle = pixel_angle.min(cam.horizontal_fov() / width_px as f64);
        let rays: Vec<DVec3> = (0..RAYS * RAYS)
            .map(|k| {
                let u = -1.0 + 2.0 * (k % RAYS) as f64 / (RAYS - 1) as f64;
                let v = -1.0 + 2.0 * (k / RAYS) as f64 / (RAYS - 1) as f64;
                cam.ray(u, v)
            })
            .collect();
        let hits: Vec<Option<f32>> = rays
            .par_iter()
            .map(|dir| field.trace(origin.as_vec3(), dir.as_vec3(), reach as f32).ok().flatten())
            .collect();
        for (dir, hit) in rays.iter().zip(hits) {
            let t = hit.map_or(reach, f64::from);
            if hit.is_some() {
                distances.push(t);
            }
            points.push(origin + *dir * t);
        }
    }
    let lo = points.iter().fold(DVec3::INFINITY, |a, p| a.min(*p)) - DVec3::splat(mesh.margin);
    let hi = points.iter().fold(DVec3::NEG_INFINITY, |a, p| a.max(*p)) + DVec3::splat(mesh.margin);
    distances.sort_by(f64::total_cmp);
    let median = distances.get(distances.len() / 2).copied().unwrap_or(reach);
    let (sx, sy) = (hi.x - lo.x, hi.y - lo.y);
    let by_footprint = mesh.pixels_per_cell * pixel_angle * median;
    let by_budget = (2.0 * sx * sy / mesh.max_triangles as f64).sqrt();
    let cell = by_footprint.max(by_budget);
    let cells = ((sx / cell).ceil().max(1.0) as u32, (sy / cell).ceil().max(1.0) as u32);
    GridPlan {
        origin: (lo.x as f32, lo.y as f32),
        size: ((cells.0 as f64 * cell) as f32, (cells.1 as f64 * cell) as f32),
        cells,
        cell_size: cell as f32,
    }
}

fn colour_by_slope(mesh: &mut TriMesh) {
    mesh.colors = mesh.normals.iter().map(|n| EARTH.lerp(GRASS, ((n.z - 0.75) / 0.2).clamp(0.0, 1.0))).collect();
    mesh.attributes.push(("altitude".into(), mesh.positions.iter().map(|p| p.z).collect()));
}
