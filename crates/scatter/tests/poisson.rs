use std::collections::HashSet;

use glam::Vec2;
use proptest::prelude::*;
use strata_core::Seed;
use strata_scatter::{Sample, TILE_FACTOR, poisson_disk, unpack_id};

fn assert_min_distance(samples: &[Sample], d: f32) {
    let d2 = d * d;
    for (i, a) in samples.iter().enumerate() {
        for b in &samples[i + 1..] {
            assert!(
                a.position.distance_squared(b.position) >= d2,
                "{:?} and {:?} are {} apart, under {d}",
                a,
                b,
                a.position.distance(b.position)
            );
        }
    }
}

fn inside(s: &Sample, lo: Vec2, hi: Vec2) -> bool {
    s.position.cmpge(lo).all() && s.position.cmple(hi).all()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Rectangles of up to 4 x 4 tiles anywhere near the origin (so across tile borders and
    /// the sign change of tile coordinates).
    #[test]
    fn min_distance_holds_and_samples_stay_inside(
        seed in any::<u64>(),
        d in 0.5f32..3.0,
        corner in (-60.0f32..60.0, -60.0f32..60.0),
        size in (0.0f32..32.0, 0.0f32..32.0),
    ) {
        let lo = Vec2::new(corner.0, corner.1) * d;
        let hi = lo + Vec2::new(size.0, size.1) * d;
        let samples = poisson_disk(Seed(seed), d, lo, hi);
        assert_min_distance(&samples, d);
        prop_assert!(samples.iter().all(|s| inside(s, lo, hi)));
        prop_assert!(samples.windows(2).all(|w| w[0].id < w[1].id), "sorted, unique ids");
        prop_assert!(samples.iter().all(|s| s.id >= 0 && s.position.is_finite()));
    }

    /// The samples of two overlapping rectangles agree on their intersection, sample for sample.
    #[test]
    fn samples_do_not_depend_on_the_rectangle(
        seed in any::<u64>(),
        d in 0.5f32..3.0,
        a in (-40.0f32..40.0, -40.0f32..40.0, 0.0f32..30.0, 0.0f32..30.0),
        b in (-40.0f32..40.0, -40.0f32..40.0, 0.0f32..30.0, 0.0f32..30.0),
    ) {
        let (a_lo, a_hi) = (Vec2::new(a.0, a.1) * d, Vec2::new(a.0 + a.2, a.1 + a.3) * d);
        let (b_lo, b_hi) = (Vec2::new(b.0, b.1) * d, Vec2::new(b.0 + b.2, b.1 + b.3) * d);
        let in_a = poisson_disk(Seed(seed), d, a_lo, a_hi);
        let in_b = poisson_disk(Seed(seed), d, b_lo, b_hi);
        let a_of_b: Vec<Sample> = in_a.iter().copied().filter(|s| inside(s, b_lo, b_hi)).collect();
        let b_of_a: Vec<Sample> = in_b.iter().copied().filter(|s| inside(s, a_lo, a_hi)).collect();
        prop_assert_eq!(a_of_b, b_of_a);
    }
}

#[test]
fn sub_rectangle_is_a_filter_of_the_larger_one() {
    let d = 2.0;
    let big = poisson_disk(Seed(11), d, Vec2::new(-50.0, -50.0), Vec2::new(50.0, 50.0));
    let (lo, hi) = (Vec2::new(-13.3, 7.9), Vec2::new(21.0, 33.3));
    let small = poisson_disk(Seed(11), d, lo, hi);
    let filtered: Vec<Sample> = big.into_iter().filter(|s| inside(s, lo, hi)).collect();
    assert!(small.len() > 50);
    assert_eq!(small, filtered);
}

#[test]
fn same_seed_same_samples_other_seed_others() {
    let (lo, hi) = (Vec2::new(0.0, 0.0), Vec2::new(40.0, 40.0));
    let a = poisson_disk(Seed(1), 1.0, lo, hi);
    assert_eq!(a, poisson_disk(Seed(1), 1.0, lo, hi));
    let b = poisson_disk(Seed(2), 1.0, lo, hi);
    let positions: HashSet<_> = a.iter().map(|s| s.position.to_array().map(f32::to_bits)).collect();
    assert!(b.iter().all(|s| !positions.contains(&s.position.to_array().map(f32::to_bits))));
    let seeds: HashSet<_> = a.iter().map(|s| s.seed).collect();
    assert_eq!(seeds.len(), a.len(), "per-sample seeds are distinct");
}

#[test]
fn ids_name_the_tile_of_the_sample() {
    let d = 1.5;
    let side = TILE_FACTOR * d;
    let samples = poisson_disk(Seed(3), d, Vec2::new(-30.0, -30.0), Vec2::new(30.0, 30.0));
    let ids: HashSet<i64> = samples.iter().map(|s| s.id).collect();
    assert_eq!(ids.len(), samples.len());
    for s in &samples {
        let (tx, ty, _) = unpack_id(s.id);
        assert_eq!((tx, ty), ((s.position.x / side).floor() as i64, (s.position.y / side).floor() as i64));
    }
}

/// Bridson with k = 30 fills about 0.54 of the hexagonal packing density `2 / (sqrt(3) d^2)`
/// (random sequential packing saturates near 0.60). Tiles sampled after their neighbours lose
/// nothing along borders, so the whole rectangle should stay in that band; dropping border
/// conflicts instead measured 0.485.
#[test]
fn density_is_that_of_a_good_poisson_disk_set() {
    let d = 1.0;
    let side = 120.0;
    let samples = poisson_disk(Seed(5), d, Vec2::ZERO, Vec2::splat(side));
    let hex = 2.0 / (3.0f32.sqrt() * d * d);
    let ratio = samples.len() as f32 / (side * side) / hex;
    println!("density ratio to hexagonal packing: {ratio:.3}");
    assert!((0.5..0.6).contains(&ratio), "density ratio {ratio}");

    // No large holes either: every point of a fine lattice has a sample within 2 d (Bridson
    // leaves no gap where another disk would fit).
    let step = 0.5;
    let cells = (side / (2.0 * d)).ceil() as usize;
    let mut grid = vec![Vec::new(); cells * cells];
    for s in &samples {
        let c = (s.position / (2.0 * d)).floor().as_uvec2().min(glam::UVec2::splat(cells as u32 - 1));
        grid[c.y as usize * cells + c.x as usize].push(s.position);
    }
    let mut y = 2.0;
    while y < side - 2.0 {
        let mut x = 2.0;
        while x < side - 2.0 {
            let p = Vec2::new(x, y);
            let c = (p / (2.0 * d)).floor().as_ivec2();
            let near = (-1..=1).any(|j| {
                (-1..=1).any(|i| {
                    let (cx, cy) = (c.x + i, c.y + j);
                    cx >= 0
                        && cy >= 0
                        && (cx as usize) < cells
                        && (cy as usize) < cells
                        && grid[cy as usize * cells + cx as usize].iter().any(|q| q.distance(p) < 2.0 * d)
                })
            });
            assert!(near, "hole at {p}");
            x += step;
        }
        y += step;
    }
}

#[test]
fn far_tiles_and_degenerate_requests() {
    let d = 1.0;
    let side = TILE_FACTOR * d;
    // Near the last supported tile coordinate.
    let far = (1 << 19) as f32 * side;
    let samples = poisson_disk(Seed(8), d, Vec2::new(far, -far), Vec2::new(far + 20.0, -far + 20.0));
    assert!(samples.len() > 100);
    assert_min_distance(&samples, d);
    assert!(samples.iter().all(|s| s.id >= 0));

    assert!(poisson_disk(Seed(8), d, Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)).is_empty());
    assert!(poisson_disk(Seed(8), d, Vec2::new(f32::NAN, 0.0), Vec2::new(1.0, 1.0)).is_empty());
    // A single point (zero-area rectangle) is a valid request.
    assert!(poisson_disk(Seed(8), d, Vec2::splat(3.0), Vec2::splat(3.0)).len() <= 1);
}

#[test]
#[should_panic(expected = "min_distance must be finite and positive")]
fn zero_distance_is_refused() {
    poisson_disk(Seed(1), 0.0, Vec2::ZERO, Vec2::ONE);
}
