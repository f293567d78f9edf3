//! Scatter building blocks, best of a few runs: Poisson-disk sampling of 200 m x 200 m at 2 m
//! spacing, and building and querying a surface locator over a million triangles.
//!
//! `cargo bench -p strata-scatter --bench scatter`

use std::time::Instant;

use glam::Vec2;
use strata_core::Seed;
use strata_mesh::height_grid;
use strata_scatter::{SurfaceLocator, poisson_disk};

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

fn main() {
    let (samples, seconds) = best_of(5, || poisson_disk(Seed(1), 2.0, Vec2::ZERO, Vec2::splat(200.0)));
    println!("poisson_disk 200 m x 200 m at 2 m: {} samples in {:.1} ms", samples.len(), seconds * 1e3);

    let mesh = height_grid((0.0, 0.0), (1000.0, 1000.0), (708, 708), |x, y| 0.01 * x + 0.02 * y);
    let (locator, seconds) = best_of(3, || SurfaceLocator::new(&mesh));
    println!("SurfaceLocator::new on {} triangles: {:.1} ms", mesh.triangle_count(), seconds * 1e3);
    let queries: Vec<Vec2> =
        (0..1_000_000).map(|i| Vec2::new((i % 1000) as f32 + 0.37, (i / 1000) as f32 + 0.61)).collect();
    let (hits, seconds) = best_of(3, || queries.iter().filter(|&&q| locator.locate(q).is_some()).count());
    println!("{} locate calls ({hits} hits): {:.1} ms", queries.len(), seconds * 1e3);
}
