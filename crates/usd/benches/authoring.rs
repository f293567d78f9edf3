//! Authoring throughput through usd-core: a 1M-triangle mesh and 100k instances, each
//! written to a `.usdc` layer (the target: under a second each).
//! Run: `cargo bench -p strata-usd --bench authoring`

use glam::{Quat, Vec3};
use strata_mesh::height_grid;
use strata_usd::{Instances, LayerWriter};

fn main() {
    divan::main();
}

#[divan::bench(sample_count = 5)]
fn mesh_1m_triangles(bencher: divan::Bencher) {
    // 708 x 707 cells x 2 = 1,001,112 triangles.
    let mut mesh = height_grid((0.0, 0.0), (100.0, 100.0), (708, 707), |x, y| (x * 0.1).sin() + (y * 0.1).cos());
    mesh.compute_normals();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mesh.usdc");
    bencher.bench_local(|| {
        let writer = LayerWriter::new(&path, 24.0).unwrap();
        writer.define("/World", "Xform", None).unwrap();
        writer.mesh("/World/Terrain", &mesh).unwrap();
        writer.save().unwrap();
    });
}

#[divan::bench(sample_count = 5)]
fn instancer_100k(bencher: divan::Bencher) {
    let n = 100_000;
    let instances = Instances {
        prototypes: vec!["/World/Scatter/Prototypes/p0".into()],
        proto_indices: vec![0; n],
        positions: (0..n).map(|i| Vec3::new((i % 316) as f32, (i / 316) as f32, 0.0)).collect(),
        orientations: (0..n).map(|i| Quat::from_rotation_z(i as f32 * 0.01)).collect(),
        scales: vec![Vec3::ONE; n],
        ids: (0..n as i64).collect(),
        invisible_ids: Vec::new(),
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("instances.usdc");
    bencher.bench_local(|| {
        let writer = LayerWriter::new(&path, 24.0).unwrap();
        writer.define("/World", "Xform", None).unwrap();
        writer.define("/World/Scatter/Prototypes/p0", "Xform", None).unwrap();
        writer.point_instancer("/World/Scatter/boulder", &instances).unwrap();
        writer.save().unwrap();
    });
}
