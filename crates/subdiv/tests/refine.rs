//! Refinement against known Catmull-Clark behaviour.

mod common;

use std::collections::BTreeSet;

use common::{cube, flat, grid, open_pyramid, pentagonal_prism, pyramid};
use glam::{Vec2, Vec3};
use strata_subdiv::{ControlMesh, MAX_LEVEL, SubdivError, level_for, refine};

fn close(a: Vec3, b: Vec3, tolerance: f32) -> bool {
    (a - b).abs().max_element() <= tolerance
}

/// (vertices, edges, faces, face-vertices) of a cage.
fn counts(mesh: &ControlMesh) -> (usize, usize, usize, usize) {
    let mut edges = BTreeSet::new();
    let mut start = 0;
    for &count in &mesh.face_vertex_counts {
        let face = &mesh.face_vertex_indices[start..start + count as usize];
        for (j, &a) in face.iter().enumerate() {
            let b = face[(j + 1) % face.len()];
            edges.insert((a.min(b), a.max(b)));
        }
        start += count as usize;
    }
    (mesh.positions.len(), edges.len(), mesh.face_vertex_counts.len(), mesh.face_vertex_indices.len())
}

#[test]
fn vertex_and_face_counts_follow_the_refinement_formulas() {
    for mesh in [cube(), grid(3), pyramid(), open_pyramid(), pentagonal_prism()] {
        let (mut v, mut e, mut f, fv) = counts(&mesh);
        // One level: a vertex per vertex, edge and face; each polygon of n sides becomes n quads.
        let (v1, e1, f1) = (v + e + f, 2 * e + fv, fv);
        (v, e, f) = (v1, e1, f1);
        for level in 1..=3 {
            let refined = refine(&mesh, level, &[], &[]).unwrap();
            assert_eq!(refined.positions.len(), v, "vertices at level {level}");
            assert_eq!(refined.face_vertex_counts.len(), f, "faces at level {level}");
            assert!(refined.face_vertex_counts.iter().all(|&c| c == 4));
            assert_eq!(refined.face_vertex_indices.len(), 4 * f);
            assert_eq!(refined.normals.len(), v);
            assert_eq!(refined.face_parent.len(), f);
            (v, e, f) = (v + e + f, 2 * e + 4 * f, 4 * f);
        }
    }
}

#[test]
fn level_zero_keeps_the_cage_topology() {
    let mesh = pyramid();
    let refined = refine(&mesh, 0, &[], &[]).unwrap();
    assert_eq!(refined.face_vertex_counts, mesh.face_vertex_counts);
    assert_eq!(refined.face_vertex_indices, mesh.face_vertex_indices);
    assert_eq!(refined.face_parent, vec![0, 1, 2, 3, 4]);
}

#[test]
fn cube_limit_matches_the_catmull_clark_limit_rules() {
    // A cube corner (valence 3): (n^2 v + 4 sum(edge neighbours) + sum(face opposites)) /
    // (n (n + 5)) = 12/24 of the corner: (±0.25, ±0.25, ±0.25).
    let refined = refine(&cube(), 0, &[], &[]).unwrap();
    for (p, cage) in refined.positions.iter().zip(cube().positions) {
        assert!(close(*p, cage * 0.5, 1e-5), "corner limit {p} for cage {cage}");
    }
    // The centre of the +x face after one level is regular: the same rule with n = 4 on the
    // level-1 points gives x = 34/81.
    let refined = refine(&cube(), 1, &[], &[]).unwrap();
    let centre = refined.positions.iter().find(|p| p.x > 0.3 && p.y.abs() < 1e-6 && p.z.abs() < 1e-6);
    assert!(close(*centre.expect("a +x face centre"), Vec3::new(34.0 / 81.0, 0.0, 0.0), 1e-5));
}

#[test]
fn cube_limit_is_inside_symmetric_and_faces_out() {
    let refined = refine(&cube(), 3, &[], &[]).unwrap();
    let points = &refined.positions;
    for (p, n) in points.iter().zip(&refined.normals) {
        assert!(p.abs().max_element() < 0.5 && p.length() > 0.25, "limit point {p} off the cube's limit");
        assert!((n.length() - 1.0).abs() < 1e-5 && n.dot(p.normalize()) > 0.5, "normal {n} at {p}");
    }
    // Mirror symmetry in each axis and the diagonal swap.
    let mirrors: [fn(Vec3) -> Vec3; 4] = [
        |p| Vec3::new(-p.x, p.y, p.z),
        |p| Vec3::new(p.x, -p.y, p.z),
        |p| Vec3::new(p.x, p.y, -p.z),
        |p| Vec3::new(p.y, p.x, p.z),
    ];
    for mirror in mirrors {
        for p in points {
            assert!(points.iter().any(|q| close(*q, mirror(*p), 1e-5)), "no mirror image of {p}");
        }
    }
    // By symmetry the corner normal is the diagonal.
    let corner = points.iter().position(|p| close(*p, Vec3::splat(0.25), 1e-5)).unwrap();
    assert!(close(refined.normals[corner], Vec3::splat(3f32.sqrt().recip()), 1e-4));
}

#[test]
fn limit_points_lie_near_the_refined_points_on_mixed_cages() {
    // The refined (not limit) points converge to the limit surface too; a wrong parametric
    // location of a vertex (ptex face, s, t) would put its limit point far from them.
    for mesh in [pyramid(), cube(), open_pyramid(), pentagonal_prism()] {
        // The gap shrinks as the square of the edge: x 1/4 a level (x 0.32 next to the prism's
        // valence-5 points; measured 0.18, 0.043, 0.011, 0.0026 on the pyramid). A misplaced
        // vertex would leave an O(edge) gap, shrinking x 1/2.
        let cage = flat(&mesh.positions);
        let mut previous = f32::MAX;
        for level in 1..=4 {
            let refined = refine(&mesh, level, &[(3, &cage)], &[]).unwrap();
            let mut worst = 0f32;
            for (v, p) in refined.positions.iter().enumerate() {
                let q = Vec3::from_slice(&refined.vertex[0][3 * v..]);
                worst = worst.max((*p - q).abs().max_element());
            }
            assert!(worst < 0.4 * previous && worst < 1.0 / 4f32.powi(level as i32), "level {level}: gap {worst}");
            previous = worst;
        }
    }
}

#[test]
fn a_planar_grid_stays_planar_and_keeps_its_corners() {
    let mesh = grid(4);
    let refined = refine(&mesh, 3, &[], &[]).unwrap();
    for (p, n) in refined.positions.iter().zip(&refined.normals) {
        assert!(p.z.abs() < 1e-6, "{p} left the plane");
        assert!(p.x >= -1e-6 && p.x <= 4.0 + 1e-6 && p.y >= -1e-6 && p.y <= 4.0 + 1e-6, "{p} left the grid");
        assert!(close(*n, Vec3::Z, 1e-5), "normal {n} at {p}");
    }
    // Edge-and-corner boundaries: the limit surface interpolates the cage's corners.
    for corner in [Vec3::ZERO, Vec3::new(4.0, 0.0, 0.0), Vec3::new(4.0, 4.0, 0.0), Vec3::new(0.0, 4.0, 0.0)] {
        assert!(refined.positions.iter().any(|p| close(*p, corner, 1e-6)), "corner {corner} lost");
    }
}

#[test]
fn face_varying_values_are_bilinear_in_each_cage_face_and_parents_are_right() {
    // On a regular grid the refined (vertex-rule) points are the exact dyadic grid points, so
    // they say where in its cage face each refined corner lies.
    let mesh = grid(3);
    let cage = flat(&mesh.positions);
    // Per face-vertex values that are not an affine function: each face gets its own corners, so
    // every edge is a seam and "linear boundaries" is bilinear within each face.
    let corner_values = |face: usize| -> [Vec2; 4] {
        let f = face as f32;
        [Vec2::new(f, 0.0), Vec2::new(f + 1.0, 0.5 * f), Vec2::new(3.0 - f, 2.0), Vec2::new(0.25 * f, -1.0)]
    };
    let uvs: Vec<f32> = (0..9).flat_map(|f| corner_values(f).into_iter().flat_map(|v| v.to_array())).collect();
    let refined = refine(&mesh, 2, &[(3, &cage)], &[(2, &uvs)]).unwrap();
    let points = &refined.vertex[0];
    for (face, &parent) in refined.face_parent.iter().enumerate() {
        let [c0, c1, c2, c3] = corner_values(parent as usize);
        let origin = Vec2::new((parent % 3) as f32, (parent / 3) as f32);
        for j in 0..4 {
            let vertex = refined.face_vertex_indices[4 * face + j] as usize;
            let st = Vec2::new(points[3 * vertex], points[3 * vertex + 1]) - origin;
            assert!(st.min_element() >= -1e-6 && st.max_element() <= 1.0 + 1e-6, "face {face} not in {parent}");
            let expected = c0.lerp(c1, st.x).lerp(c3.lerp(c2, st.x), st.y);
            let got = Vec2::from_slice(&refined.face_varying[0][(4 * face + j) * 2..]);
            assert!((got - expected).abs().max_element() < 1e-5, "face {face} corner {j}: {got} vs {expected}");
        }
    }
}

#[test]
fn vertex_primvars_of_any_width_refine_with_the_vertex_rules() {
    // A constant refines to itself; a linear function of position stays that function of the
    // refined points (Catmull-Clark reproduces affine data).
    let mesh = pyramid();
    let constant = vec![7.0f32; 5 * 5];
    let linear: Vec<f32> = mesh.positions.iter().map(|p| 2.0 * p.x - p.z).collect();
    let cage = flat(&mesh.positions);
    let refined = refine(&mesh, 2, &[(5, &constant), (1, &linear), (3, &cage)], &[]).unwrap();
    assert!(refined.vertex[0].iter().all(|&c| (c - 7.0).abs() < 1e-5));
    for (v, &l) in refined.vertex[1].iter().enumerate() {
        let p = Vec3::from_slice(&refined.vertex[2][3 * v..]);
        assert!((l - (2.0 * p.x - p.z)).abs() < 1e-5);
    }
}

#[test]
fn bad_input_names_what_and_where() {
    let mut out_of_range = cube();
    out_of_range.face_vertex_indices[5] = 8;
    let error = refine(&out_of_range, 1, &[], &[]).unwrap_err();
    assert!(matches!(error, SubdivError::IndexOutOfRange { face: 1, corner: 5, index: 8, vertices: 8 }));
    assert!(error.to_string().contains("face 1"), "{error}");

    let mut short = cube();
    short.face_vertex_indices.pop();
    assert!(matches!(refine(&short, 1, &[], &[]), Err(SubdivError::CountMismatch { .. })));

    let too_high = refine(&cube(), MAX_LEVEL + 1, &[], &[]).unwrap_err();
    assert_eq!(too_high, SubdivError::LevelTooHigh { level: MAX_LEVEL + 1, max: MAX_LEVEL });

    let mut unused = cube();
    unused.positions.push(Vec3::ONE);
    assert_eq!(refine(&unused, 1, &[], &[]).unwrap_err(), SubdivError::UnusedVertex { index: 8 });

    let mut sliver = grid(1);
    sliver.face_vertex_counts = vec![2, 2];
    assert!(matches!(refine(&sliver, 1, &[], &[]), Err(SubdivError::FaceTooSmall { face: 0, count: 2 })));

    let mut repeated = grid(1);
    repeated.face_vertex_indices[2] = 0;
    assert!(refine(&repeated, 1, &[], &[]).is_err());

    let mut nan = cube();
    nan.positions[3].y = f32::NAN;
    assert!(matches!(refine(&nan, 1, &[], &[]), Err(SubdivError::NotFinite { index: 3, .. })));

    let wrong = [0.0f32; 10];
    let error = refine(&cube(), 1, &[(2, &wrong)], &[]).unwrap_err();
    assert_eq!(error.to_string(), "subdiv: vertex primvar 0 (width 2) has 10 values, expected 16");
    assert!(matches!(refine(&cube(), 1, &[], &[(2, &wrong)]), Err(SubdivError::CountMismatch { .. })));
    assert!(matches!(refine(&cube(), 1, &[(0, &[])], &[]), Err(SubdivError::ZeroWidth { .. })));
}

#[test]
fn the_same_cage_refines_to_the_same_bits() {
    let mesh = pyramid();
    let uvs: Vec<f32> = (0..2 * mesh.face_vertex_indices.len()).map(|i| (i % 7) as f32 * 0.1).collect();
    let cage = flat(&mesh.positions);
    let a = refine(&mesh, 3, &[(3, &cage)], &[(2, &uvs)]).unwrap();
    let b = refine(&mesh, 3, &[(3, &cage)], &[(2, &uvs)]).unwrap();
    assert_eq!(a, b);
}

#[test]
fn level_for_halves_the_edge_per_level_and_clamps() {
    // 0.1 m at 10 m through a 1000 px focal length is 10 px: 5, 2.5, 1.25 px at levels 1..3.
    assert_eq!(level_for(0.1, 10.0, 1000.0, 2.0, 6), 3);
    assert_eq!(level_for(0.1, 10.0, 1000.0, 10.0, 6), 0);
    assert_eq!(level_for(0.1, 10.0, 1000.0, 2.0, 2), 2);
    assert_eq!(level_for(0.1, 0.0, 1000.0, 2.0, 5), 5);
    assert_eq!(level_for(0.1, f32::NAN, 1000.0, 2.0, 4), 4);
    let mut previous = u32::MAX;
    for step in 1..=200 {
        let level = level_for(0.1, step as f32 * 0.25, 1000.0, 2.0, 6);
        assert!(level <= previous && level <= 6, "level {level} at step {step}");
        previous = level;
    }
    assert_eq!(previous, 0);
}

#[test]
fn a_grid_refined_past_one_stencil_batch_keeps_every_point() {
    // 66049 refined vertices: more than one batch of 65536 limit stencils. On a uniform planar
    // grid the limit of the refined points is the points themselves (affine reproduction), so
    // any vertex mixed up between batches shows.
    let mesh = grid(32);
    let cage = flat(&mesh.positions);
    let refined = refine(&mesh, 3, &[(3, &cage)], &[]).unwrap();
    assert_eq!(refined.positions.len(), 257 * 257);
    for (v, (p, n)) in refined.positions.iter().zip(&refined.normals).enumerate() {
        let q = Vec3::from_slice(&refined.vertex[0][3 * v..]);
        assert!(close(*p, q, 1e-4) && close(*n, Vec3::Z, 1e-5), "vertex {v}: limit {p}, refined {q}, normal {n}");
    }
}

#[test]
fn welded_uvs_are_smoothed_inside_and_linear_along_seams_and_boundaries() {
    // A 4x4 grid with u = x^2 (+ 10 right of a seam at x = 2) and v = y, one level. Corners that
    // share a vertex and a value are one OpenSubdiv face-varying value.
    let mesh = grid(4);
    let cage = flat(&mesh.positions);
    let mut uvs = Vec::new();
    for (corner, &vertex) in mesh.face_vertex_indices.iter().enumerate() {
        let p = mesh.positions[vertex as usize];
        let right = (corner / 4) % 4 >= 2;
        uvs.extend([p.x * p.x + if right { 10.0 } else { 0.0 }, p.y]);
    }
    let refined = refine(&mesh, 1, &[(3, &cage)], &[(2, &uvs)]).unwrap();
    let mut seen = 0;
    for (face, &parent) in refined.face_parent.iter().enumerate() {
        let right = parent % 4 >= 2;
        for j in 0..4 {
            let vertex = refined.face_vertex_indices[4 * face + j] as usize;
            let p = Vec3::from_slice(&refined.vertex[0][3 * vertex..]);
            let uv = Vec2::from_slice(&refined.face_varying[0][(4 * face + j) * 2..]);
            let expected = if close(p, Vec3::new(1.0, 2.0, 0.0), 1e-6) {
                // Inside an island: the cubic B-spline vertex rule, (f(0) + 6 f(1) + f(2)) / 8.
                Some(Vec2::new(1.25, 2.0))
            } else if close(p, Vec3::new(2.0, 2.0, 0.0), 1e-6) {
                // On the seam each side keeps its own value.
                Some(Vec2::new(if right { 14.0 } else { 4.0 }, 2.0))
            } else if close(p, Vec3::new(2.5, 0.0, 0.0), 1e-6) {
                // Along the open boundary: the mean of the edge's ends.
                Some(Vec2::new(0.5 * (14.0 + 19.0), 0.0))
            } else {
                None
            };
            if let Some(expected) = expected {
                assert!((uv - expected).abs().max_element() < 1e-5, "at {p} (face {face}): {uv} vs {expected}");
                seen += 1;
            }
        }
    }
    // (1, 2) and (2, 2) are corners of 4 refined faces each, (2.5, 0) of 2.
    assert_eq!(seen, 10);
}

#[test]
fn seamless_face_varying_values_refine_like_vertex_values() {
    // With every corner at a vertex sharing its value, a closed cage has no face-varying
    // boundary, so OpenSubdiv's face-varying rules are its vertex rules: the two must agree
    // corner by corner, which also shows both refiners order their faces alike.
    for mesh in [pyramid(), pentagonal_prism()] {
        // Six floats a value: wider than one OpenSubdiv tuple (4).
        let g = |p: Vec3| [p.x + 2.0 * p.z, p.y * p.y, 1.0, p.x, p.y * p.z, -p.z];
        let per_vertex: Vec<f32> = mesh.positions.iter().flat_map(|&p| g(p)).collect();
        let per_corner: Vec<f32> =
            mesh.face_vertex_indices.iter().flat_map(|&v| g(mesh.positions[v as usize])).collect();
        let refined = refine(&mesh, 2, &[(6, &per_vertex)], &[(6, &per_corner)]).unwrap();
        for (corner, &vertex) in refined.face_vertex_indices.iter().enumerate() {
            let by_vertex = &refined.vertex[0][6 * vertex as usize..6 * vertex as usize + 6];
            let by_corner = &refined.face_varying[0][6 * corner..6 * corner + 6];
            for (a, b) in by_vertex.iter().zip(by_corner) {
                assert!((a - b).abs() < 1e-5, "corner {corner}: {by_vertex:?} vs {by_corner:?}");
            }
        }
    }
}

#[test]
fn a_tip_collapsed_to_one_point_still_gets_unit_normals() {
    // A lofted part whose last cross-section shrinks to a point (a claw, a horn): eight distinct
    // cage vertices at one position, where the limit tangents vanish.
    let ring = |z: f32, r: f32| {
        (0..8).map(move |i| {
            let a = i as f32 * std::f32::consts::TAU / 8.0;
            Vec3::new(r * a.cos(), r * a.sin(), z)
        })
    };
    let positions: Vec<Vec3> = ring(0.0, 1.0).chain(ring(1.0, 1.0)).chain(ring(2.0, 0.0)).collect();
    let mut face_vertex_indices = Vec::new();
    for layer in 0..2 {
        for i in 0..8 {
            let (a, b) = (layer * 8 + i, layer * 8 + (i + 1) % 8);
            face_vertex_indices.extend([a, b, b + 8, a + 8]);
        }
    }
    let mesh = ControlMesh { positions, face_vertex_counts: vec![4; 16], face_vertex_indices };
    let refined = refine(&mesh, 2, &[], &[]).unwrap();
    for (p, n) in refined.positions.iter().zip(&refined.normals) {
        assert!(n.is_finite() && (n.length() - 1.0).abs() < 1e-4, "normal {n} at {p}");
        if p.z > 1.999 {
            // Each of the eight tip vertices takes the normal of its own refined faces (its
            // sector of the cone), so up and out, not straight up.
            assert!(n.z > 0.5, "tip normal {n} at {p}");
        } else if p.z < 1.0 {
            assert!(Vec2::new(n.x, n.y).dot(Vec2::new(p.x, p.y)) > 0.0, "normal {n} at {p} faces in");
        }
    }
}
