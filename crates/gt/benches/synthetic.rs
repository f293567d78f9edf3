//! Ground-truth throughput on a synthetic scene of 10M terrain triangles plus 100k boulder
//! instances (320 triangles each, never flattened), at 1920x1080 with 2x2 supersampling.
//! Prints wall time per frame (depth, normals, segmentation, boundaries) and peak memory.
//! Run: `cargo bench -p strata-gt --bench synthetic`

use std::time::Instant;

use glam::{DMat4, DVec3, Mat4, Quat, Vec3};
use strata_core::Seed;
use strata_gt::{Camera, Frame, FrameOptions, Object, Scene};
use strata_usd::StageCamera;

fn main() {
    let started = Instant::now();
    let mut scene = Scene::default();
    // 2237 x 2236 cells x 2 = 10,003,864 triangles over 1 km.
    let ground = strata_mesh::height_grid((-500.0, -100.0), (1000.0, 1000.0), (2237, 2236), |x, y| {
        2.0 * (x * 0.02).sin() * (y * 0.017).cos()
    });
    scene.objects.push(object("/World/Terrain/Ground", None));
    scene.meshes.push(strata_gt::MeshObject { object: 0, positions: ground.positions, triangles: ground.triangles });
    let rock = strata_assets::boulder(&strata_assets::BoulderParams { detail: 2, ..Default::default() }, Seed(7));
    let proto = strata_gt::Prototype::merge(vec![rock]);
    let mut instances = Vec::new();
    for k in 0..100_000u32 {
        let (x, y) = ((k % 316) as f32 * 3.0 - 474.0, (k / 316) as f32 * 3.0 - 50.0);
        let z = 2.0 * (x * 0.02).sin() * (y * 0.017).cos();
        let transform = Mat4::from_scale_rotation_translation(
            Vec3::splat(0.8),
            Quat::from_rotation_z(k as f32),
            Vec3::new(x, y, z),
        );
        scene.objects.push(object("/World/Scatter/boulder", Some(i64::from(k))));
        instances.push(strata_gt::Instance { object: k + 1, proto: 0, transform });
    }
    scene.instancers.push(strata_gt::InstancerObject { prototypes: vec![proto], instances });
    scene.assign_ids();
    println!(
        "scene: {} triangles ({} objects) built in {:.2} s",
        scene.triangle_count(),
        scene.objects.len(),
        started.elapsed().as_secs_f64()
    );

    let to_world = DMat4::from_translation(DVec3::new(0.0, -120.0, 12.0)) * DMat4::from_rotation_x(80f64.to_radians());
    let stage = StageCamera {
        path: "/cam".into(),
        to_world,
        focal_length_mm: 24.0,
        horizontal_aperture_mm: 36.0,
        vertical_aperture_mm: 20.25,
        near: 0.1,
        far: 10_000.0,
    };
    let camera = Camera::from_stage(&stage, 1920, 1080);
    let mut times = Vec::new();
    for _ in 0..3 {
        let t = Instant::now();
        let frame = Frame::compute(&scene, &camera, &FrameOptions::default());
        times.push(t.elapsed().as_secs_f64());
        assert!(frame.depth.iter().filter(|d| d.is_finite()).count() > 1_000_000);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "gt frame 1920x1080, 2x2 supersampling: median {:.2} s (min {:.2}, max {:.2}) on {} threads; peak memory {:.0} MB",
        times[1],
        times[0],
        times[2],
        rayon::current_num_threads(),
        strata_core::memory::peak_bytes().unwrap_or(0) as f64 / 1e6
    );
}

fn object(path: &str, instance: Option<i64>) -> Object {
    Object { path: path.into(), instance, class: String::new(), generator: String::new(), id: 0 }
}
