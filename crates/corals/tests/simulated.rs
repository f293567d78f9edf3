//! Contract tests over the simulated corals (leather, table, brain, honeycomb, cauliflower):
//! determinism across seeds and thread counts, valid closed bodies for random in-range
//! parameters, every named parameter mattering, Far lighter than Near.

use proptest::prelude::*;
use strata_core::Seed;
use strata_plants::contract;
use strata_plants::{Detail, Plant, PlantGenerator};

const SIMULATED: [&str; 5] = ["leather_coral", "table_coral", "brain_coral", "honeycomb_coral", "cauliflower_coral"];

fn simulated() -> Vec<Box<dyn PlantGenerator>> {
    let all: Vec<Box<dyn PlantGenerator>> =
        strata_corals::generators().into_iter().filter(|g| SIMULATED.contains(&g.name())).collect();
    assert_eq!(all.len(), SIMULATED.len(), "every simulated coral is listed");
    all
}

/// Checks every promise a coral makes; returns what is wrong.
fn validate(g: &dyn PlantGenerator, plant: &Plant, detail: Detail) -> Result<(), String> {
    let what = format!("{} {detail:?}", g.name());
    if g.class() != "coral" {
        return Err(format!("{what}: class {}", g.class()));
    }
    let [part] = &plant.parts[..] else { return Err(format!("{what}: {} parts", plant.parts.len())) };
    if part.name != "Body" || part.material.family != "coral" || part.double_sided {
        return Err(format!("{what}: part {} of family {}", part.name, part.material.family));
    }
    let m = &part.mesh;
    m.check().map_err(|e| format!("{what}: {e}"))?;
    m.check_manifold().map_err(|e| format!("{what}: {e}"))?;
    if m.open_edge_count() != 0 {
        return Err(format!("{what}: {} open edges", m.open_edge_count()));
    }
    if m.colors.len() != m.positions.len() || m.normals.len() != m.positions.len() {
        return Err(format!("{what}: colours or normals missing"));
    }
    for &[a, b, c] in &m.triangles {
        let (pa, pb, pc) = (m.positions[a as usize], m.positions[b as usize], m.positions[c as usize]);
        if (pb - pa).cross(pc - pa).length_squared() <= 1e-18 {
            return Err(format!("{what}: degenerate triangle"));
        }
    }
    let (lo, hi) = plant.bounds().unwrap();
    let across = (hi.x - lo.x).max(hi.y - lo.y);
    if !(0.099..=1.001).contains(&across) || hi.z > 1.0 {
        return Err(format!("{what}: {across} m across, {} m high", hi.z));
    }
    if lo.z.abs() > 1e-4 || (lo + hi).truncate().length() > 1e-3 * across {
        return Err(format!("{what}: not standing on the origin ({lo} .. {hi})"));
    }
    let base = part.material.base_color;
    if base.min_element() < 0.0 || base.max_element() > 0.85 {
        return Err(format!("{what}: base colour {base}"));
    }
    if detail == Detail::Near && plant.triangle_count() > 70_000 {
        return Err(format!("{what}: {} triangles", plant.triangle_count()));
    }
    Ok(())
}

#[test]
fn defaults_are_valid_deterministic_and_seeded() {
    for g in simulated() {
        for detail in Detail::ALL {
            let a = g.generate(Seed(11), detail);
            validate(g.as_ref(), &a, detail).unwrap();
            assert!(a == g.generate(Seed(11), detail), "{} not deterministic", g.name());
            assert!(a != g.generate(Seed(12), detail), "{}: seeds do not matter", g.name());
        }
    }
}

#[test]
fn far_is_at_most_a_quarter_of_near() {
    for g in simulated() {
        contract::assert_far_is_at_most_a_quarter(g.as_ref(), 3);
    }
}

/// The same bytes from one thread as from two (the simulations and the mesher use rayon).
#[test]
fn thread_count_changes_nothing() {
    let bytes = |plant: &Plant| -> Vec<u32> {
        let m = &plant.parts[0].mesh;
        let floats = m.positions.iter().chain(&m.normals).chain(&m.colors).flat_map(|v| v.to_array());
        floats.map(f32::to_bits).chain(m.triangles.iter().flatten().copied()).collect()
    };
    let on = |threads: usize, g: &dyn PlantGenerator| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| bytes(&g.generate(Seed(7), Detail::Near)))
    };
    for g in simulated() {
        assert!(on(1, g.as_ref()) == on(2, g.as_ref()), "{}: thread count shows", g.name());
    }
}

#[test]
fn every_named_parameter_changes_the_output() {
    for g in simulated() {
        contract::assert_every_parameter_matters(g.as_ref(), Seed(5), contract::halfway);
    }
}

proptest! {
    // Three cases by default (each grows every coral twice); PROPTEST_CASES=... for more.
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(3),
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_parameters_give_valid_corals(seed in any::<u64>(), draws in prop::collection::vec(0.0f64..=1.0, 12)) {
        for g in simulated() {
            contract::check_random_parameters(g.as_ref(), Seed(seed), &draws, validate).map_err(TestCaseError::fail)?;
        }
    }
}

/// Release timings and triangle counts at the defaults:
/// `cargo test -p strata-corals --release --test simulated -- --ignored --nocapture`.
#[test]
#[ignore]
fn report_timings() {
    for g in simulated() {
        for detail in Detail::ALL {
            let runs = 5;
            let start = std::time::Instant::now();
            let triangles: usize = (0..runs).map(|s| g.generate(Seed(s), detail).triangle_count()).sum();
            let ms = start.elapsed().as_secs_f64() * 1e3 / runs as f64;
            println!("{:18} {:4} {ms:7.1} ms {:7} triangles", g.name(), detail.name(), triangles / runs as usize);
        }
    }
}
