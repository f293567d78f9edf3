//! Small cages the tests share.
#![allow(dead_code)]

use glam::Vec3;
use strata_subdiv::ControlMesh;

/// The unit cube centred on the origin, six quads counter-clockwise seen from outside.
pub fn cube() -> ControlMesh {
    let positions = (0..8)
        .map(|i| Vec3::new((i & 1) as f32 - 0.5, ((i >> 1) & 1) as f32 - 0.5, ((i >> 2) & 1) as f32 - 0.5))
        .collect();
    ControlMesh {
        positions,
        face_vertex_counts: vec![4; 6],
        face_vertex_indices: vec![
            0, 2, 3, 1, // -z
            4, 5, 7, 6, // +z
            0, 1, 5, 4, // -y
            2, 6, 7, 3, // +y
            0, 4, 6, 2, // -x
            1, 3, 7, 5, // +x
        ],
    }
}

/// A flat open grid of `n` x `n` unit quads in z = 0, from (0, 0) to (n, n).
pub fn grid(n: u32) -> ControlMesh {
    let positions = (0..=n).flat_map(|y| (0..=n).map(move |x| Vec3::new(x as f32, y as f32, 0.0))).collect();
    let mut face_vertex_indices = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let i = y * (n + 1) + x;
            face_vertex_indices.extend([i, i + 1, i + n + 2, i + n + 1]);
        }
    }
    ControlMesh { positions, face_vertex_counts: vec![4; (n * n) as usize], face_vertex_indices }
}

/// A square pyramid: a quad base and four triangles, closed, outward.
pub fn pyramid() -> ControlMesh {
    ControlMesh {
        positions: vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.5),
        ],
        face_vertex_counts: vec![4, 3, 3, 3, 3],
        face_vertex_indices: vec![0, 3, 2, 1, 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4],
    }
}

/// Flattens points into the `(width, values)` layout of a vertex primvar.
pub fn flat(points: &[Vec3]) -> Vec<f32> {
    points.iter().flat_map(|p| p.to_array()).collect()
}

/// The pyramid without its base: four triangles around an open square boundary (a fin, an ear).
pub fn open_pyramid() -> ControlMesh {
    let mut mesh = pyramid();
    mesh.face_vertex_counts.remove(0);
    mesh.face_vertex_indices.drain(..4);
    mesh
}

/// A closed pentagonal prism: two pentagons and five quads, outward.
pub fn pentagonal_prism() -> ControlMesh {
    let ring = |z: f32| {
        (0..5).map(move |i| {
            let a = i as f32 * std::f32::consts::TAU / 5.0;
            Vec3::new(a.cos(), a.sin(), z)
        })
    };
    let positions = ring(0.0).chain(ring(1.0)).collect();
    let mut face_vertex_indices = vec![4, 3, 2, 1, 0, 5, 6, 7, 8, 9];
    for i in 0..5 {
        let j = (i + 1) % 5;
        face_vertex_indices.extend([i, j, j + 5, i + 5]);
    }
    ControlMesh { positions, face_vertex_counts: vec![5, 5, 4, 4, 4, 4, 4], face_vertex_indices }
}
