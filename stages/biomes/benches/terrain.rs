//! Terrain meshing, speed against accuracy: uniform and spherical marching cubes at several
//! resolutions on three biomes; triangles, wall time and peak memory against mean depth error
//! (mesh against the sphere-traced field, in pixels). Writes CSV to stdout (or the path in
//! STRATA_BENCH_CSV) and prints the field's evaluation rate per core.
//!
//! `cargo bench -p strata-biomes --bench terrain`

use std::time::Instant;

use glam::Vec3;
use strata_core::Seed;
use strata_mesh::marching::UniformGrid;
use strata_mesh::raycast::{depth_error_px, depth_image};
use strata_mesh::{SphericalSettings, View, spherical_marching_cubes, uniform_marching_cubes};
use strata_sdf::TerrainSdf;

fn peak_rss_mb() -> f64 {
    strata_core::memory::peak_bytes().map_or(f64::NAN, |b| b as f64 / (1024.0 * 1024.0))
}

fn main() {
    let (w, h) = (480u32, 270u32);
    let mut csv = String::from("biome,mesher,setting,triangles,seconds,peak_rss_mb,mean_err_px,p95_err_px,missed\n");
    for biome in ["plain", "mountain", "desert"] {
        let preset = strata_biomes::load(biome).unwrap();
        let field = TerrainSdf::for_scene(&preset.terrain.shape, Seed(1));
        let f = |p: Vec3| field.distance(p);
        let (floor, _) = field.floor_below(field.camera_anchor()).unwrap();
        let eye = floor + Vec3::Z * preset.camera.height_above_ground as f32;
        let pitch = (preset.camera.pitch_deg as f32).to_radians();
        let forward = Vec3::new(pitch.cos(), 0.0, pitch.sin());
        let right = forward.cross(Vec3::Z).normalize();
        let hfov = (preset.camera.horizontal_fov_deg as f32).to_radians();
        let vfov = 2.0 * ((0.5 * hfov).tan() * h as f32 / w as f32).atan();
        let view = View { eye, forward, right, up: right.cross(forward), hfov, vfov, width_px: w, height_px: h };
        let d_max = 300.0f32;
        // Reference: the field traced per pixel, tight tolerance.
        let reference: Vec<Option<f32>> = (0..w * h)
            .map(|k| {
                let (x, y) = (k % w, k / w);
                let u = (x as f32 + 0.5) / w as f32 * 2.0 - 1.0;
                let v = 1.0 - (y as f32 + 0.5) / h as f32 * 2.0;
                field.trace(eye, view.pixel_ray(u, v), d_max).ok().flatten()
            })
            .collect();
        let mut row = |mesher: &str, setting: String, mesh: &strata_mesh::TriMesh, secs: f64| {
            let depth = depth_image(mesh, &view, 0.05);
            // Compare only within the meshed range.
            let (mean, p95, missed) = depth_error_px(&depth, &reference, view.pixel_angle());
            let line = format!(
                "{biome},{mesher},{setting},{},{secs:.3},{:.0},{mean:.3},{p95:.3},{missed:.4}\n",
                mesh.triangle_count(),
                peak_rss_mb()
            );
            eprint!("{line}");
            csv.push_str(&line);
        };
        for ppc in [1.0f32, 2.0, 4.0] {
            for stretch in [1.0f32, 4.0] {
                let s = SphericalSettings {
                    pixels_per_cell: ppc,
                    d_min: 0.1,
                    d_max,
                    radial_stretch: stretch,
                    ..Default::default()
                };
                let t = Instant::now();
                let (m, _) = spherical_marching_cubes(&view, &s, &f).unwrap();
                row("spherical", format!("ppc={ppc} stretch={stretch}"), &m.mesh, t.elapsed().as_secs_f64());
            }
        }
        // Uniform over the box the view can reach (its near half, to keep memory sane).
        for cell in [0.5f32, 0.25, 0.125] {
            let half = 40.0f32;
            let lo = Vec3::new(eye.x - 1.0, eye.y - half, eye.z - 30.0);
            let n = [(2.0 * half / cell) as u32, (2.0 * half / cell) as u32, (40.0 / cell) as u32];
            let grid = UniformGrid { origin: lo, cell, dims: n };
            let t = Instant::now();
            let m = uniform_marching_cubes(&grid, 8, &f);
            row("uniform", format!("cell={cell} box=80m"), &m.mesh, t.elapsed().as_secs_f64());
        }
        // Field evaluation rate, one core.
        let t = Instant::now();
        let mut acc = 0.0f32;
        let n = 2_000_000u32;
        for i in 0..n {
            let p = Vec3::new((i % 1000) as f32 * 0.37, (i / 1000) as f32 * 0.41, (i % 7) as f32);
            acc += f(p);
        }
        let rate = f64::from(n) / t.elapsed().as_secs_f64();
        eprintln!("{biome}: {:.2} M evaluations/s per core ({acc:.1})", rate / 1e6);
        csv.push_str(&format!("{biome},eval_rate_per_core,,,,,{:.0},,\n", rate));
    }
    match std::env::var("STRATA_BENCH_CSV") {
        Ok(path) => std::fs::write(path, csv).unwrap(),
        Err(_) => print!("{csv}"),
    }
}
