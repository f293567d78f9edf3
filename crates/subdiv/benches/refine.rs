//! Refining a 1944-face cage (a cube of 6 x 18 x 18 quads pushed onto a sphere, eight
//! valence-3 vertices) to levels 1..=4, with one face-varying UV set and 4 skin influences over
//! 12 joints: best of a few runs, one thread.
//!
//! `cargo bench -p strata-subdiv --bench refine`

use std::time::Instant;

use glam::Vec3;
use strata_subdiv::{ControlMesh, refine, refine_skin};

fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (T, f64) {
    let mut best = f64::MAX;
    let mut out = None;
    for _ in 0..runs {
        let t = Instant::now();
        out = Some(f());
        best = best.min(t.elapsed().as_secs_f64());
    }
    (out.expect("at least one run"), best)
}

/// A cube whose faces are `n` x `n` grids, its points pushed onto the unit sphere; corners are
/// shared through a map of rounded positions.
fn sphere_cage(n: u32) -> ControlMesh {
    let mut positions: Vec<Vec3> = Vec::new();
    let mut index = std::collections::HashMap::new();
    let mut face_vertex_indices = Vec::new();
    let axes = [(Vec3::X, Vec3::Y, Vec3::Z), (Vec3::Y, Vec3::Z, Vec3::X), (Vec3::Z, Vec3::X, Vec3::Y)];
    for (normal, u, v) in axes {
        for sign in [1.0f32, -1.0] {
            let (normal, u) = (normal * sign, u * sign);
            let mut vertex = |i: u32, j: u32| {
                let p = normal + u * (2.0 * i as f32 / n as f32 - 1.0) + v * (2.0 * j as f32 / n as f32 - 1.0);
                let key = (p * 1000.0).round().as_ivec3().to_array();
                *index.entry(key).or_insert_with(|| {
                    positions.push(p.normalize());
                    positions.len() as u32 - 1
                })
            };
            for j in 0..n {
                for i in 0..n {
                    face_vertex_indices.extend([
                        vertex(i, j),
                        vertex(i + 1, j),
                        vertex(i + 1, j + 1),
                        vertex(i, j + 1),
                    ]);
                }
            }
        }
    }
    let faces = face_vertex_indices.len() / 4;
    ControlMesh { positions, face_vertex_counts: vec![4; faces], face_vertex_indices }
}

fn main() {
    let cage = sphere_cage(18);
    let uvs: Vec<f32> = cage
        .face_vertex_indices
        .iter()
        .flat_map(|&v| {
            let p = cage.positions[v as usize];
            [p.x, p.y]
        })
        .collect();
    let influences = 4;
    let joints: Vec<u32> =
        (0..cage.positions.len() * influences).map(|i| ((i / influences + i % influences * 3) % 12) as u32).collect();
    let weights = vec![0.25f32; joints.len()];
    println!("cage: {} faces, {} vertices", cage.face_vertex_counts.len(), cage.positions.len());
    for level in 1..=4 {
        let (refined, seconds) = best_of(3, || refine(&cage, level, &[], &[(2, &uvs)]).unwrap());
        let (_, skin_seconds) = best_of(3, || refine_skin(&cage, level, influences, &joints, &weights).unwrap());
        println!(
            "level {level}: {} faces, {} vertices, refine {:.1} ms, refine_skin {:.1} ms",
            refined.face_vertex_counts.len(),
            refined.positions.len(),
            seconds * 1e3,
            skin_seconds * 1e3
        );
    }
}
