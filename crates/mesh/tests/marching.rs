//! Meshers against analytic fields: watertight, manifold, no NaN, vertices on the zero set,
//! and per-pixel depth against sphere tracing.

use glam::Vec3;
use proptest::prelude::*;
use strata_mesh::marching::edge_nodes;
use strata_mesh::raycast::{depth_error, depth_image, reference_depths};
use strata_mesh::spherical::uniform_marching_cubes_in_view;
use strata_mesh::{SphericalSettings, UniformGrid, View, spherical_marching_cubes, uniform_marching_cubes};

/// A bumpy ground with a ball floating over it: smooth, 1-Lipschitz after scaling.
fn scene(seed: f32) -> impl Fn(Vec3) -> f32 + Sync {
    move |p: Vec3| {
        let h = 0.6 * (p.x * 0.35 + seed).sin() * (p.y * 0.27 - seed).cos() + 0.02 * p.x;
        let ground = (p.z - h) / (1.0 + 0.3f32 * 0.3 + 0.02).sqrt() / 1.05;
        let ball = (p - Vec3::new(6.0 + seed, 0.5, 1.6)).length() - 1.2;
        ground.min(ball)
    }
}

fn view(pitch_deg: f32, hfov_deg: f32, w: u32, h: u32, eye: Vec3) -> View {
    let pitch = pitch_deg.to_radians();
    let forward = Vec3::new(pitch.cos(), 0.0, pitch.sin());
    let right = forward.cross(Vec3::Z).normalize();
    let up = right.cross(forward);
    let hfov = hfov_deg.to_radians();
    let vfov = 2.0 * ((0.5 * hfov).tan() * h as f32 / w as f32).atan();
    View { eye, forward, right, up, hfov, vfov, width_px: w, height_px: h }
}

fn assert_sound(m: &strata_mesh::Meshed, field: &impl Fn(Vec3) -> f32, eps: f32) {
    m.mesh.check().unwrap();
    m.mesh.check_manifold().unwrap();
    assert!(m.mesh.triangle_count() > 0);
    for p in &m.mesh.positions {
        assert!(p.is_finite());
        assert!(field(*p).abs() < eps, "vertex {p} off the surface by {}", field(*p));
    }
}

#[test]
fn uniform_sphere_is_closed() {
    let ball = |p: Vec3| p.length() - 1.0;
    let grid = UniformGrid { origin: Vec3::splat(-1.5), cell: 0.1, dims: [31; 3] };
    let m = uniform_marching_cubes(&grid, 8, &ball);
    assert_sound(&m, &ball, 0.01);
    assert_eq!(m.mesh.open_edge_count(), 0);
    // Euler characteristic of a sphere.
    let edges = m.mesh.triangle_count() * 3 / 2;
    assert_eq!(m.mesh.positions.len() as i64 - edges as i64 + m.mesh.triangle_count() as i64, 2);
    // Outward orientation: signed volume is positive and close to the ball's.
    let vol: f32 = m
        .mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.mesh.positions[i as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum();
    assert!((vol - 4.18879).abs() < 0.1, "volume {vol}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn uniform_open_edges_only_at_the_box(seed in -3.0f32..3.0, cell in 0.15f32..0.4, block in 3u32..9) {
        let f = scene(seed);
        let grid = UniformGrid { origin: Vec3::new(-4.0, -4.0, -2.0), cell, dims: [(10.0 / cell) as u32, (8.0 / cell) as u32, (6.0 / cell) as u32] };
        let m = uniform_marching_cubes(&grid, block, &f);
        assert_sound(&m, &f, cell);
        for (a, b) in m.mesh.open_edges() {
            for v in [a, b] {
                let (n0, n1) = edge_nodes(grid.dims, m.edge_keys[v as usize]);
                let on_box = (0..3).any(|ax| (n0[ax] == 0 && n1[ax] == 0) || (n0[ax] == grid.dims[ax] - 1 && n1[ax] == grid.dims[ax] - 1));
                prop_assert!(on_box, "open edge inside the box at {}", m.mesh.positions[v as usize]);
            }
        }
    }

    #[test]
    fn spherical_is_sound_and_matches_traced_depth(seed in -3.0f32..3.0, pitch in -35.0f32..-5.0, hfov in 50.0f32..130.0, ppc in 1.0f32..3.0) {
        let f = scene(seed);
        let v = view(pitch, hfov, 96, 54, Vec3::new(0.0, 0.0, 1.5));
        let s = SphericalSettings { pixels_per_cell: ppc, d_min: 0.05, d_max: 60.0, ..SphericalSettings::default() };
        let (m, _) = spherical_marching_cubes(&v, &s, &f).unwrap();
        m.mesh.check().unwrap();
        // The view domain's border is ragged (block columns end at their rays' depths), so the
        // surface may pinch where it leaves the domain; every other vertex must be manifold.
        m.mesh.check_manifold_with(true).unwrap();
        for p in &m.mesh.positions {
            let r = (*p - v.eye).length();
            prop_assert!(f(*p).abs() < r * v.pixel_angle() * ppc + 1e-4, "vertex {p} off by {}", f(*p));
        }
        let depth = depth_image(&m.mesh, &v, 0.01);
        let reference = reference_depths(&f, &v, (0.05, 60.0));
        let e = depth_error(&depth, &reference, &v, f32::INFINITY);
        prop_assert!(e.mean_depth_px < 0.5 * ppc && e.p95_px < 2.0 * ppc, "depth error {e:?}");
        prop_assert!(e.missed < 0.01, "mesh misses {} of the traced pixels", e.missed);
    }
}

/// The mesh matches the field's own depth: image-space error within a share of the cell,
/// and (almost) no pixel the field covers left empty.
fn assert_depth_matches(m: &strata_mesh::Meshed, f: &(impl Fn(Vec3) -> f32 + Sync), v: &View, s: &SphericalSettings) {
    let depth = depth_image(&m.mesh, v, 0.01);
    let e = depth_error(&depth, &reference_depths(&|p| f(p), v, (s.d_min, s.d_max)), v, f32::INFINITY);
    let ppc = s.pixels_per_cell;
    assert!(e.mean_px < 0.5 * ppc && e.p95_px < 2.0 * ppc, "depth error {e:?}");
    assert!(e.missed < 0.01, "mesh misses {} of the traced pixels", e.missed);
}

#[test]
fn wide_view_welds_its_frusta() {
    let f = scene(0.3);
    let v = view(-20.0, 150.0, 120, 40, Vec3::new(0.0, 0.0, 1.5));
    let s = SphericalSettings { pixels_per_cell: 1.5, d_min: 0.05, d_max: 40.0, ..SphericalSettings::default() };
    let (m, stats) = spherical_marching_cubes(&v, &s, &f).unwrap();
    assert!(stats.frusta >= 2);
    m.mesh.check_manifold().unwrap();
    assert_depth_matches(&m, &f, &v, &s);
}

#[test]
fn grazing_view_along_the_ground() {
    // Eye a hand's width above the ground, looking level: most rays meet the ground at a
    // few degrees, where a radial cell spans many pixels of depth.
    let f = scene(0.7);
    let eye = Vec3::new(0.0, 0.0, 0.6 * (0.7f32).sin() * (0.7f32).cos() + 0.15);
    let v = view(0.0, 60.0, 96, 54, eye);
    let s = SphericalSettings {
        pixels_per_cell: 1.5,
        d_min: 0.02,
        d_max: 50.0,
        radial_stretch: 4.0,
        ..SphericalSettings::default()
    };
    let (m, _) = spherical_marching_cubes(&v, &s, &f).unwrap();
    m.mesh.check().unwrap();
    m.mesh.check_manifold_with(true).unwrap();
    for p in &m.mesh.positions {
        let r = (*p - v.eye).length();
        assert!(
            f(*p).abs() < r * v.pixel_angle() * s.pixels_per_cell * s.radial_stretch,
            "vertex {p} off by {}",
            f(*p)
        );
    }
    assert_depth_matches(&m, &f, &v, &s);
}

#[test]
fn uniform_in_view_covers_the_view_with_less_than_the_box() {
    let f = scene(-0.4);
    let v = view(-15.0, 70.0, 96, 54, Vec3::new(0.0, 0.0, 1.5));
    let s = SphericalSettings { d_min: 0.05, d_max: 30.0, ..SphericalSettings::default() };
    let m = uniform_marching_cubes_in_view(&v, &s, 0.05, (-3.0, 4.0), &f);
    m.mesh.check().unwrap();
    let depth = depth_image(&m.mesh, &v, 0.01);
    let e = depth_error(&depth, &reference_depths(&|p| f(p), &v, (s.d_min, s.d_max)), &v, f32::INFINITY);
    assert!(e.missed < 0.01, "uniform mesh misses {} of the view", e.missed);
    // The whole box the view reaches holds far more surface than the view's wedge.
    let full = uniform_marching_cubes(
        &UniformGrid { origin: Vec3::new(-30.0, -30.0, -3.0), cell: 0.2, dims: [301, 301, 36] },
        8,
        &f,
    );
    let wedge = uniform_marching_cubes_in_view(&v, &s, 0.2, (-3.0, 4.0), &f);
    assert!(
        wedge.mesh.triangle_count() * 3 < full.mesh.triangle_count(),
        "{} vs {}",
        wedge.mesh.triangle_count(),
        full.mesh.triangle_count()
    );
}

#[test]
fn eye_inside_the_solid_is_an_error() {
    let f = scene(0.0);
    let v = view(-10.0, 60.0, 64, 36, Vec3::new(0.0, 0.0, -1.0));
    assert!(spherical_marching_cubes(&v, &SphericalSettings::default(), &f).is_err());
}

#[test]
fn eye_inside_a_hollow_sees_its_walls() {
    // A cave: the inside of a ball of air carved out of solid rock.
    let cave = |p: Vec3| 3.0 - p.length();
    let v = view(0.0, 90.0, 64, 36, Vec3::new(0.5, 0.0, 0.0));
    let s = SphericalSettings { pixels_per_cell: 2.0, d_min: 0.05, d_max: 20.0, ..SphericalSettings::default() };
    let (m, _) = spherical_marching_cubes(&v, &s, &cave).unwrap();
    m.mesh.check_manifold().unwrap();
    let depth = depth_image(&m.mesh, &v, 0.01);
    assert!(depth.iter().all(Option::is_some), "every pixel sees the cave wall");
}

#[test]
fn sheets_thinner_than_a_cell_are_kept_when_asked() {
    // A plate 1 cm thick, 5 m ahead and seen face-on, where cells are about 8 cm across.
    let scene = |p: Vec3| {
        let plate = ((p.x - 5.0).abs() - 0.005).max(p.y.abs() - 1.5).max((p.z - 1.5).abs() - 1.0);
        plate.min(p.z)
    };
    let v = view(0.0, 60.0, 64, 36, Vec3::new(0.0, 0.0, 1.5));
    let reference = reference_depths(&scene, &v, (0.05, 30.0));
    // The plate's inner part: its rim is a matter of a cell either way.
    let on_plate: Vec<usize> = (0..reference.len())
        .filter(|&k| {
            reference[k].is_some_and(|h| {
                let p = v.eye + v.pixel_ray_of(k) * h.depth;
                p.x < 5.1 && p.y.abs() < 1.3 && (p.z - 1.5).abs() < 0.8
            })
        })
        .collect();
    assert!(on_plate.len() > 200, "the plate covers {} pixels", on_plate.len());
    let covered = |thin_features: bool| {
        let s = SphericalSettings { d_min: 0.05, d_max: 30.0, thin_features, ..SphericalSettings::default() };
        let (m, _) = spherical_marching_cubes(&v, &s, &scene).unwrap();
        m.mesh.check().unwrap();
        m.mesh.check_manifold_with(true).unwrap();
        let depth = depth_image(&m.mesh, &v, 0.01);
        let near = |k: &&usize| depth[**k].is_some_and(|d| (d - reference[**k].unwrap().depth).abs() < 0.15);
        on_plate.iter().filter(near).count() as f32 / on_plate.len() as f32
    };
    let (without, with) = (covered(false), covered(true));
    assert!(with > 0.95, "with thin features the mesh shows {with} of the plate");
    assert!(without < 0.5, "without, {without} of the plate (the case should need the option)");
}
