//! The terrain stage: meshes the terrain field for the cameras it reads from the stage, with
//! spherical marching cubes in view (cells about `pixels_per_cell` pixels wide) and coarse
//! uniform marching cubes around it for shadows and reflections, and writes
//! `layers/terrain.usdc`.

use glam::{DVec3, Vec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor};
use strata_mesh::marching::{UniformGrid, mesh_blocks};
use strata_mesh::refine::{cull_hidden, refine_to_pixels, weld_slivers};
use strata_mesh::spherical::in_view_domain;
use strata_mesh::{Meshed, SphericalSettings, TriMesh, View, spherical_marching_cubes};
use strata_pipeline::looks::{BakeStats, LookOptions, write_look};
use strata_pipeline::{Stage, StageContext, StageError, StageReport, provenance};
use strata_sdf::{Attributes, SurfaceDetail, TerrainSdf, TerrainShape};
use strata_usd::StageCamera;

mod looks;
mod medium;
pub use looks::{REGIONS, TerrainMaterials};
pub use medium::WaterMedium;

pub const TERRAIN_PATH: &str = "/World/Terrain";
pub const GROUND_PATH: &str = "/World/Terrain/Ground";
pub use strata_pipeline::paths::WATER_PATH;
const LOOKS_PATH: &str = "/World/Looks/Terrain";
const WATER_LOOK_PATH: &str = "/World/Looks/TerrainWater";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default, rules = Self::rules)]
pub struct TerrainParams {
    #[param(section)]
    pub shape: TerrainShape,
    #[param(section)]
    pub mesh: MeshParams,
    /// Which family each region shows, and its parameters (`[terrain.materials.<region>]`).
    #[serde(default)]
    #[param(skip)]
    pub materials: TerrainMaterials,
    /// The water as a medium; clear (no volume) when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[param(section)]
    pub medium: Option<WaterMedium>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(rules = Self::rules, no_default)]
pub struct MeshParams {
    /// terrain farther from the camera is left out, m
    ///
    /// Terrain farther than this from every camera is left out (d_max).
    #[param(range = 10.0..=100_000.0, unit = "m")]
    pub view_distance: f64,
    /// finest cell size in pixels in view
    ///
    /// Finest cell size in pixels in view (spherical marching cubes); the budget per pixel
    /// picks the size actually used.
    #[param(range = 0.25..=256.0)]
    pub pixels_per_cell: f64,
    /// radial over lateral cell size in view
    ///
    /// Radial over lateral cell size in view: fewer triangles on grazing ground.
    #[param(range = 1.0..=16.0)]
    pub radial_stretch: f64,
    /// triangle budget per image pixel in view
    ///
    /// Triangle budget of the view's mesh per image pixel: cells are coarsened from
    /// `pixels_per_cell` until the mesh fits it.
    #[param(range = 0.05..=64.0)]
    pub faces_per_pixel: f64,
    /// half-size of the coarse surround, m
    ///
    /// Half-size of the coarse surround kept for shadows and reflections, m.
    #[param(range = 0.0..=100_000.0, unit = "m")]
    pub shadow_distance: f64,
    /// cell size of the coarse surround, m
    #[param(range = 0.1..=1000.0, unit = "m")]
    pub coarse_cell: f64,
    /// continue the ground past the view distance to the horizon
    ///
    /// Continue the open-sky surface past the view distance towards the horizon, in a
    /// coarse ring around the first camera, so no sky shows below the horizon.
    #[serde(default = "default_true")]
    #[param]
    pub horizon: bool,
    /// keep sheets and spikes thinner than a view cell (slower)
    #[serde(default)]
    #[param]
    pub thin_features: bool,
    /// longest visible edge on screen after refinement, px (0: none)
    ///
    /// Longest edge on screen the visible surface is refined to, pixels (hidden faces are
    /// culled first, so the budget buys these); 0 leaves the marching-cubes faces as they are.
    #[serde(default = "default_edge_pixels")]
    #[param(range = 0.0..=64.0)]
    pub edge_pixels: f64,
}

fn default_edge_pixels() -> f64 {
    1.0
}

fn default_true() -> bool {
    true
}

impl TerrainParams {
    fn rules(&self, v: &mut dyn Visitor) {
        if self.medium.is_some() {
            v.rule("medium", self.shape.water.is_some(), "a water medium needs [terrain.shape.water]");
        }
    }
}

impl MeshParams {
    fn rules(&self, v: &mut dyn Visitor) {
        v.rule(
            "coarse_cell",
            self.shadow_distance <= 0.0 || self.shadow_distance / self.coarse_cell <= 512.0,
            "shadow_distance / coarse_cell <= 512",
        );
    }
}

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
        6
    }

    fn gather(&self, ctx: &StageContext) -> Result<TerrainInputs, StageError> {
        let stage = ctx.composed()?;
        // Every frame's view: nothing the walking camera sees may pop between frames.
        let views = ctx.cameras_over_frames(&stage)?;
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
        let field = TerrainSdf::for_scene(&p.shape, ctx.scene_seed());
        // A walking camera's frames meshed as a few widened views (the same pixel size).
        let views: Vec<(View, SphericalSettings)> = strata_pipeline::key_views(&inputs.views)
            .iter()
            .map(|k| view_of(&k.camera, k.resolution(inputs.resolution), &p.mesh))
            .collect();
        // Culling asks every frame's own camera, so nothing a walk sees is lost.
        let sight: Vec<View> = inputs.views.iter().map(|c| view_of(c, inputs.resolution, &p.mesh).0).collect();
        let (mut mesh, report) = mesh_terrain(&field, &views, &sight, &p.mesh).map_err(|e| ctx.error(e))?;
        mesh.compute_normals();
        let attrs: Vec<Attributes> = mesh.positions.par_iter().map(|&q| field.attributes(q)).collect();
        let regions =
            looks::assign(&p.materials, &attrs, &mesh.normals, field.water_level(), ctx.seed().child("materials"))
                .map_err(|e| ctx.error(e))?;
        let (relief, reliefs) = regions.displace(&mut mesh);
        mesh.compute_normals();
        attribute(&field, &attrs, &mut mesh);
        mesh.colors = regions.display_colors(mesh.positions.len());
        // Texture coordinates are the ground plane in metres; each material scales them to
        // its tile.
        mesh.uvs = mesh.positions.iter().map(|q| q.truncate()).collect();
        for (((k, _), w), r) in regions.used.iter().zip(&regions.weights).zip(&reliefs) {
            mesh.attributes.push((weight_primvar(*k), w.clone()));
            if let Some(r) = r {
                mesh.attributes.push((relief_primvar(*k), r.clone()));
            }
        }

        let (layer_file, scene_dir) = (ctx.layer_file().to_owned(), ctx.scene_dir().to_owned());
        let w = ctx.layer_writer()?;
        let usd = |e| ctx.error(e);
        w.define("/World", "Xform", None).map_err(usd)?;
        w.define(TERRAIN_PATH, "Xform", Some("component")).map_err(usd)?;
        w.semantic_label(TERRAIN_PATH, "terrain").map_err(usd)?;
        provenance(&w, TERRAIN_PATH, "terrain_sdf", self.version(), ctx.seed(), p, "terrain").map_err(usd)?;
        w.mesh(GROUND_PATH, &mesh).map_err(usd)?;
        w.define("/World/Looks", "Scope", None).map_err(usd)?;
        w.define(LOOKS_PATH, "Scope", None).map_err(usd)?;
        let mut stats = BakeStats::default();
        let faces = regions.faces(&mesh);
        let mut largest = (0, String::new());
        for (((k, material), faces), r) in regions.used.iter().zip(&faces).zip(&reliefs) {
            let name = REGIONS[*k].0;
            let look = format!("{LOOKS_PATH}/{}", title(name));
            let options = LookOptions {
                weight_primvar: Some(weight_primvar(*k)),
                relief_primvar: r.as_ref().map(|_| relief_primvar(*k)),
                ..LookOptions::default()
            };
            write_look(&scene_dir, &w, &layer_file, &look, material, &options, &mut stats).map_err(|e| ctx.error(e))?;
            if !faces.is_empty() {
                w.material_subset(GROUND_PATH, name, faces, &look).map_err(usd)?;
            }
            if faces.len() > largest.0 {
                largest = (faces.len(), look);
            }
        }
        // Renderers that ignore subsets see the mesh bound to its largest region.
        if !largest.1.is_empty() {
            w.bind_material(GROUND_PATH, &largest.1).map_err(usd)?;
        }
        if let (Some(level), Some((lo, hi))) = (field.water_level(), mesh.bounds()) {
            let mut water = strata_mesh::height_grid((lo.x, lo.y), (hi.x - lo.x, hi.y - lo.y), (8, 8), |_, _| level);
            water.uvs = water.positions.iter().map(|q| q.truncate()).collect();
            let material = p.materials.water(ctx.seed().child("water_material")).map_err(|e| ctx.error(e))?;
            water.colors = vec![material.mean_color(); water.positions.len()];
            w.mesh(WATER_PATH, &water).map_err(usd)?;
            w.semantic_label(WATER_PATH, "water").map_err(usd)?;
            if let Some(medium) = &p.medium {
                w.apply_api(WATER_PATH, strata_usd::tokens::water_medium::API, &medium.attributes(), &[])
                    .map_err(usd)?;
            }
            write_look(&scene_dir, &w, &layer_file, WATER_LOOK_PATH, &material, &LookOptions::default(), &mut stats)
                .map_err(|e| ctx.error(e))?;
            w.bind_material(WATER_PATH, WATER_LOOK_PATH).map_err(usd)?;
        }
        w.save().map_err(usd)?;
        let families: Vec<String> =
            regions.used.iter().map(|(k, m)| format!("{}={}", REGIONS[*k].0, m.family.name)).collect();
        Ok(stats
            .report(report)
            .with("triangles", mesh.triangle_count())
            .with("materials", families)
            .with("relief_max_m", f64::from(relief)))
    }
}

/// The vertex primvar that weighs region `k`.
fn weight_primvar(k: usize) -> String {
    format!("weight_{}", REGIONS[k].0)
}

/// The vertex primvar holding region `k`'s relief, m.
fn relief_primvar(k: usize) -> String {
    format!("relief_{}", REGIONS[k].0)
}

/// `shore` -> `Shore`: a region's material prim name.
fn title(name: &str) -> String {
    let mut c = name.chars();
    c.next().map(|f| f.to_ascii_uppercase().to_string() + c.as_str()).unwrap_or_default()
}

/// The mesher's view of a stage camera at the render resolution.
pub fn view_of(cam: &StageCamera, resolution: (u32, u32), mesh: &MeshParams) -> (View, SphericalSettings) {
    let axis = |v: DVec3| v.normalize().as_vec3();
    let view = View {
        eye: cam.position().as_vec3(),
        forward: cam.forward().as_vec3(),
        right: axis(cam.to_world.x_axis.truncate()),
        up: axis(cam.to_world.y_axis.truncate()),
        hfov: cam.horizontal_fov() as f32,
        vfov: cam.vertical_fov() as f32,
        width_px: resolution.0,
        height_px: resolution.1,
    };
    (view, view_settings(mesh, (cam.near, cam.far)))
}

/// The spherical mesher's settings for a camera with these clipping distances.
pub fn view_settings(mesh: &MeshParams, (near, far): (f64, f64)) -> SphericalSettings {
    SphericalSettings {
        pixels_per_cell: mesh.pixels_per_cell as f32,
        d_min: near.max(0.01) as f32,
        d_max: mesh.view_distance.min(far) as f32,
        radial_stretch: mesh.radial_stretch as f32,
        thin_features: mesh.thin_features,
        ..SphericalSettings::default()
    }
}

/// Fine meshes for every view, then the coarse surround outside all of them. Each view's
/// cells are as fine as its triangle budget per pixel allows, and never finer than
/// `pixels_per_cell`. With `edge_pixels` set, the fine mesh then loses what none of the
/// `sight` cameras can see, is refined to that edge length on screen within the same budget
/// (new vertices projected onto the field) and is displaced by the field's detail.
pub fn mesh_terrain(
    field: &TerrainSdf,
    views: &[(View, SphericalSettings)],
    sight: &[View],
    p: &MeshParams,
) -> Result<(TriMesh, StageReport), String> {
    let f = |q: Vec3| field.distance(q);
    let mut out = TriMesh::default();
    let mut report = StageReport::default();
    let (mut evaluations, mut ppc_used) = (0u64, Vec::new());
    for (view, settings) in views {
        let budget = p.faces_per_pixel * f64::from(view.width_px) * f64::from(view.height_px);
        let finest = settings.pixels_per_cell;
        let mut s = *settings;
        let mut mesh = |s: &SphericalSettings| {
            spherical_marching_cubes(view, s, &f)
                .map(|(m, _)| {
                    evaluations += m.evaluations;
                    m
                })
                .map_err(|e| format!("a camera at {} is {} m inside the terrain", e.point, -e.distance))
        };
        // Triangles fall with a power (about 2) of the cell size: probe cheaply at sixteen
        // times the finest cells, then step to the size that fills the budget, the power
        // measured from the last two meshes once there are two.
        s.pixels_per_cell = 16.0 * finest;
        let mut part = mesh(&s)?;
        let mut last: Option<(f64, f64)> = None;
        for _ in 0..4 {
            let (ppc, tris) = (f64::from(s.pixels_per_cell), part.mesh.triangle_count().max(1) as f64);
            let power = last.map_or(2.0, |(p0, t0)| (libm::log(t0 / tris) / libm::log(ppc / p0)).clamp(1.0, 3.0));
            let over = tris / budget;
            let fitted = ((ppc * libm::pow(over * 1.03, 1.0 / power)) as f32).max(finest);
            if over <= 1.0 && fitted >= 0.9 * s.pixels_per_cell {
                break;
            }
            last = Some((ppc, tris));
            s.pixels_per_cell = fitted;
            part = mesh(&s)?;
        }
        ppc_used.push(f64::from(s.pixels_per_cell));
        append(&mut out, part.mesh);
    }
    let marched = out.triangle_count();
    let (mut culled, mut passes, mut relief) = (0, 0, 0.0f32);
    if p.edge_pixels > 0.0 && !sight.is_empty() {
        culled = cull_hidden(&mut out, sight, 0.02);
        if let Some((first, _)) = views.first() {
            culled += weld_slivers(&mut out, first, 1.0);
        }
        let budget: f64 =
            views.iter().map(|(v, _)| f64::from(v.width_px) * f64::from(v.height_px)).sum::<f64>() * p.faces_per_pixel;
        let key: Vec<View> = views.iter().map(|(v, _)| *v).collect();
        passes =
            refine_to_pixels(&mut out, &key, p.edge_pixels as f32, budget as usize, 8, &|q| onto_surface(field, q));
        if let Some(detail) = field.detail() {
            relief = displace_by_detail(&mut out, detail, &key, p.edge_pixels as f32);
        }
    }
    let fine = out.triangle_count();
    if p.shadow_distance > 0.0 {
        let coarse = coarse_surround(field, views, p);
        evaluations += coarse.evaluations;
        append(&mut out, coarse.mesh);
    }
    let near = out.triangle_count();
    if let (true, Some(first)) = (p.horizon, views.first()) {
        append(&mut out, horizon_ring(field, first));
    }
    report = report
        .with("marched_triangles", marched)
        .with("culled_triangles", culled)
        .with("refine_passes", passes)
        .with("detail_max_m", f64::from(relief))
        .with("fine_triangles", fine)
        .with("coarse_triangles", near - fine)
        .with("horizon_triangles", out.triangle_count() - near)
        .with("pixels_per_cell", ppc_used)
        .with("sdf_evaluations", evaluations);
    Ok((out, report))
}

/// The point of the field's zero set nearest `q`, by one Newton step along the gradient
/// (tetrahedral differences): `q` is a midpoint of a short edge between two surface points.
fn onto_surface(field: &TerrainSdf, q: Vec3) -> Vec3 {
    let d = field.distance(q);
    let e = 0.01f32.max(2.0 * d.abs());
    let taps = [Vec3::new(1.0, -1.0, -1.0), Vec3::new(-1.0, -1.0, 1.0), Vec3::new(-1.0, 1.0, -1.0), Vec3::ONE];
    let g = taps.iter().fold(Vec3::ZERO, |g, &k| g + k * field.distance(q + k * e)) / (4.0 * e);
    let step = g * (d / g.length_squared().max(1e-8));
    // A step longer than the distance bound allows would leave the surface's neighbourhood.
    if step.length() <= 4.0 * d.abs() + 1e-4 { q - step } else { q }
}

/// Moves every vertex along its normal by the field's detail, octaves finer than a few of
/// its edges (or of `edge_px` pixels at its distance, whichever is longer) left out, so that
/// no octave is sampled more coarsely than it varies; held down near the cameras as scatter
/// holds it, and faded out towards the mesh's open edges, which must stay where marching
/// cubes put them (the frame's edge lies a cell inside them). Returns the largest move.
fn displace_by_detail(mesh: &mut TriMesh, detail: &SurfaceDetail, views: &[View], edge_px: f32) -> f32 {
    mesh.compute_normals();
    let (mut sum, mut count) = (vec![0.0f32; mesh.positions.len()], vec![0u32; mesh.positions.len()]);
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let l = mesh.positions[a].distance(mesh.positions[b]);
            for v in [a, b] {
                sum[v] += l;
                count[v] += 1;
            }
        }
    }
    let rings = rings_from_boundary(mesh, BOUNDARY_RINGS);
    let moves: Vec<f32> = (0..mesh.positions.len())
        .into_par_iter()
        .map(|i| {
            let q = mesh.positions[i];
            let distance = views.iter().map(|v| (q - v.eye).length()).fold(f32::INFINITY, f32::min);
            let pixel = views.iter().map(|v| (q - v.eye).length() * v.pixel_angle()).fold(f32::INFINITY, f32::min);
            let spacing = sum[i] / count[i].max(1) as f32;
            let edge = f32::from(rings[i]) / f32::from(BOUNDARY_RINGS);
            let fade = edge * edge * (3.0 - 2.0 * edge);
            fade * detail.offset_seen_from(q, mesh.normals[i], spacing.max(pixel * edge_px), distance)
        })
        .collect();
    for ((p, n), m) in mesh.positions.iter_mut().zip(&mesh.normals).zip(&moves) {
        *p += *n * *m;
    }
    mesh.normals.clear();
    moves.iter().fold(0.0, |a, m| a.max(m.abs()))
}

/// Rings of vertices over which the detail fades in from the mesh's open edges.
const BOUNDARY_RINGS: u8 = 8;

/// Per vertex, how many edges it lies from the nearest open edge, up to `limit`.
fn rings_from_boundary(mesh: &TriMesh, limit: u8) -> Vec<u8> {
    let n = mesh.positions.len();
    let mut ring = vec![limit; n];
    let mut frontier: Vec<u32> = Vec::new();
    for (a, b) in mesh.open_edges() {
        for v in [a, b] {
            if ring[v as usize] != 0 {
                ring[v as usize] = 0;
                frontier.push(v);
            }
        }
    }
    // Neighbours in compressed rows: each triangle's three edges, both ways.
    let mut start = vec![0u32; n + 1];
    for t in &mesh.triangles {
        for &v in t {
            start[v as usize + 1] += 2;
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut next = vec![0u32; start[n] as usize];
    for t in &mesh.triangles {
        for k in 0..3 {
            let (v, a, b) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let at = fill[v as usize] as usize;
            next[at] = a;
            next[at + 1] = b;
            fill[v as usize] += 2;
        }
    }
    for r in 1..limit {
        let mut reached = Vec::new();
        for v in frontier {
            for &w in &next[start[v as usize] as usize..start[v as usize + 1] as usize] {
                if ring[w as usize] > r {
                    ring[w as usize] = r;
                    reached.push(w);
                }
            }
        }
        frontier = reached;
    }
    ring
}

fn append(out: &mut TriMesh, part: TriMesh) {
    let base = out.positions.len() as u32;
    out.positions.extend(part.positions);
    out.triangles.extend(part.triangles.iter().map(|t| t.map(|i| i + base)));
}

/// Uniform marching cubes within `shadow_distance` of any camera (one grid, so surrounds of
/// nearby cameras weld rather than overlap), leaving out every cell that reaches into a
/// view's fine domain (the coarse part is for shadows and reflections, never seen directly).
fn coarse_surround(field: &TerrainSdf, views: &[(View, SphericalSettings)], p: &MeshParams) -> Meshed {
    let Some((first, _)) = views.first() else { return Meshed::default() };
    let (half, cell) = (p.shadow_distance as f32, p.coarse_cell as f32);
    let (lo, hi) = views.iter().fold((first.eye, first.eye), |(lo, hi), (v, _)| (lo.min(v.eye), hi.max(v.eye)));
    let origin = lo - Vec3::splat(half);
    let dims = ((hi - lo + Vec3::splat(2.0 * half)) / cell).ceil().as_uvec3() + 1;
    let grid = UniformGrid { origin, cell, dims: dims.to_array() };
    let block = 8;
    let blocks = grid.blocks_where(block, |centre, side| {
        views.iter().any(|(v, _)| (centre - v.eye).abs().max_element() <= half + side)
    });
    let keep = |c: [u32; 3]| grid.cell_corners(c).iter().all(|&q| views.iter().all(|(v, s)| !in_view_domain(v, s, q)));
    mesh_blocks(&grid, block, &blocks, &|q: Vec3| field.distance(q), &keep).0
}

/// The open-sky surface (the field's height, caves and overhangs left out) from the view
/// distance out to where the ground would hide less than a pixel below the horizon: a polar
/// grid about the camera over the headings it sees, cells a few pixels wide and growing
/// geometrically outwards. It does not weld to the view's mesh; the seam lies at the view
/// distance, where its gap is far below a pixel.
fn horizon_ring(field: &TerrainSdf, (view, settings): &(View, SphericalSettings)) -> TriMesh {
    let alpha = view.pixel_angle();
    let r0 = settings.d_max;
    // The ground drops below the horizon by (camera height / distance) radians.
    let relief = (view.eye.z - field.height(view.eye.x, view.eye.y)).abs() + field.top_ground();
    let r1 = (relief / alpha).clamp(2.0 * r0, 1.0e6);
    let q = 1.05f32;
    let rings = (libm::logf(r1 / r0) / libm::logf(q)).ceil() as u32 + 1;
    let heading = libm::atan2f(view.forward.y, view.forward.x);
    let half = (0.5 * libm::hypotf(view.hfov, view.vfov) + 5f32.to_radians()).min(std::f32::consts::PI);
    let columns = ((2.0 * half) / (2.0 * alpha)).ceil() as u32 + 1;
    let mut mesh = TriMesh::default();
    for k in 0..rings {
        let r = r0 * libm::powf(q, k as f32);
        for i in 0..columns {
            let th = heading - half + 2.0 * half * i as f32 / (columns - 1) as f32;
            let (x, y) = (view.eye.x + r * libm::cosf(th), view.eye.y + r * libm::sinf(th));
            mesh.positions.push(Vec3::new(x, y, field.height(x, y)));
        }
    }
    for k in 0..rings - 1 {
        for i in 0..columns - 1 {
            let at = |i: u32, k: u32| k * columns + i;
            // Outward then counter-clockwise: the faces look up.
            mesh.triangles.push([at(i, k), at(i, k + 1), at(i + 1, k)]);
            mesh.triangles.push([at(i + 1, k), at(i, k + 1), at(i + 1, k + 1)]);
        }
    }
    mesh
}

/// Float primvars from the field's attributes at each vertex.
fn attribute(field: &TerrainSdf, attrs: &[Attributes], mesh: &mut TriMesh) {
    mesh.attributes.push(("altitude".into(), attrs.iter().map(|a| a.altitude).collect()));
    mesh.attributes.push(("element".into(), attrs.iter().map(|a| f32::from(a.element as u8)).collect()));
    mesh.attributes.push(("cave".into(), attrs.iter().map(|a| a.cave).collect()));
    mesh.attributes.push(("underWater".into(), attrs.iter().map(|a| a.under_water).collect()));
    // Snow and beach only where the terrain can have them (all-zero arrays cost writing time).
    if field.has_snow() {
        mesh.attributes.push(("snow".into(), attrs.iter().map(|a| a.snow).collect()));
        mesh.attributes.push(("snowDepth".into(), attrs.iter().map(|a| a.snow_depth).collect()));
    }
    if field.water_level().is_some() {
        mesh.attributes.push(("beach".into(), attrs.iter().map(|a| a.beach).collect()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_core::Seed;
    use strata_sdf::GroundParams;

    fn field() -> TerrainSdf {
        let ground =
            GroundParams { amplitude: 4.0, feature_size: 150.0, octaves: 3, lacunarity: 2.0, gain: 0.5, slope: 0.0 };
        let shape = TerrainShape::ground_only(ground);
        TerrainSdf::for_scene(&shape, Seed(3))
    }

    fn params() -> MeshParams {
        MeshParams {
            view_distance: 120.0,
            pixels_per_cell: 2.0,
            radial_stretch: 4.0,
            faces_per_pixel: 1.0,
            shadow_distance: 60.0,
            coarse_cell: 4.0,
            horizon: false,
            thin_features: false,
            edge_pixels: 0.0,
        }
    }

    fn view_from(field: &TerrainSdf, x: f32, width_px: u32) -> (View, SphericalSettings) {
        let eye = Vec3::new(x, 0.0, field.height(x, 0.0) + 2.0);
        let forward = Vec3::new(0.98, 0.0, -0.2).normalize();
        let right = forward.cross(Vec3::Z).normalize();
        let (hfov, height_px) = (1.0f32, width_px * 9 / 16);
        let vfov = 2.0 * ((0.5 * hfov).tan() * height_px as f32 / width_px as f32).atan();
        let view = View { eye, forward, right, up: right.cross(forward), hfov, vfov, width_px, height_px };
        (view, view_settings(&params(), (0.05, 1000.0)))
    }

    #[test]
    fn the_coarse_surround_reaches_every_camera() {
        let field = field();
        let views = [view_from(&field, 0.0, 64), view_from(&field, 500.0, 64)];
        let (mesh, _) = mesh_terrain(&field, &views, &[], &params()).unwrap();
        mesh.check().unwrap();
        for (v, _) in &views {
            // Ground behind the camera is outside its view, so only the surround covers it.
            let behind = v.eye - Vec3::X * 30.0;
            let covered = mesh.positions.iter().any(|p| (p.truncate() - behind.truncate()).length() < 6.0);
            assert!(covered, "no surround behind the camera at {}", v.eye);
        }
    }

    #[test]
    fn the_horizon_ring_continues_the_ground_past_the_view() {
        let field = field();
        let views = [view_from(&field, 0.0, 64)];
        let p = MeshParams { shadow_distance: 0.0, horizon: true, ..params() };
        let (mesh, report) = mesh_terrain(&field, &views, &[], &p).unwrap();
        mesh.check().unwrap();
        assert!(report.0["horizon_triangles"].as_u64().unwrap() > 0);
        let eye = views[0].0.eye;
        let far = mesh.positions.iter().map(|q| (q.truncate() - eye.truncate()).length()).fold(0.0, f32::max);
        // Ground 2 m below the eye hides less than a pixel below the horizon from here on.
        let pixel = views[0].0.pixel_angle();
        assert!(far * pixel > 2.0, "the ground stops {far} m out");
        // The ring lies on the surface, past the view distance, and faces the sky.
        let mut ring = horizon_ring(&field, &views[0]);
        ring.compute_normals();
        for (q, n) in ring.positions.iter().zip(&ring.normals) {
            assert!((q.truncate() - eye.truncate()).length() >= 0.999 * p.view_distance as f32);
            assert!((q.z - field.height(q.x, q.y)).abs() < 1e-3 && n.z > 0.0, "{q} {n}");
        }
    }

    #[test]
    fn culled_refined_and_detailed_meshes_are_the_same_at_any_thread_count() {
        let mut shape = TerrainShape::ground_only(GroundParams {
            amplitude: 4.0,
            feature_size: 150.0,
            octaves: 3,
            lacunarity: 2.0,
            gain: 0.5,
            slope: 0.0,
        });
        shape.detail = Some(strata_sdf::DetailParams {
            amplitude: 0.05,
            hurst: 0.8,
            largest: 8.0,
            smallest: 0.02,
            ridged: 0.6,
            steep_gain: 2.0,
            ledge_depth: 0.3,
            ledge_spacing: 2.0,
        });
        let field = TerrainSdf::for_scene(&shape, Seed(3));
        let views = [view_from(&field, 0.0, 96)];
        let p = MeshParams { shadow_distance: 0.0, edge_pixels: 1.0, ..params() };
        let mesh_with = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| mesh_terrain(&field, &views, &[views[0].0], &p).unwrap())
        };
        let (one, report) = mesh_with(1);
        let (four, _) = mesh_with(4);
        assert!(report.0["culled_triangles"].as_u64().unwrap() > 0, "{report:?}");
        assert!(report.0["detail_max_m"].as_f64().unwrap() > 0.0, "{report:?}");
        assert_eq!(one.triangles, four.triangles);
        let bits = |m: &TriMesh| m.positions.iter().flat_map(|q| q.to_array().map(f32::to_bits)).collect::<Vec<_>>();
        assert!(bits(&one) == bits(&four), "positions differ between 1 and 4 threads");
        one.check().unwrap();
    }

    #[test]
    fn the_view_mesh_fits_its_budget_per_pixel() {
        let field = field();
        let views = [view_from(&field, 0.0, 160)];
        let p = MeshParams { pixels_per_cell: 0.5, shadow_distance: 0.0, ..params() };
        let (mesh, report) = mesh_terrain(&field, &views, &[], &p).unwrap();
        let pixels = 160.0 * 90.0;
        assert!(
            mesh.triangle_count() as f64 <= 1.05 * p.faces_per_pixel * pixels,
            "{} triangles",
            mesh.triangle_count()
        );
        // It coarsened from half-pixel cells to meet the budget, and no further than needed.
        let used = report.0["pixels_per_cell"][0].as_f64().unwrap();
        assert!(used > 0.5, "cells stayed at {used} px");
        assert!(mesh.triangle_count() as f64 > 0.25 * pixels, "{} triangles", mesh.triangle_count());
    }
}
