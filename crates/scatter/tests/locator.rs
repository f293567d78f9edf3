use glam::{Vec2, Vec3};
use proptest::prelude::*;
use strata_mesh::{TriMesh, height_grid};
use strata_scatter::SurfaceLocator;

const SLOPE: (f32, f32, f32) = (0.3, -0.2, 5.0);

fn plane(x: f32, y: f32) -> f32 {
    SLOPE.0 * x + SLOPE.1 * y + SLOPE.2
}

fn plane_grid() -> TriMesh {
    height_grid((-10.0, -5.0), (20.0, 10.0), (40, 20), plane)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn a_planar_grid_gives_the_analytic_height_and_normal(x in -10.0f32..=10.0, y in -5.0f32..=5.0) {
        let mesh = plane_grid();
        let locator = SurfaceLocator::new(&mesh);
        let hit = locator.locate(Vec2::new(x, y)).expect("inside the grid");
        prop_assert_eq!(hit.position.truncate(), Vec2::new(x, y));
        prop_assert!((hit.position.z - plane(x, y)).abs() < 1e-4, "{} vs {}", hit.position.z, plane(x, y));
        let expected = Vec3::new(-SLOPE.0, -SLOPE.1, 1.0).normalize();
        prop_assert!((hit.normal - expected).length() < 1e-5, "normal {}", hit.normal);
        // The reported triangle really lies under the point.
        let [a, b, c] = mesh.triangles[hit.triangle as usize].map(|i| mesh.positions[i as usize].truncate());
        let p = Vec2::new(x, y);
        let lo = a.min(b).min(c) - Vec2::splat(1e-4);
        let hi = a.max(b).max(c) + Vec2::splat(1e-4);
        prop_assert!(p.cmpge(lo).all() && p.cmple(hi).all());
    }

    #[test]
    fn outside_the_grid_is_none(x in -30.0f32..30.0, y in -30.0f32..30.0) {
        prop_assume!(!(-10.0..=10.0).contains(&x) || !(-5.0..=5.0).contains(&y));
        let locator = SurfaceLocator::new(&plane_grid());
        prop_assert!(locator.locate(Vec2::new(x, y)).is_none());
    }
}

#[test]
fn vertices_edges_and_corners_are_hit() {
    let mesh = height_grid((0.0, 0.0), (4.0, 4.0), (4, 4), |x, y| (x * 1.3).sin() + y * y * 0.1);
    let locator = SurfaceLocator::new(&mesh);
    for p in &mesh.positions {
        let hit = locator.locate(p.truncate()).expect("every vertex is on the mesh");
        assert!((hit.position.z - p.z).abs() < 1e-5, "at {p}: {}", hit.position.z);
    }
    // Midpoints of edges and the extreme corners.
    for xy in [Vec2::new(0.5, 0.0), Vec2::new(4.0, 2.5), Vec2::new(1.5, 1.5), Vec2::new(4.0, 4.0)] {
        assert!(locator.locate(xy).is_some(), "{xy}");
    }
}

#[test]
fn highest_surface_wins_and_normals_face_up() {
    // A low grid and a higher one over part of it, wound clockwise (facing down).
    let low = height_grid((0.0, 0.0), (10.0, 10.0), (10, 10), |_, _| 0.0);
    let mut high = height_grid((2.0, 2.0), (4.0, 4.0), (4, 4), |x, _| 3.0 + 0.5 * x);
    high.triangles.iter_mut().for_each(|t| t.swap(1, 2));
    let offset = low.positions.len() as u32;
    let mesh = TriMesh {
        positions: low.positions.iter().chain(&high.positions).copied().collect(),
        triangles: low.triangles.iter().copied().chain(high.triangles.iter().map(|t| t.map(|i| i + offset))).collect(),
        ..TriMesh::default()
    };
    let locator = SurfaceLocator::new(&mesh);
    let hit = locator.locate(Vec2::new(3.0, 3.0)).unwrap();
    assert!((hit.position.z - 4.5).abs() < 1e-5);
    assert!(hit.triangle as usize >= low.triangles.len());
    let expected = Vec3::new(-0.5, 0.0, 1.0).normalize();
    assert!((hit.normal - expected).length() < 1e-5, "{}", hit.normal);
    let hit = locator.locate(Vec2::new(8.0, 8.0)).unwrap();
    assert_eq!(hit.position.z, 0.0);
    assert_eq!(hit.normal, Vec3::Z);
}

#[test]
fn holes_and_empty_meshes_miss() {
    let mut mesh = height_grid((0.0, 0.0), (4.0, 4.0), (4, 4), |_, _| 1.0);
    // Remove both triangles of the cell [1, 2] x [1, 2].
    let cell = 4 + 1;
    mesh.triangles.drain(2 * cell..2 * cell + 2);
    let locator = SurfaceLocator::new(&mesh);
    assert!(locator.locate(Vec2::new(1.5, 1.5)).is_none());
    assert!(locator.locate(Vec2::new(2.5, 1.5)).is_some());

    let empty = SurfaceLocator::new(&TriMesh::default());
    assert!(empty.locate(Vec2::ZERO).is_none());
    // Only vertical walls: nothing a vertical line can meet at a point.
    let wall = TriMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 0.0, 1.0)],
        triangles: vec![[0, 1, 2]],
        ..TriMesh::default()
    };
    assert!(SurfaceLocator::new(&wall).locate(Vec2::new(0.5, 0.0)).is_none());
}
