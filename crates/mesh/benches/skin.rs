//! Skinning cost per frame: 1M points with 4 influences each over a 40-joint chain (forward
//! kinematics, skinning transforms, then linear blend skinning of points and of normals).
//! Run: `cargo bench -p strata-mesh --bench skin`

use glam::{DMat4, DVec3, Quat, Vec3};
use strata_mesh::skin::{Influences, JointTrs, forward_kinematics, skin_normals, skin_points, skinning_transforms};

const POINTS: usize = 1_000_000;
const JOINTS: usize = 40;

fn main() {
    divan::main();
}

struct Rig {
    parents: Vec<Option<usize>>,
    bind: Vec<DMat4>,
    pose: Vec<JointTrs>,
    rest: Vec<Vec3>,
    influences: Influences,
}

fn rig() -> Rig {
    let parents: Vec<Option<usize>> = (0..JOINTS).map(|j| j.checked_sub(1)).collect();
    let rest_local: Vec<DMat4> =
        (0..JOINTS).map(|j| DMat4::from_translation(DVec3::Z * (j.min(1) as f64) * 0.1)).collect();
    let bind = forward_kinematics(&parents, &rest_local);
    let pose = (0..JOINTS)
        .map(|j| JointTrs {
            translation: Vec3::Z * if j == 0 { 0.0 } else { 0.1 },
            rotation: Quat::from_rotation_y(0.02 * j as f32),
            scale: Vec3::ONE,
        })
        .collect();
    let rest = (0..POINTS)
        .map(|i| {
            let a = i as f32 * 0.001;
            Vec3::new(0.1 * a.cos(), 0.1 * a.sin(), 4.0 * i as f32 / POINTS as f32)
        })
        .collect();
    let mut influences = Influences { per_point: 4, ..Influences::default() };
    for i in 0..POINTS {
        let first = (i * (JOINTS - 3) / POINTS) as u32;
        influences.joints.extend([first, first + 1, first + 2, first + 3]);
        influences.weights.extend([0.4, 0.3, 0.2, 0.1]);
    }
    Rig { parents, bind, pose, rest, influences }
}

#[divan::bench(sample_count = 10)]
fn points_1m_4_influences(bencher: divan::Bencher) {
    let rig = rig();
    bencher.bench_local(|| {
        let local: Vec<DMat4> = rig.pose.iter().map(JointTrs::matrix).collect();
        let xforms = skinning_transforms(&forward_kinematics(&rig.parents, &local), &rig.bind);
        skin_points(&rig.rest, DMat4::IDENTITY, &rig.influences, &xforms)
    });
}

#[divan::bench(sample_count = 10)]
fn normals_1m_4_influences(bencher: divan::Bencher) {
    let rig = rig();
    let local: Vec<DMat4> = rig.pose.iter().map(JointTrs::matrix).collect();
    let xforms = skinning_transforms(&forward_kinematics(&rig.parents, &local), &rig.bind);
    bencher.bench_local(|| skin_normals(&rig.rest, DMat4::IDENTITY, &rig.influences, &xforms));
}
