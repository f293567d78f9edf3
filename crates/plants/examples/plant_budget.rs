//! Median build time and triangle count of every plant generator at each detail:
//! `cargo run --release -p strata-plants --example plant_budget`.

use std::time::Instant;

use strata_core::Seed;
use strata_plants::{Detail, generators};

fn main() {
    let runs = 5;
    println!("{:<14} {:<6} {:>10} {:>10} {:>8}  parts", "generator", "detail", "triangles", "median ms", "height");
    for generator in generators() {
        for detail in Detail::ALL {
            let mut times = Vec::new();
            let mut plant = None;
            for i in 0..runs {
                let start = Instant::now();
                let p = generator.generate(Seed(7).index(i), detail);
                times.push(start.elapsed().as_secs_f64() * 1e3);
                plant = Some(p);
            }
            times.sort_by(f64::total_cmp);
            let plant = plant.expect("at least one run");
            let (lo, hi) = plant.bounds().unwrap_or_default();
            let parts: Vec<String> =
                plant.parts.iter().map(|p| format!("{}={}", p.name, p.mesh.triangle_count())).collect();
            println!(
                "{:<14} {:<6} {:>10} {:>10.1} {:>8.2}  {} (xy {:.2} x {:.2})",
                generator.name(),
                detail.name(),
                plant.triangle_count(),
                times[runs as usize / 2],
                hi.z - lo.z,
                parts.join(" "),
                hi.x - lo.x,
                hi.y - lo.y,
            );
        }
    }
}
