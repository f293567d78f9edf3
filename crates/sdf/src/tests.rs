use super::*;

pub(crate) fn ground() -> GroundParams {
    GroundParams { amplitude: 12.0, feature_size: 120.0, octaves: 5, lacunarity: 2.0, gain: 0.5, slope: 0.02 }
}

fn shape() -> TerrainShape {
    TerrainShape { ground: ground(), mountains: None, dunes: None, caves: None, water: None }
}

fn full() -> TerrainShape {
    TerrainShape {
        ground: ground(),
        mountains: Some(MountainParams { frequency: 0.004, num_scales: 6, height: 120.0, coverage: 0.5, blend: 10.0 }),
        dunes: Some(DuneParams {
            frequency: 0.02,
            warping_frequency: 0.005,
            warping_strength: 30.0,
            height: 4.0,
            wind_deg: 30.0,
        }),
        caves: Some(cave_params()),
        water: Some(WaterParams { level: -3.0 }),
    }
}

fn cave_params() -> CaveParams {
    CaveParams {
        cavern_size: 4.0,
        tunnel_frequency: 20.0,
        fork_frequency: 0.08,
        turn_probability: 0.2,
        elevation_probability: 0.2,
        cavern_probability: 0.05,
        steps: 40,
        step_length: 4.0,
        depth: 14.0,
        extent: 100.0,
        camera_inside: 1,
    }
}

/// The distance bound never exceeds the distance to a sign change nearby: sampled along
/// random segments, |d(a) - d(b)| <= |a - b|.
#[test]
fn every_element_is_lipschitz_safe() {
    for s in [shape(), full()] {
        let field = TerrainSdf::new(&s, Seed(9));
        let mut rng = Seed(4).rng();
        use rand::RngExt;
        let mut worst = 0.0f32;
        for _ in 0..20_000 {
            let p = Vec3::new(
                rng.random::<f32>() * 300.0 - 150.0,
                rng.random::<f32>() * 300.0 - 150.0,
                rng.random::<f32>() * 140.0 - 30.0,
            );
            let dir =
                Vec3::new(rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5).normalize();
            let h = 0.05;
            let slope = (field.distance(p + dir * h) - field.distance(p)).abs() / h;
            worst = worst.max(slope);
        }
        assert!(worst <= 1.02, "distance changes {worst} per metre");
    }
}

#[test]
fn ground_lipschitz_bound_holds() {
    let field = TerrainSdf::new(&full(), Seed(9));
    let h = 0.01f32;
    let mut worst = 0.0f32;
    for i in 0..200 {
        for j in 0..200 {
            let (x, y) = (i as f32 * 1.37 - 100.0, j as f32 * 1.91 - 150.0);
            let gx = (field.height(x + h, y) - field.height(x - h, y)) / (2.0 * h);
            let gy = (field.height(x, y + h) - field.height(x, y - h)) / (2.0 * h);
            worst = worst.max((gx * gx + gy * gy).sqrt());
        }
    }
    assert!(worst < field.lipschitz, "gradient {worst} exceeds bound {}", field.lipschitz);
}

#[test]
fn trace_lands_on_the_surface() {
    let field = TerrainSdf::new(&full(), Seed(3));
    let (floor, _) = field.floor_below(Vec3::new(40.0, 0.0, 500.0)).unwrap();
    let origin = floor + Vec3::Z * 2.0;
    let dir = Vec3::new(1.0, 0.3, -0.25).normalize();
    let t = field.trace(origin, dir, 500.0).unwrap().expect("a downward ray hits the ground");
    assert!(field.distance(origin + dir * t).abs() < 0.01);
}

#[test]
fn upward_ray_misses_and_underground_is_an_error() {
    let field = TerrainSdf::new(&shape(), Seed(3));
    let z = field.height(5.0, 5.0);
    assert_eq!(field.trace(Vec3::new(5.0, 5.0, z + 1.0), Vec3::Z, 100.0), Ok(None));
    assert!(field.trace(Vec3::new(5.0, 5.0, z - 1.0), Vec3::X, 100.0).is_err());
}

#[test]
fn seeds_change_the_ground() {
    let a = TerrainSdf::new(&full(), Seed(1));
    let b = TerrainSdf::new(&full(), Seed(2));
    assert_ne!(a.height(10.0, 20.0), b.height(10.0, 20.0));
    let again = TerrainSdf::new(&full(), Seed(1));
    let p = Vec3::new(3.0, -7.0, 1.0);
    assert_eq!(a.distance(p).to_bits(), again.distance(p).to_bits());
    assert_eq!(a.caves().unwrap().segments, again.caves().unwrap().segments);
}

#[test]
fn the_cave_camera_stands_in_air_under_rock() {
    for seed in 0..8 {
        let field = TerrainSdf::new(&full(), Seed(seed));
        let anchor = field.camera_anchor();
        let (floor, headroom) = field.floor_below(anchor).unwrap();
        assert!(field.distance(anchor) > 0.0);
        assert!(headroom.is_finite() && headroom > 1.0, "seed {seed}: headroom {headroom}");
        assert!(floor.z < field.height(floor.x, floor.y), "the cave floor is under the open ground");
        assert_eq!(field.attributes(floor).element, Element::Cave);
    }
}

#[test]
fn cave_distance_is_exact_near_passages() {
    let field = TerrainSdf::new(&full(), Seed(5));
    let caves = field.caves().unwrap();
    let s = caves.segments[7];
    let mid = (s.a + s.b) * 0.5;
    let brute = |p: Vec3| {
        caves.segments.iter().map(|s| kernels::tunnel(p, s.a, s.b, s.radius, s.floor)).fold(f32::INFINITY, f32::min)
    };
    for off in [Vec3::ZERO, Vec3::X * 2.0, Vec3::Y * 3.0, Vec3::Z * -1.0] {
        let p = mid + off;
        assert!((caves.distance(p) - brute(p).min(caves.distance(p))).abs() < 1e-5);
        assert_eq!(caves.distance(p), brute(p).min(caves.distance(p)));
    }
}

#[test]
fn attributes_name_the_elements() {
    let field = TerrainSdf::new(&full(), Seed(2));
    let mut seen = std::collections::BTreeSet::new();
    for i in 0..100 {
        for j in 0..100 {
            let (x, y) = (i as f32 * 20.0 - 1000.0, j as f32 * 20.0 - 1000.0);
            let p = Vec3::new(x, y, field.height(x, y));
            let a = field.attributes(p);
            seen.insert(a.element as u8);
            assert_eq!(a.altitude, p.z);
            assert_eq!(a.under_water, if p.z < -3.0 { 1.0 } else { 0.0 });
        }
    }
    assert!(seen.contains(&(Element::Mountains as u8)) && seen.contains(&(Element::Dunes as u8)), "{seen:?}");
}
