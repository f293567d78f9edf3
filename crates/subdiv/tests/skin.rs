//! Skin weights through the refinement.

mod common;

use common::{flat, grid, pyramid};
use strata_subdiv::{SubdivError, refine, refine_skin};

#[test]
fn refined_weights_keep_k_influences_that_sum_to_one() {
    // Every cage vertex of a 6x6 grid feels 3 of 7 joints, so refined vertices see more.
    let mesh = grid(6);
    let k = 3;
    let mut indices = Vec::new();
    let mut weights = Vec::new();
    for (v, p) in mesh.positions.iter().enumerate() {
        for j in 0..k {
            indices.push(((v + 2 * j) % 7) as u32);
            weights.push(1.0 + p.x * (j as f32 + 1.0) + 0.3 * p.y);
        }
    }
    let refined = refine_skin(&mesh, 2, k, &indices, &weights).unwrap();
    let vertices = refine(&mesh, 2, &[], &[]).unwrap().positions.len();
    assert_eq!(refined.per_point, k);
    assert_eq!(refined.joints.len(), vertices * k);
    assert_eq!(refined.weights.len(), vertices * k);
    for (v, row) in refined.weights.chunks(k).enumerate() {
        assert!((row.iter().sum::<f32>() - 1.0).abs() < 1e-5, "vertex {v}: {row:?}");
        assert!(row.windows(2).all(|w| w[0] >= w[1]) && row[k - 1] >= 0.0, "vertex {v}: {row:?}");
    }
    assert!(refined.joints.iter().all(|&j| j < 7));
}

#[test]
fn a_region_bound_to_one_joint_stays_bound_to_it() {
    // Left half of an 8x8 grid fully on joint 3; the right half shared by joints 1 and 40.
    let mesh = grid(8);
    let k = 2;
    let mut indices = Vec::new();
    let mut weights = Vec::new();
    for p in &mesh.positions {
        if p.x <= 4.0 {
            indices.extend([3, 0]);
            weights.extend([1.0, 0.0]);
        } else {
            indices.extend([1, 40]);
            weights.extend([0.5, 0.5]);
        }
    }
    let level = 2;
    let refined = refine_skin(&mesh, level, k, &indices, &weights).unwrap();
    let cage = flat(&mesh.positions);
    let points = &refine(&mesh, level, &[(3, &cage)], &[]).unwrap().vertex[0];
    let mut inside = 0;
    for v in 0..points.len() / 3 {
        // A refined vertex's stencil reaches about one cage ring out.
        let x = points[3 * v];
        let (joints, weights) = (&refined.joints[k * v..k * v + k], &refined.weights[k * v..k * v + k]);
        if x < 2.9 {
            assert_eq!((joints[0], weights[0], weights[1]), (3, 1.0, 0.0), "vertex {v} at x = {x}");
            inside += 1;
        } else if x > 6.1 {
            assert_eq!(joints, [1, 40], "vertex {v} at x = {x}");
            assert!((weights[0] - 0.5).abs() < 1e-6 && (weights[1] - 0.5).abs() < 1e-6);
        }
    }
    assert!(inside > 100, "{inside} vertices in the bound region");
}

#[test]
fn bad_skin_input_is_an_error() {
    let mesh = pyramid();
    let indices = [0u32; 10];
    let error = refine_skin(&mesh, 1, 2, &indices, &[0.5; 8]).unwrap_err();
    assert_eq!(error.to_string(), "subdiv: joint_weights (2 per vertex) has 8 values, expected 10");
    assert!(matches!(refine_skin(&mesh, 1, 0, &[], &[]), Err(SubdivError::ZeroWidth { .. })));
    let mut weights = [0.5f32; 10];
    weights[3] = -1.0;
    assert!(refine_skin(&mesh, 1, 2, &indices, &weights).unwrap_err().to_string().contains("joint weight 3"));
    let mut weights = [0.5f32; 10];
    weights[4] = 0.0;
    weights[5] = 0.0;
    assert!(refine_skin(&mesh, 1, 2, &indices, &weights).unwrap_err().to_string().contains("cage vertex 2"));
}
