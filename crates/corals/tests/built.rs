//! Contract tests over the built corals (bush, twig, tube, elkhorn, fan, star): determinism, valid closed
//! geometry for random in-range parameters, every named parameter mattering, Far lighter
//! than Near, real sizes, coral materials.

use proptest::prelude::*;
use strata_corals::generators;
use strata_core::Seed;
use strata_plants::contract;
use strata_plants::{Detail, Plant, PlantGenerator};

const BUILT: [&str; 6] = ["bush_coral", "twig_coral", "tube_coral", "elkhorn_coral", "fan_coral", "star_coral"];

/// Most triangles a built coral may emit at Near.
const BUDGET: usize = 50_000;

fn built() -> Vec<Box<dyn PlantGenerator>> {
    let all: Vec<_> = generators().into_iter().filter(|g| BUILT.contains(&g.name())).collect();
    assert_eq!(all.len(), BUILT.len(), "every built coral is listed");
    all
}

/// Checks every promise a coral makes; returns what is wrong.
fn validate(name: &str, plant: &Plant, detail: Detail) -> Result<(), String> {
    let names: Vec<&str> = plant.parts.iter().map(|p| p.name).collect();
    if names.first() != Some(&"Body") || names.iter().skip(1).any(|&n| n != "Tentacles") {
        return Err(format!("{name}: parts {names:?}"));
    }
    for part in &plant.parts {
        let (m, what) = (&part.mesh, format!("{name} {detail:?} {}", part.name));
        m.check().map_err(|e| format!("{what}: {e}"))?;
        m.check_manifold().map_err(|e| format!("{what}: {e}"))?;
        if m.triangles.is_empty() || m.open_edge_count() != 0 {
            return Err(format!("{what}: empty or not closed"));
        }
        if m.colors.len() != m.positions.len() || m.normals.len() != m.positions.len() {
            return Err(format!("{what}: colours or normals missing"));
        }
        if part.material.family != "coral" || part.double_sided {
            return Err(format!("{what}: material {} double-sided {}", part.material.family, part.double_sided));
        }
        let c = part.material.base_color;
        if c.min_element() < 0.0 || c.max_element() > 0.85 || m.colors.iter().any(|c| c.max_element() > 1.0) {
            return Err(format!("{what}: colour {c}"));
        }
    }
    let (lo, hi) = plant.parts[0].mesh.bounds().unwrap();
    let extent = (hi - lo).max_element();
    if !(0.099..=1.001).contains(&extent) || lo.z.abs() > 1e-4 {
        return Err(format!("{name} {detail:?}: extent {extent} from z {}", lo.z));
    }
    if detail == Detail::Near && plant.triangle_count() > BUDGET {
        return Err(format!("{name}: {} triangles over budget", plant.triangle_count()));
    }
    Ok(())
}

#[test]
fn defaults_are_valid_and_deterministic() {
    for g in built() {
        assert_eq!(g.class(), "coral");
        for detail in Detail::ALL {
            let a = g.generate(Seed(11), detail);
            validate(g.name(), &a, detail).unwrap();
            assert!(a == g.generate(Seed(11), detail), "{} not deterministic", g.name());
            assert!(a != g.generate(Seed(12), detail), "{}: seeds do not matter", g.name());
        }
    }
}

#[test]
fn bush_and_twig_corals_carry_tentacles_and_the_others_do_not() {
    for g in built() {
        let parts = g.generate(Seed(3), Detail::Near).parts.len();
        let polyps = ["bush_coral", "twig_coral"].contains(&g.name());
        assert_eq!(parts, if polyps { 2 } else { 1 }, "{}", g.name());
    }
}

#[test]
fn bush_coral_is_taller_than_twig_coral_is() {
    let shape = |name: &str| {
        let g = built().into_iter().find(|g| g.name() == name).unwrap();
        let (lo, hi) = g.generate(Seed(2), Detail::Near).bounds().unwrap();
        hi.z / (hi.x - lo.x).max(hi.y - lo.y)
    };
    let (bush, twig) = (shape("bush_coral"), shape("twig_coral"));
    assert!(bush > 1.5 * twig, "height over width: bush {bush}, twig {twig}");
}

#[test]
fn elkhorn_branches_are_plates_and_the_fan_is_flat() {
    let extent = |name: &str| {
        let g = built().into_iter().find(|g| g.name() == name).unwrap();
        let (lo, hi) = g.generate(Seed(4), Detail::Near).bounds().unwrap();
        hi - lo
    };
    let fan = extent("fan_coral");
    assert!(fan.y < 0.25 * fan.x.max(fan.z), "a fan {fan} deep");
    let (elkhorn, bush) = (extent("elkhorn_coral"), extent("bush_coral"));
    assert!(elkhorn.z / elkhorn.x.max(elkhorn.y) < bush.z / bush.x.max(bush.y), "elkhorn {elkhorn}, bush {bush}");
}

#[test]
fn far_is_at_most_a_quarter_of_near() {
    for g in built() {
        contract::assert_far_is_at_most_a_quarter(g.as_ref(), 4);
    }
}

#[test]
fn every_named_parameter_changes_the_output() {
    for g in built() {
        // Tentacle parameters only show where there are tentacles (a dome has none).
        let dense = toml::toml! { [tentacles] density = 900.0 };
        let with_tentacles = if g.name() == "star_coral" { g } else { g.with_overrides(&dense).unwrap() };
        contract::assert_every_parameter_matters(with_tentacles.as_ref(), Seed(5), contract::nudged);
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(8),
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_parameters_give_valid_corals(seed in any::<u64>(), draws in prop::collection::vec(0.0f64..=1.0, 24)) {
        for g in built() {
            contract::check_random_parameters(g.as_ref(), Seed(seed), &draws, |g, plant, detail| validate(g.name(), plant, detail)).map_err(TestCaseError::fail)?;
        }
    }
}

/// Release timings and triangle counts at the defaults:
/// `cargo test -p strata-corals --release --test built -- --ignored --nocapture`.
#[test]
#[ignore]
fn report_timings() {
    for g in built() {
        for detail in Detail::ALL {
            let runs = 10;
            let start = std::time::Instant::now();
            let triangles: usize = (0..runs).map(|s| g.generate(Seed(s), detail).triangle_count()).sum();
            let ms = start.elapsed().as_secs_f64() * 1e3 / runs as f64;
            println!("{:12} {:5} {ms:7.2} ms {:7} triangles", g.name(), detail.name(), triangles / runs as usize);
        }
    }
}
