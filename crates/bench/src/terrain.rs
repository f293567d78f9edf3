//! Terrain meshing, speed against accuracy. For each biome, at the camera the camera stage
//! would choose: spherical marching cubes at several cell sizes, uniform marching cubes at
//! several cell sizes over the same view domain, and the terrain stage's own meshing at the
//! preset's settings. Each row gives triangles, wall time and peak memory against the depth
//! error of the mesh (against the field itself, sphere-traced and bisected per pixel).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::Vec3;
use strata_core::{Seed, memory};
use strata_mesh::raycast::{DepthError, Hit, depth_error, depth_image, reference_depths};
use strata_mesh::spherical::uniform_marching_cubes_in_view;
use strata_mesh::{SphericalSettings, TriMesh, View, spherical_marching_cubes};
use strata_sdf::TerrainSdf;
use strata_stage_camera::{place, view_frame};
use strata_stage_terrain::mesh_terrain;

use crate::chart::{Chart, Series};
use crate::write_atomic;

pub struct TerrainBenchOptions {
    pub biomes: Vec<String>,
    pub seed: u64,
    /// Image size; the preset's own when `None`.
    pub resolution: Option<(u32, u32)>,
    /// How far the mesher comparison reaches, m; the preset's view distance when `None`.
    /// Uniform triangles grow with its square, spherical ones hardly at all.
    pub compare_distance: Option<f32>,
    /// Uniform settings predicted to need more triangles than this are left out.
    pub max_uniform_triangles: usize,
    /// Fewer settings per mesher.
    pub quick: bool,
    pub out_dir: PathBuf,
}

#[derive(Clone, Debug)]
pub struct Row {
    pub biome: String,
    /// `spherical`, `uniform`, or `stage` (the terrain stage's meshing, preset settings).
    pub mesher: &'static str,
    pub setting: String,
    pub triangles: usize,
    pub seconds: f64,
    pub peak_mb: f64,
    pub evaluations: u64,
    pub error: DepthError,
    pub pixels: u32,
}

pub struct TerrainBench {
    pub rows: Vec<Row>,
    /// Field evaluations per second on one core, per biome.
    pub eval_rates: Vec<(String, f64)>,
    pub csv: PathBuf,
    pub chart: PathBuf,
}

/// Runs the benchmark and writes `terrain.csv` and `terrain.png` into the output folder.
pub fn run(opts: &TerrainBenchOptions, log: &mut dyn FnMut(&str)) -> Result<TerrainBench, String> {
    let mut rows = Vec::new();
    let mut eval_rates = Vec::new();
    for biome in &opts.biomes {
        let preset = strata_biomes::load(biome).map_err(|e| e.to_string())?;
        let field = TerrainSdf::for_scene(&preset.terrain.shape, Seed(opts.seed));
        let camera_seed = strata_pipeline::stage_seed(Seed(opts.seed), "camera");
        let placement = place(&preset.camera, &field, &preset.scatter, Seed(opts.seed), camera_seed)
            .map_err(|e| format!("biome {biome}: {e}"))?;
        let (w, h) = opts.resolution.unwrap_or((preset.camera.width as u32, preset.camera.height as u32));
        let view = view_at(&preset.camera, placement.position.as_vec3(), placement.yaw_deg, (w, h));
        let mesh = &preset.terrain.mesh;
        let d_min = preset.camera.near.max(0.01) as f32;
        let d_view = mesh.view_distance.min(preset.camera.far) as f32;
        let d_cmp = opts.compare_distance.map_or(d_view, |d| d.min(d_view));
        log(&format!("{biome}: tracing the field at {w}x{h} out to {d_view} m"));
        let reference = reference_depths(&|p| field.distance(p), &view, (d_min, d_view));
        let measure = |mesher: &'static str, setting: String, max_depth: f32, make: &dyn Fn() -> (TriMesh, u64)| {
            memory::reset_peak();
            let start = Instant::now();
            let (mesh, evaluations) = make();
            let seconds = start.elapsed().as_secs_f64();
            let peak_mb = memory::peak_bytes().map_or(f64::NAN, |b| b as f64 / 1048576.0);
            let error = depth_error(&depth_image(&mesh, &view, d_min), &reference, &view, max_depth);
            Row {
                biome: biome.clone(),
                mesher,
                setting,
                triangles: mesh.triangle_count(),
                seconds,
                peak_mb,
                evaluations,
                error,
                pixels: w * h,
            }
        };
        let f = |p: Vec3| field.distance(p);
        let spherical_cells: &[f32] = if opts.quick { &[1.0, 4.0, 16.0] } else { &[2.0, 4.0, 8.0, 16.0, 32.0, 64.0] };
        for &ppc in spherical_cells {
            let s = SphericalSettings {
                pixels_per_cell: ppc,
                d_min,
                d_max: d_cmp,
                radial_stretch: mesh.radial_stretch as f32,
                ..SphericalSettings::default()
            };
            let row = measure("spherical", format!("{ppc} px cells"), d_cmp, &|| {
                let (m, _) = spherical_marching_cubes(&view, &s, &f).expect("the camera stands in the open");
                (m.mesh, m.evaluations)
            });
            log_row(log, &row);
            rows.push(row);
        }
        let uniform_cells: &[f32] = if opts.quick { &[8.0, 4.0, 2.0] } else { &[16.0, 8.0, 4.0, 2.0, 1.0, 0.5, 0.25] };
        let reach = field.top() + field.lipschitz() * d_cmp + 10.0;
        for &cell in uniform_cells {
            // Halving the cell quadruples the triangles.
            let last = rows.iter().rev().find(|r| &r.biome == biome && r.mesher == "uniform").map(|r| r.triangles);
            if last.is_some_and(|t| t * 4 > opts.max_uniform_triangles) {
                log(&format!("  uniform {cell} m cells: left out, over {} triangles", opts.max_uniform_triangles));
                continue;
            }
            let s = SphericalSettings { d_min, d_max: d_cmp, ..SphericalSettings::default() };
            let row = measure("uniform", format!("{cell} m cells"), d_cmp, &|| {
                let m = uniform_marching_cubes_in_view(&view, &s, cell, (-reach, reach), &f);
                (m.mesh, m.evaluations)
            });
            log_row(log, &row);
            rows.push(row);
        }
        let settings = strata_stage_terrain::view_settings(&preset.terrain.mesh, (f64::from(d_min), preset.camera.far));
        let row = measure("stage", format!("preset to {d_view} m"), d_view, &|| {
            let (m, report) =
                mesh_terrain(&field, &[(view, settings)], &[view], mesh).expect("the camera stands in the open");
            (m, report.0.get("sdf_evaluations").and_then(|v| v.as_u64()).unwrap_or(0))
        });
        log_row(log, &row);
        rows.push(row);
        let rate = evaluation_rate(&field, &view, &reference);
        log(&format!("  field: {:.2} M evaluations/s on one core", rate / 1e6));
        eval_rates.push((biome.clone(), rate));
    }
    std::fs::create_dir_all(&opts.out_dir).map_err(|e| format!("{}: {e}", opts.out_dir.display()))?;
    let csv = opts.out_dir.join("terrain.csv");
    write_atomic(&csv, csv_text(&rows, &eval_rates).as_bytes())?;
    let chart = opts.out_dir.join("terrain.png");
    draw(&rows, &chart)?;
    Ok(TerrainBench { rows, eval_rates, csv, chart })
}

fn log_row(log: &mut dyn FnMut(&str), row: &Row) {
    log(&format!(
        "  {} {}: {} triangles, {:.2} s, {:.0} MB, mean error {:.3} px",
        row.mesher, row.setting, row.triangles, row.seconds, row.peak_mb, row.error.mean_px
    ));
}

/// The mesher's view from a camera standing at `eye` with the preset's pitch and field of view.
fn view_at(camera: &strata_stage_camera::CameraParams, eye: Vec3, yaw_deg: f64, (w, h): (u32, u32)) -> View {
    let (forward, right, up) = view_frame(camera.pitch_deg, yaw_deg);
    let hfov = (camera.horizontal_fov_deg as f32).to_radians();
    let vfov = 2.0 * ((0.5 * hfov).tan() * h as f32 / w as f32).atan();
    let (forward, right, up) = (forward.as_vec3(), right.as_vec3(), up.as_vec3());
    View { eye, forward, right, up, hfov, vfov, width_px: w, height_px: h }
}

/// Field evaluations per second on one thread, at points near the visible surface (where the
/// meshers spend their evaluations).
fn evaluation_rate(field: &TerrainSdf, view: &View, reference: &[Option<Hit>]) -> f64 {
    let points: Vec<Vec3> = reference
        .iter()
        .enumerate()
        .filter_map(|(k, hit)| {
            let hit = hit.as_ref()?;
            let jitter = 1.0 + 0.02 * ((k % 7) as f32 - 3.0);
            Some(view.eye + view.pixel_ray_of(k) * hit.depth * jitter)
        })
        .step_by(3)
        .take(1_000_000)
        .collect();
    if points.is_empty() {
        return f64::NAN;
    }
    let start = Instant::now();
    let total: f32 = points.iter().map(|&p| field.distance(p)).sum();
    let seconds = start.elapsed().as_secs_f64();
    std::hint::black_box(total);
    points.len() as f64 / seconds
}

fn csv_text(rows: &[Row], eval_rates: &[(String, f64)]) -> String {
    let mut out = String::from(
        "biome,mesher,setting,triangles,triangles_per_pixel,seconds,peak_rss_mb,sdf_evaluations,\
         mean_err_px,p95_err_px,mean_depth_err_px,edge_share,missed_share\n",
    );
    for r in rows {
        let e = &r.error;
        let _ = writeln!(
            out,
            "{},{},{},{},{:.3},{:.3},{:.0},{},{:.4},{:.4},{:.4},{:.4},{:.4}",
            r.biome,
            r.mesher,
            r.setting,
            r.triangles,
            r.triangles as f64 / f64::from(r.pixels),
            r.seconds,
            r.peak_mb,
            r.evaluations,
            e.mean_px,
            e.p95_px,
            e.mean_depth_px,
            e.edge_share,
            e.missed
        );
    }
    for (biome, rate) in eval_rates {
        let _ = writeln!(out, "{biome},field,evaluations_per_second_per_core,,,,,{rate:.0},,,,,");
    }
    out
}

fn draw(rows: &[Row], path: &Path) -> Result<(), String> {
    // Drawn beside the target and renamed, so a failed draw leaves no half-written chart.
    let tmp = path.with_extension("tmp.png");
    let mut series: Vec<Series> = Vec::new();
    for r in rows {
        let label = format!("{} {}", r.biome, r.mesher);
        let x = f64::from(r.error.mean_px).max(1e-3);
        let point = [r.triangles as f64, r.seconds, r.peak_mb];
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push((x, point)),
            None => series.push(Series { label, group: r.biome.clone(), style: r.mesher, points: vec![(x, point)] }),
        }
    }
    let chart = Chart {
        title: "Terrain meshing: cost against depth error",
        x_label: "mean depth error, px",
        panels: ["triangles", "wall time, s", "peak memory, MB"],
        series,
    };
    chart.draw(&tmp)?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// How many times the triangles of spherical marching cubes uniform marching cubes needs at
/// equal error, per biome.
#[derive(Clone, Debug, PartialEq)]
pub enum Ratio {
    /// At a measured row's error inside the other mesher's range of errors: the measured
    /// triangles against the other's interpolated there (log-log).
    At { error_px: f32, ratio: f64 },
    /// Every spherical row is more accurate than the finest uniform row: that row's
    /// triangles over the coarsest spherical row's, a lower bound of the ratio at equal error.
    AtLeast { uniform_px: f32, spherical_px: f32, ratio: f64 },
}

pub fn equal_error_ratios(rows: &[Row]) -> Vec<(String, Ratio)> {
    let mut out = Vec::new();
    let mut biomes: Vec<&String> = Vec::new();
    for r in rows {
        if !biomes.contains(&&r.biome) {
            biomes.push(&r.biome);
        }
    }
    for biome in biomes {
        let of = |mesher: &str| -> Vec<&Row> {
            rows.iter().filter(|r| &r.biome == biome && r.mesher == mesher && r.triangles > 0).collect()
        };
        let (uniform, spherical) = (of("uniform"), of("spherical"));
        let curve = |rows: &[&Row]| -> Vec<(f64, f64)> {
            let mut c: Vec<(f64, f64)> =
                rows.iter().map(|r| (f64::from(r.error.mean_px).ln(), (r.triangles as f64).ln())).collect();
            c.sort_by(|a, b| a.0.total_cmp(&b.0));
            c
        };
        let (uniform_curve, spherical_curve) = (curve(&uniform), curve(&spherical));
        let mut any = false;
        // Each measured row of one mesher against the other's curve, interpolated at its error.
        for (rows, other, spherical_row) in [(&spherical, &uniform_curve, true), (&uniform, &spherical_curve, false)] {
            for r in rows.iter() {
                let Some(tris) = interpolate(other, f64::from(r.error.mean_px).ln()) else { continue };
                let ratio =
                    if spherical_row { tris.exp() / r.triangles as f64 } else { r.triangles as f64 / tris.exp() };
                out.push((biome.clone(), Ratio::At { error_px: r.error.mean_px, ratio }));
                any = true;
            }
        }
        let finest = uniform.iter().min_by(|a, b| a.error.mean_px.total_cmp(&b.error.mean_px));
        let coarsest = spherical.iter().max_by(|a, b| a.error.mean_px.total_cmp(&b.error.mean_px));
        if let (false, Some(u), Some(s)) = (any, finest, coarsest)
            && s.error.mean_px <= u.error.mean_px
        {
            let ratio = u.triangles as f64 / s.triangles as f64;
            out.push((
                biome.clone(),
                Ratio::AtLeast { uniform_px: u.error.mean_px, spherical_px: s.error.mean_px, ratio },
            ));
        }
    }
    out
}

fn interpolate(points: &[(f64, f64)], x: f64) -> Option<f64> {
    points.windows(2).find(|w| w[0].0 <= x && x <= w[1].0).map(|w| {
        let t = if w[1].0 > w[0].0 { (x - w[0].0) / (w[1].0 - w[0].0) } else { 0.0 };
        w[0].1 + t * (w[1].1 - w[0].1)
    })
}
