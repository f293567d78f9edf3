//! Contract tests over every ground-plant generator: determinism, valid geometry for random
//! in-range parameters, every named parameter mattering, Far lighter than Near, budgets.

use proptest::prelude::*;
use strata_core::Seed;
use strata_core::preset::describe;
use strata_groundplants::{generators, size_range};
use strata_plants::contract::{self, merge, range, set};
use strata_plants::{Detail, Plant, PlantGenerator};

/// Most triangles a generator may emit at Near.
fn budget(name: &str) -> usize {
    match name {
        "grass" => 6_000,
        "fern" => 20_000,
        "daisy" | "tulip" | "bellflower" => 8_000,
        "mushroom" => 20_000,
        "pine_cone" | "moss" => 10_000,
        name if name.starts_with("cactus") => 60_000,
        // Up to 1024 leaves of 32 triangles and their stalks, a stem, a branched ear.
        "fallen_tree" | "hollow_tree" | "rotten_tree" | "stump" => 3_000,
        "dandelion" | "shelf_fungus" => 6_000,
        "lichen" => 10_000,
        "pebbles" | "boulder_pile" => 40_000,
        "ivy" | "slime_mold" => 60_000,
        "agave" | "banana_plant" | "taro" | "tall_grass" | "maize" | "wheat" | "tussock" | "veratrum" => 45_000,
        other => panic!("no budget for {other}"),
    }
}

/// Checks every promise a plant makes; returns what is wrong.
fn validate(g: &dyn PlantGenerator, plant: &Plant, detail: Detail) -> Result<(), String> {
    let name = g.name();
    if plant.parts.is_empty() {
        return Err(format!("{name}: no parts"));
    }
    for part in &plant.parts {
        let m = &part.mesh;
        let what = format!("{name} {:?} {}", detail, part.name);
        m.check().map_err(|e| format!("{what}: {e}"))?;
        m.check_manifold().map_err(|e| format!("{what}: {e}"))?;
        if m.triangles.is_empty() {
            return Err(format!("{what}: empty"));
        }
        if m.colors.len() != m.positions.len() {
            return Err(format!("{what}: colours missing"));
        }
        for &[a, b, c] in &m.triangles {
            let (pa, pb, pc) = (m.positions[a as usize], m.positions[b as usize], m.positions[c as usize]);
            if (pb - pa).cross(pc - pa).length_squared() <= 1e-18 {
                return Err(format!("{what}: degenerate triangle"));
            }
        }
        if ["Body", "Cap", "Scales", "Moss", "Center", "Bark", "Stones"].contains(&part.name)
            && m.open_edge_count() != 0
        {
            return Err(format!("{what}: a closed body with open edges"));
        }
        if ["Blades", "Leaves", "Petals", "Gills", "Pappus", "Thallus"].contains(&part.name) != part.double_sided {
            return Err(format!("{what}: thin surfaces and only they are double-sided"));
        }
    }
    let (measure, lo, hi) = size_range(name).ok_or(format!("{name}: no size range"))?;
    let size = measure.of(plant);
    if !(lo * 0.999..=hi * 1.001).contains(&size) {
        return Err(format!("{name} {detail:?}: size {size} outside {lo}..{hi}"));
    }
    let (low, _) = plant.bounds().unwrap();
    if low.z < -0.05 * hi {
        return Err(format!("{name} {detail:?}: reaches {} below the ground", low.z));
    }
    if detail == Detail::Near && plant.triangle_count() > budget(name) {
        return Err(format!("{name}: {} triangles over budget {}", plant.triangle_count(), budget(name)));
    }
    Ok(())
}

#[test]
fn generators_are_named_and_in_order() {
    let names: Vec<&str> = generators().iter().map(|g| g.name()).collect();
    let mut unique = names.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), names.len(), "{names:?}");
    for g in generators() {
        assert!(size_range(g.name()).is_some(), "{}", g.name());
    }
}

#[test]
fn defaults_are_valid_and_deterministic() {
    for g in generators() {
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
    for g in generators() {
        contract::assert_far_is_at_most_a_quarter(g.as_ref(), 3);
    }
}

#[test]
fn every_named_parameter_changes_the_output() {
    for g in generators() {
        contract::assert_every_parameter_matters(g.as_ref(), Seed(5), contract::nudged);
    }
}

#[test]
fn materials_are_plausible() {
    let families = ["leaf", "petal", "stem", "cactus", "spine", "mushroom", "bark", "moss", "limestone", "granite"];
    for g in generators() {
        for seed in 0..4 {
            for part in g.generate(Seed(seed), Detail::Near).parts {
                let (m, what) = (&part.material, format!("{} {}", g.name(), part.name));
                assert!(families.contains(&m.family), "{what}: family {}", m.family);
                assert!(m.base_color.cmpge(glam::Vec3::ZERO).all() && m.base_color.max_element() <= 0.85, "{what}");
                assert!(part.mesh.colors.iter().all(|c| c.min_element() >= 0.0 && c.max_element() <= 1.0), "{what}");
                if m.family == "leaf" {
                    let top = m.base_color.max_element();
                    assert!((0.04..=0.25).contains(&top), "{what}: leaf albedo {top}");
                    assert!((0.3..=0.5).contains(&m.translucency) && part.double_sided, "{what}");
                }
            }
        }
    }
}

#[test]
fn detail_drops_the_finest_parts() {
    let parts = |name: &str, detail: Detail| {
        let g = generators().into_iter().find(|g| g.name() == name).unwrap();
        g.generate(Seed(1), detail).parts.iter().map(|p| p.name).collect::<Vec<_>>()
    };
    assert!(parts("mushroom", Detail::Near).contains(&"Gills"));
    assert!(!parts("mushroom", Detail::Far).contains(&"Gills"));
    assert!(!parts("moss", Detail::Far).contains(&"Strands"));
    for cactus in ["cactus_columnar", "cactus_globular", "cactus_prickly_pear"] {
        assert_eq!(parts(cactus, Detail::Near), ["Body", "Spines"], "{cactus}");
    }
}

proptest! {
    // Ten cases by default (fast); PROPTEST_CASES=... for a longer search.
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(10),
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_parameters_give_valid_plants(seed in any::<u64>(), draws in prop::collection::vec(0.0f64..=1.0, 40)) {
        for g in generators() {
            contract::check_random_parameters(g.as_ref(), Seed(seed), &draws, validate).map_err(TestCaseError::fail)?;
        }
    }
}

/// Release timings and triangle counts, at the defaults and with every parameter at the top
/// of its range: `cargo test --release -- --ignored --nocapture`.
#[test]
#[ignore]
fn report_timings() {
    let at_top = |g: &dyn PlantGenerator| {
        let mut overrides = toml::Table::new();
        for info in describe(g.params()) {
            merge(&mut overrides, set(&info, range(&info).1));
        }
        g.with_overrides(&overrides).unwrap()
    };
    let all: Vec<(String, Box<dyn PlantGenerator>)> = generators()
        .into_iter()
        .flat_map(|g| [(g.name().to_owned(), at_top(g.as_ref())), (g.name().to_owned() + " (default)", g)])
        .collect();
    for (name, g) in &all {
        for detail in Detail::ALL {
            let start = std::time::Instant::now();
            let runs = 20;
            let mut triangles = 0;
            for s in 0..runs {
                triangles += g.generate(Seed(s), detail).triangle_count();
            }
            let ms = start.elapsed().as_secs_f64() * 1e3 / runs as f64;
            println!("{name:32} {:5} {ms:7.2} ms {:7} triangles", detail.name(), triangles / runs as usize);
        }
    }
}
