//! Skinning inside ground truth, per frame: a 1M-point skinned sheet (4 influences per point,
//! a 40-joint chain bending over 2 frames) read from its USD layer (`skinned_meshes_at`) and
//! posed (`SkinnedMesh::posed`), then the whole `Scene::load` that ground truth does per frame.
//! Run: `cargo bench -p strata-gt --bench skinned`

use std::time::Instant;

use glam::{DMat4, DVec3, Quat, Vec3};
use strata_gt::Scene;
use strata_mesh::skin::{Influences, forward_kinematics};
use strata_usd::{ComposedStage, JointSample, LayerWriter, SkinnedMeshSpec};

const JOINTS: usize = 40;
/// 1000 x 999 cells: 1,001,000 points, 1,998,000 triangles.
const CELLS: (u32, u32) = (1000, 999);
const LENGTH: f32 = 4.0;

fn main() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("skinned.usdc");
    let started = Instant::now();
    write(&path);
    println!("layer written in {:.2} s", started.elapsed().as_secs_f64());
    let stage = ComposedStage::open(&path).unwrap();
    for frame in [1.0, 2.0] {
        let t0 = Instant::now();
        let meshes = stage.skinned_meshes_at("/", Some(frame)).unwrap();
        let t1 = Instant::now();
        let posed = meshes[0].posed();
        let t2 = Instant::now();
        let scene = Scene::load(&stage, frame, false).unwrap();
        let t3 = Instant::now();
        println!(
            "frame {frame}: {} points: read {:.3} s, posed {:.3} s; Scene::load {:.3} s ({} triangles)",
            posed.len(),
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            (t3 - t2).as_secs_f64(),
            scene.triangle_count()
        );
    }
}

fn write(path: &std::path::Path) {
    let sheet = strata_mesh::height_grid((0.0, -0.5), (LENGTH, 1.0), CELLS, |_, _| 0.0);
    let n = sheet.positions.len();
    let mut influences = Influences { per_point: 4, ..Influences::default() };
    for p in &sheet.positions {
        let first = ((p.x / LENGTH) * (JOINTS - 4) as f32) as u32;
        influences.joints.extend([first, first + 1, first + 2, first + 3]);
        influences.weights.extend([0.4, 0.3, 0.2, 0.1]);
    }
    let spec = SkinnedMeshSpec {
        positions: sheet.positions,
        face_vertex_counts: vec![3; sheet.triangles.len()],
        face_vertex_indices: sheet.triangles.iter().flatten().copied().collect(),
        influences,
        geom_bind_transform: DMat4::IDENTITY,
        skeleton: "/World/Sheet/Skel".into(),
        ..SkinnedMeshSpec::default()
    };
    let joints: Vec<String> =
        (0..JOINTS).map(|j| (0..=j).map(|k| format!("j{k}")).collect::<Vec<_>>().join("/")).collect();
    let step = f64::from(LENGTH) / JOINTS as f64;
    let rest: Vec<DMat4> =
        (0..JOINTS).map(|j| DMat4::from_translation(DVec3::X * if j == 0 { 0.0 } else { step })).collect();
    let parents: Vec<Option<usize>> = (0..JOINTS).map(|j| j.checked_sub(1)).collect();
    let bind = forward_kinematics(&parents, &rest);
    let w = LayerWriter::new(path, 24.0).unwrap();
    w.define("/World", "Xform", None).unwrap();
    w.skel_root("/World/Sheet").unwrap();
    w.skeleton("/World/Sheet/Skel", &joints, &bind, &rest).unwrap();
    let translations: Vec<Vec3> = rest.iter().map(|m| m.w_axis.truncate().as_vec3()).collect();
    let scales = vec![Vec3::ONE; JOINTS];
    let rotations: Vec<Vec<Quat>> = (1..=2).map(|f| vec![Quat::from_rotation_y(0.01 * f as f32); JOINTS]).collect();
    let samples: Vec<JointSample> = rotations
        .iter()
        .enumerate()
        .map(|(k, r)| JointSample { time: (k + 1) as f64, translations: &translations, rotations: r, scales: &scales })
        .collect();
    w.skel_animation("/World/Sheet/Skel/Anim", &joints, &samples).unwrap();
    w.animation_source("/World/Sheet/Skel", "/World/Sheet/Skel/Anim").unwrap();
    w.skinned_mesh("/World/Sheet/Body", &spec, Some(JOINTS)).unwrap();
    w.save().unwrap();
    assert_eq!(n, 1_001_000);
}
