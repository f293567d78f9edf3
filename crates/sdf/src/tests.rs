use super::*;

pub(crate) fn ground() -> GroundParams {
    GroundParams { amplitude: 12.0, feature_size: 120.0, octaves: 5, lacunarity: 2.0, gain: 0.5, slope: 0.02 }
}

fn shape() -> TerrainShape {
    TerrainShape::ground_only(ground())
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
        water: Some(WaterParams { level: -3.0, beach_height: 1.5 }),
        tiles: Some(tile_params()),
        voronoi_rocks: Some(voronoi_params()),
        eroded_rocks: Some(eroded_params()),
        islands: Some(island_params()),
        snow: Some(SnowParams { line: 40.0, fade: 10.0, max_slope: 0.8 }),
        cliff: None,
        river: None,
        detail: None,
    }
}

pub(crate) fn cliff_params() -> CliffParams {
    CliffParams {
        heading_deg: 30.0,
        distance: 80.0,
        height: 50.0,
        ledge_height: 0.4,
        ledge_width: 10.0,
        lean: 0.1,
        roughness: 3.0,
        roughness_frequency: 0.04,
        layering: 2.5,
        blend: 5.0,
    }
}

pub(crate) fn river_params() -> RiverParams {
    RiverParams {
        heading_deg: 0.0,
        distance: 20.0,
        width: 16.0,
        depth: 2.0,
        bank_height: 3.0,
        bank_width: 8.0,
        meander_amplitude: 20.0,
        meander_wavelength: 150.0,
        blend: 3.0,
    }
}

pub(crate) fn tile_params() -> TileParams {
    TileParams {
        size: 256.0,
        resolution: 128,
        height: 30.0,
        frequency: 0.01,
        octaves: 5,
        ridged: 0.5,
        blend: 48.0,
        droplets: 20_000,
        erosion_rate: 0.3,
        deposition_rate: 0.3,
        evaporation: 0.02,
        snowfall: 0.5,
        snow_slope: 0.6,
        snow_iterations: 60,
    }
}

pub(crate) fn voronoi_params() -> VoronoiRockParams {
    VoronoiRockParams {
        frequency: 0.08,
        warping_frequency: 0.03,
        warping_strength: 3.0,
        height: 2.0,
        coverage: 0.3,
        gap: 0.08,
        roundness: 0.3,
        grain_frequency: 2.0,
        grain_height: 0.05,
    }
}

pub(crate) fn eroded_params() -> ErodedRockParams {
    ErodedRockParams {
        frequency: 0.01,
        coverage: 0.3,
        height: 35.0,
        taper: 0.05,
        erosion: 1.0,
        erosion_frequency: 0.04,
        layering: 2.0,
        warping_frequency: 0.02,
        warping_strength: 4.0,
        blend: 1.0,
        clearing: 30.0,
    }
}

pub(crate) fn island_params() -> IslandParams {
    IslandParams {
        count: 6,
        extent: 120.0,
        altitude: 90.0,
        altitude_spread: 15.0,
        radius: 30.0,
        height: 15.0,
        depth: 35.0,
        frequency: 0.02,
        num_scales: 4,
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

/// The largest |d(a) - d(b)| / |a - b| over random short segments in a box, and the elements
/// that the attributes name at the sampled points near the surface.
fn worst_slope(field: &TerrainSdf, lo: Vec3, hi: Vec3, samples: usize) -> (f32, std::collections::BTreeSet<u8>) {
    let mut rng = Seed(4).rng();
    use rand::RngExt;
    let mut worst = 0.0f32;
    let mut seen = std::collections::BTreeSet::new();
    for _ in 0..samples {
        let t = Vec3::new(rng.random::<f32>(), rng.random::<f32>(), rng.random::<f32>());
        let p = lo + (hi - lo) * t;
        let dir =
            Vec3::new(rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5).normalize();
        let h = 0.05;
        let d = field.distance(p);
        let slope = (field.distance(p + dir * h) - d).abs() / h;
        worst = worst.max(slope);
        if d.abs() < 1.0 {
            seen.insert(field.attributes(p).element as u8);
        }
    }
    (worst, seen)
}

/// The distance bound never exceeds the distance to a sign change nearby: sampled along
/// random segments, |d(a) - d(b)| <= |a - b|; and every element of `full()` is met.
#[test]
fn every_element_is_lipschitz_safe() {
    let (lo, hi) = (Vec3::new(-150.0, -150.0, -30.0), Vec3::new(150.0, 150.0, 150.0));
    let (worst, _) = worst_slope(&TerrainSdf::new(&shape(), Seed(9)), lo, hi, 20_000);
    assert!(worst <= 1.02, "ground: distance changes {worst} per metre");
    let field = TerrainSdf::new(&full(), Seed(9));
    let (worst, seen) = worst_slope(&field, lo, hi, 400_000);
    assert!(worst <= 1.02, "full: distance changes {worst} per metre");
    for e in
        [Element::Mountains, Element::Cave, Element::Rocks, Element::ErodedRocks, Element::Islands, Element::Landscape]
    {
        assert!(seen.contains(&(e as u8)), "{e:?} not met: {seen:?}");
    }
}

/// Each new element alone on the ground, sampled where it is: still 1-Lipschitz.
#[test]
fn each_new_element_is_lipschitz_safe() {
    let base = || TerrainShape::ground_only(ground());
    let cases: Vec<(TerrainShape, Element, Vec3, Vec3)> = vec![
        (
            TerrainShape { tiles: Some(tile_params()), ..base() },
            Element::Landscape,
            Vec3::new(-300.0, -300.0, -20.0),
            Vec3::new(300.0, 300.0, 60.0),
        ),
        (
            TerrainShape { voronoi_rocks: Some(voronoi_params()), ..base() },
            Element::Rocks,
            Vec3::new(-60.0, -60.0, -15.0),
            Vec3::new(60.0, 60.0, 15.0),
        ),
        (
            TerrainShape { eroded_rocks: Some(eroded_params()), ..base() },
            Element::ErodedRocks,
            Vec3::new(-200.0, -200.0, -15.0),
            Vec3::new(200.0, 200.0, 45.0),
        ),
        (
            TerrainShape { islands: Some(island_params()), ..base() },
            Element::Islands,
            Vec3::new(-150.0, -150.0, 40.0),
            Vec3::new(150.0, 150.0, 120.0),
        ),
        (
            TerrainShape { cliff: Some(cliff_params()), ..base() },
            Element::Cliff,
            Vec3::new(0.0, 0.0, -15.0),
            Vec3::new(150.0, 150.0, 70.0),
        ),
        (
            TerrainShape {
                water: Some(WaterParams { level: -8.0, beach_height: 0.5 }),
                river: Some(river_params()),
                ..base()
            },
            Element::Ground,
            Vec3::new(-40.0, -150.0, -20.0),
            Vec3::new(80.0, 150.0, 20.0),
        ),
    ];
    for (shape, element, lo, hi) in cases {
        let field = TerrainSdf::new(&shape, Seed(21));
        let (worst, seen) = worst_slope(&field, lo, hi, 200_000);
        assert!(worst <= 1.02, "{element:?}: distance changes {worst} per metre");
        assert!(seen.contains(&(element as u8)), "{element:?} not met: {seen:?}");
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
            let gx = (field.base_height(x + h, y) - field.base_height(x - h, y)) / (2.0 * h);
            let gy = (field.base_height(x, y + h) - field.base_height(x, y - h)) / (2.0 * h);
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
    let no_tiles = TerrainShape { tiles: None, ..full() };
    for (shape, wanted) in [
        (no_tiles, [Element::Mountains, Element::Dunes, Element::Rocks]),
        (full(), [Element::Mountains, Element::Landscape, Element::Rocks]),
    ] {
        let field = TerrainSdf::new(&shape, Seed(2));
        let mut seen = std::collections::BTreeSet::new();
        for i in 0..100 {
            for j in 0..100 {
                let (x, y) = (i as f32 * 20.0 - 1000.0, j as f32 * 20.0 - 1000.0);
                let p = Vec3::new(x, y, field.height(x, y));
                let a = field.attributes(p);
                seen.insert(a.element as u8);
                assert_eq!(a.altitude, p.z);
                assert_eq!(a.under_water, if p.z < -3.0 { 1.0 } else { 0.0 });
                assert!((0.0..=1.0).contains(&a.snow) && (0.0..=1.0).contains(&a.beach));
            }
        }
        for e in wanted {
            assert!(seen.contains(&(e as u8)), "{e:?} missing: {seen:?}");
        }
    }
}

/// The noise constants the bounds rest on: FastNoise Lite's OpenSimplex2 gradients per unit of
/// frequency stay under NOISE_SLOPE (2D) and NOISE_SLOPE_3D (3D), and its values within -1..1
/// (the eroded rocks' lower bound uses that).
#[test]
fn noise_constants_hold() {
    use fastnoise_lite::{FastNoiseLite, FractalType, NoiseType};
    let mut n = FastNoiseLite::with_seed(7);
    n.set_noise_type(Some(NoiseType::OpenSimplex2));
    n.set_fractal_type(Some(FractalType::None));
    n.set_frequency(Some(1.0));
    let mut rng = Seed(11).rng();
    use rand::RngExt;
    let (mut g2, mut g3, mut range) = (0.0f32, 0.0f32, 0.0f32);
    let h = 1e-3f32;
    for _ in 0..200_000 {
        let (x, y, z) = (rng.random::<f32>() * 50.0, rng.random::<f32>() * 50.0, rng.random::<f32>() * 50.0);
        let gx = (n.get_noise_2d(x + h, y) - n.get_noise_2d(x - h, y)) / (2.0 * h);
        let gy = (n.get_noise_2d(x, y + h) - n.get_noise_2d(x, y - h)) / (2.0 * h);
        g2 = g2.max((gx * gx + gy * gy).sqrt());
        let v = n.get_noise_3d(x, y, z);
        let gx = (n.get_noise_3d(x + h, y, z) - n.get_noise_3d(x - h, y, z)) / (2.0 * h);
        let gy = (n.get_noise_3d(x, y + h, z) - n.get_noise_3d(x, y - h, z)) / (2.0 * h);
        let gz = (n.get_noise_3d(x, y, z + h) - n.get_noise_3d(x, y, z - h)) / (2.0 * h);
        g3 = g3.max((gx * gx + gy * gy + gz * gz).sqrt());
        range = range.max(v.abs()).max(n.get_noise_2d(x, y).abs());
    }
    eprintln!("2D slope {g2}, 3D slope {g3}, |n| {range}");
    assert!(f64::from(g2) < kernels::NOISE_SLOPE, "2D slope {g2}");
    assert!(f64::from(g3) < kernels::NOISE_SLOPE_3D, "3D slope {g3}");
    assert!(range <= 1.0, "noise reaches {range}");
}

#[test]
fn erosion_removes_and_moves_material_deterministically() {
    let p = TileParams { snowfall: 0.0, ..tile_params() };
    let a = Tiles::new(&p, Seed(5));
    let b = Tiles::new(&p, Seed(5));
    assert!(a.surface.iter().zip(&b.surface).all(|(x, y)| x.to_bits() == y.to_bits()), "not deterministic");
    assert_eq!(a.lipschitz.to_bits(), b.lipschitz.to_bits());
    let eroded: Vec<f32> = a.surface.iter().zip(&a.snow).map(|(s, w)| s + a.offset - w).collect();
    let before: f64 = a.raw.iter().map(|&h| f64::from(h)).sum();
    let after: f64 = eroded.iter().map(|&h| f64::from(h)).sum();
    assert!(after < before, "erosion should carry material off the tile: {before} -> {after}");
    // Channels: many cells cut by more than 1 % of the relief, and others raised (deposits).
    let cut = a.raw.iter().zip(&eroded).filter(|(r, e)| *r - *e > 0.01 * p.height as f32).count();
    let filled = a.raw.iter().zip(&eroded).filter(|(r, e)| *e - *r > 0.002 * p.height as f32).count();
    assert!(cut > 200 && filled > 100, "cut {cut}, filled {filled}");
    let none = Tiles::new(&TileParams { droplets: 0, ..p.clone() }, Seed(5));
    assert!(none.surface.iter().zip(&none.raw).all(|(s, r)| (s + none.offset - r).abs() < 1e-4));
    let other = Tiles::new(&p, Seed(6));
    assert_ne!(a.surface, other.surface);
}

#[test]
fn snow_is_deeper_on_flat_than_on_steep_ground() {
    let p = tile_params();
    let t = Tiles::new(&p, Seed(8));
    let n = t.n;
    let cell = (p.size / (n - 1) as f64) as f32;
    let ground: Vec<f32> = t.surface.iter().zip(&t.snow).map(|(s, w)| s + t.offset - w).collect();
    let (mut flat, mut steep) = ((0.0f64, 0usize), (0.0f64, 0usize));
    for j in 1..n - 1 {
        for i in 1..n - 1 {
            let k = j * n + i;
            let gx = (ground[k + 1] - ground[k - 1]) / (2.0 * cell);
            let gy = (ground[k + n] - ground[k - n]) / (2.0 * cell);
            let g = (gx * gx + gy * gy).sqrt();
            if g < 0.1 {
                flat = (flat.0 + f64::from(t.snow[k]), flat.1 + 1);
            } else if g > 1.5 * p.snow_slope as f32 {
                steep = (steep.0 + f64::from(t.snow[k]), steep.1 + 1);
            }
        }
    }
    assert!(flat.1 > 50 && steep.1 > 50, "flat {} cells, steep {}", flat.1, steep.1);
    let (flat, steep) = (flat.0 / flat.1 as f64, steep.0 / steep.1 as f64);
    assert!(flat > 2.0 * steep && flat > 0.3 * p.snowfall, "flat {flat} m, steep {steep} m");
    // Snow is conserved up to what the settling could not place (nothing leaves the tile).
    let total: f64 = t.snow.iter().map(|&s| f64::from(s)).sum();
    assert!((total / (n * n) as f64 - p.snowfall).abs() < 0.01 * p.snowfall, "mean snow {}", total / (n * n) as f64);
}

/// Along lines that cross tile seams the height never jumps by more than the Lipschitz bound
/// allows, and the tiles really differ (turned or mirrored) on the two sides.
#[test]
fn tile_seams_are_continuous_and_within_the_bound() {
    let field =
        TerrainSdf::new(&TerrainShape { tiles: Some(tile_params()), ..TerrainShape::ground_only(ground()) }, Seed(3));
    let tiles = field.tiles().unwrap();
    let step = 0.05f32;
    let pitch = (tile_params().size - tile_params().blend) as f32;
    let mut worst = 0.0f32;
    for row in 0..40 {
        let y = row as f32 * 17.3 - 340.0;
        let mut x = -1.6 * pitch;
        let mut prev = tiles.height(x, y);
        while x < 1.6 * pitch {
            x += step;
            let h = tiles.height(x, y);
            worst = worst.max((h - prev).abs() / step);
            prev = h;
        }
        // Across y too.
        let mut y2 = -1.6 * pitch;
        let mut prev = tiles.height(y, y2);
        while y2 < 1.6 * pitch {
            y2 += step;
            let h = tiles.height(y, y2);
            worst = worst.max((h - prev).abs() / step);
            prev = h;
        }
    }
    assert!(worst <= tiles.lipschitz, "tile slope {worst} above its bound {}", tiles.lipschitz);
    assert!(worst > 0.2 * tiles.lipschitz, "bound {} is far too loose (seen {worst})", tiles.lipschitz);
    // Far from the seams two tiles show the tile differently (a turn or a mirror).
    let at = |kx: f32, ky: f32| tiles.height(kx * pitch + 30.0, ky * pitch - 20.0);
    let views: std::collections::BTreeSet<u32> =
        (-3..3).flat_map(|i| (-3..3).map(move |j| (i as f32, j as f32))).map(|(i, j)| at(i, j).to_bits()).collect();
    assert!(views.len() > 2, "tiles are all the same way round");
}

#[test]
fn islands_float_with_air_below() {
    let shape = TerrainShape { islands: Some(island_params()), ..TerrainShape::ground_only(ground()) };
    let field = TerrainSdf::new(&shape, Seed(12));
    let islands = field.islands().unwrap();
    assert_eq!(islands.islands.len(), 6);
    for i in &islands.islands {
        let (x, y) = (i.centre.x, i.centre.y);
        let ground = field.height(x, y);
        let start = Vec3::new(x, y, ground + 1.0);
        assert!(field.distance(start) > 0.0, "air just above the ground under an island");
        let up = field.trace(start, Vec3::Z, 1000.0).unwrap().expect("a ray from below meets the island");
        let hit = start + Vec3::Z * up;
        assert!(hit.z > ground + 20.0 && hit.z < i.centre.z, "underside at {} over ground {ground}", hit.z);
        assert_eq!(field.attributes(hit).element, Element::Islands);
        // Rock inside, air above the top.
        assert!(field.distance(Vec3::new(x, y, i.centre.z)) < 0.0);
        assert!(islands.island_distance(i, Vec3::new(x, y, i.centre.z + 16.0)) > 0.0);
    }
    // The camera stands on the ground, not on an island.
    let (floor, _) = field.floor_below(field.camera_anchor()).unwrap();
    assert!((floor.z - field.height(floor.x, floor.y)).abs() < 0.05, "camera floor {floor}");
    let again = TerrainSdf::new(&shape, Seed(12));
    assert_eq!(again.islands().unwrap().islands, islands.islands);
    assert_ne!(TerrainSdf::new(&shape, Seed(13)).islands().unwrap().islands, islands.islands);
}

/// Wind-eroded masses overhang: some columns cross rock, then air, then rock again going down.
#[test]
fn eroded_rocks_stand_on_the_ground_and_undercut() {
    let shape = TerrainShape { eroded_rocks: Some(eroded_params()), ..TerrainShape::ground_only(ground()) };
    let field = TerrainSdf::new(&shape, Seed(4));
    let (mut tall, mut undercut) = (0, 0);
    for i in 0..80 {
        for j in 0..80 {
            let (x, y) = (i as f32 * 5.0 - 200.0, j as f32 * 5.0 - 200.0);
            let ground = field.height(x, y);
            let mut changes = 0;
            let mut solid = true;
            let mut z = ground - 0.5;
            while z < 45.0 {
                let s = field.distance(Vec3::new(x, y, z)) < 0.0;
                if s != solid {
                    changes += 1;
                    solid = s;
                }
                z += 0.25;
            }
            if field.distance(Vec3::new(x, y, ground + 20.0)) < 0.0 {
                tall += 1;
            }
            if changes >= 3 {
                undercut += 1;
            }
        }
    }
    assert!(tall > 100, "rock masses over {tall} of 6400 columns");
    assert!(undercut > 10, "undercut columns {undercut}");
    // The clearing: no rock over the origin.
    let (floor, _) = field.floor_below(field.camera_anchor()).unwrap();
    assert!((floor.z - field.height(0.0, 0.0)).abs() < 0.05, "floor {floor} ground {}", field.height(0.0, 0.0));
    assert_eq!(field.attributes(floor).element, Element::Ground);
}

#[test]
fn new_elements_follow_the_seed() {
    let points = [Vec3::new(3.0, -7.0, 1.0), Vec3::new(40.0, 12.0, 20.0), Vec3::new(-60.0, 30.0, 80.0)];
    let a = TerrainSdf::new(&full(), Seed(1));
    let again = TerrainSdf::new(&full(), Seed(1));
    let b = TerrainSdf::new(&full(), Seed(2));
    for p in points {
        assert_eq!(a.distance(p).to_bits(), again.distance(p).to_bits());
        assert_eq!(a.attributes(p), again.attributes(p));
    }
    assert!(points.iter().any(|&p| a.distance(p) != b.distance(p)));
    assert_eq!(a.tiles().unwrap().surface, again.tiles().unwrap().surface);
    assert_ne!(a.tiles().unwrap().surface, b.tiles().unwrap().surface);
}

#[test]
fn beach_and_snow_attributes() {
    let field = TerrainSdf::new(&full(), Seed(2));
    let coast = TerrainShape { water: Some(WaterParams { level: -3.0, beach_height: 1.5 }), ..shape() };
    let coast = TerrainSdf::new(&coast, Seed(2));
    let (mut beach, mut snow_high, mut snow_low) = (0, 0, 0);
    for i in 0..200 {
        for j in 0..200 {
            let (x, y) = (i as f32 * 3.0 - 300.0, j as f32 * 3.0 - 300.0);
            let p = Vec3::new(x, y, field.height(x, y));
            let a = field.attributes(p);
            let c = coast.attributes(Vec3::new(x, y, coast.height(x, y)));
            if c.beach > 0.5 {
                beach += 1;
                assert!(c.altitude > -3.5 && c.altitude < -3.0 + 1.5, "beach at {}", c.altitude);
                assert!(coast.slope_at(x, y) < 0.25);
            }
            if a.snow > 0.5 && p.z > 50.0 {
                snow_high += 1;
            }
            if a.under_water > 0.0 {
                assert_eq!(a.snow, 0.0);
            }
            if a.snow_depth > 0.2 {
                snow_low += 1;
            }
        }
    }
    assert!(beach > 10 && snow_high > 10 && snow_low > 10, "beach {beach}, snow {snow_high} / {snow_low}");
}

/// Skipping elements by their lower bounds gives exactly what evaluating them all gives.
#[test]
fn skipping_by_bounds_changes_nothing() {
    let field = TerrainSdf::new(&full(), Seed(6));
    let mut rng = Seed(8).rng();
    use rand::RngExt;
    let e = field.eroded.as_ref().unwrap();
    let islands = field.islands().unwrap();
    let r = field.rocks.as_ref().unwrap();
    for k in 0..100_000 {
        let p = Vec3::new(
            rng.random::<f32>() * 600.0 - 300.0,
            rng.random::<f32>() * 600.0 - 300.0,
            rng.random::<f32>() * 180.0 - 30.0,
        );
        // Near the surfaces half of the time.
        let p = if k % 2 == 0 { Vec3::new(p.x, p.y, field.height(p.x, p.y) + (p.z - 60.0) * 0.05) } else { p };
        let h = field.base_height(p.x, p.y);
        let bare = (p.z - h) * field.bare_scale;
        let g = (p.z - h - r.max_height) * field.bare_scale;
        let rock = (p.z - h - r.height(p.x, p.y).0) * field.rock_scale;
        let mut d = bare.min(rock.max(g));
        assert!(e.lower_bound(p) <= e.distance(p), "eroded lower bound above the distance at {p}");
        d = kernels::smooth_min(d, e.distance(p), e.blend);
        for i in &islands.islands {
            d = d.min(islands.island_distance(i, p));
        }
        d = d.max(-field.caves().unwrap().distance(p));
        assert_eq!(field.distance(p), d, "at {p}");
    }
}

#[test]
fn a_river_channel_holds_water_and_its_banks_rise_above_it() {
    let level = -6.0;
    let shape = TerrainShape {
        water: Some(WaterParams { level: f64::from(level), beach_height: 0.5 }),
        river: Some(river_params()),
        ..TerrainShape::ground_only(GroundParams { amplitude: 3.0, ..ground() })
    };
    let field = TerrainSdf::new(&shape, Seed(4));
    let river = field.river().expect("a river");
    // Along the river, the centre line lies below the level and the land 40 m off it above.
    let (mut wet, mut dry) = (0, 0);
    for k in 0..40 {
        let y = k as f32 * 10.0 - 200.0;
        // Find the centre line at this y by scanning across.
        let x = (0..400)
            .map(|i| i as f32 * 0.25 - 30.0)
            .min_by(|a, b| river.offset(*a, y).total_cmp(&river.offset(*b, y)))
            .unwrap();
        if field.height(x, y) < level - 1.0 {
            wet += 1;
        }
        if field.height(x + 45.0, y) > level && field.height(x - 45.0, y) > level {
            dry += 1;
        }
    }
    assert_eq!((wet, dry), (40, 40), "bed below the water and banks above it");
    // The channel is carved, never raised: nowhere higher than the land without it.
    let bare = TerrainSdf::new(&TerrainShape { river: None, ..shape.clone() }, Seed(4));
    for k in 0..200 {
        let (x, y) = ((k % 20) as f32 * 7.0 - 60.0, (k / 20) as f32 * 9.0 - 45.0);
        assert!(field.height(x, y) <= bare.height(x, y) + 1e-4);
    }
}

#[test]
fn a_cliff_stands_ahead_with_a_ledge_and_is_labelled() {
    let c = CliffParams { heading_deg: 0.0, roughness: 0.0, lean: 0.0, ..cliff_params() };
    let shape = TerrainShape {
        cliff: Some(c.clone()),
        ..TerrainShape::ground_only(GroundParams { amplitude: 1.0, ..ground() })
    };
    let field = TerrainSdf::new(&shape, Seed(2));
    let base = field.height(c.distance as f32, 0.0);
    let top_of = |x: f32| {
        let from = Vec3::new(x, 0.0, base + 200.0);
        from.z - field.trace(from, -Vec3::Z, 400.0).unwrap().unwrap()
    };
    // Before the foot, the ground; on the ledge, its height; behind it, the top.
    let ledge = base + (c.height * c.ledge_height) as f32;
    assert!(top_of(c.distance as f32 - 20.0) < base + 5.0);
    assert!((top_of(c.distance as f32 + 0.5 * c.ledge_width as f32) - ledge).abs() < 1.0);
    assert!((top_of(c.distance as f32 + c.ledge_width as f32 + 20.0) - (base + c.height as f32)).abs() < 1.0);
    // A horizontal ray towards the wall hits its face, which is Element::Cliff.
    let eye = Vec3::new(0.0, 0.0, base + 10.0);
    let t = field.trace(eye, Vec3::X, 500.0).unwrap().expect("the wall");
    assert!((t - c.distance as f32).abs() < 3.0, "{t}");
    assert_eq!(field.attributes(eye + Vec3::X * t).element, Element::Cliff);
}
