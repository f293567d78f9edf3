//! Contract tests over every marine generator: determinism, valid geometry for random
//! in-range parameters, every named parameter mattering, Far lighter than Near, sizes,
//! materials and the texture coordinates the shell material relies on.

use proptest::prelude::*;
use strata_core::Seed;
use strata_core::preset::describe;
use strata_marine::{Measure, generators, size_range};
use strata_plants::contract;
use strata_plants::{Detail, Plant, PlantGenerator};

/// Most triangles a generator may emit at Near (with any in-range parameters).
const BUDGET: usize = 40_000;

/// Parts that must be closed bodies; the rest are thin and double-sided (or, for the kelp
/// stem, a tube open where it meets the ground).
const CLOSED: [&str; 4] = ["Shell", "Body", "Spines", "Cap"];
const THIN: [&str; 4] = ["Leaves", "Fronds", "Arms", "Tentacles"];

/// Checks every promise an asset makes; returns what is wrong.
fn validate(g: &dyn PlantGenerator, plant: &Plant, detail: Detail) -> Result<(), String> {
    let name = g.name();
    if plant.parts.is_empty() {
        return Err(format!("{name}: no parts"));
    }
    // Degenerate means no area at the asset's own scale (a 3 cm shell's apex whorls are
    // rightly smaller than any fixed threshold in square metres).
    let (low, high) = plant.bounds().unwrap();
    let scale = (high - low).max_element();
    let tiny = (1e-9 * scale * scale).powi(2);
    for part in &plant.parts {
        let m = &part.mesh;
        let what = format!("{name} {:?} {}", detail, part.name);
        m.check().map_err(|e| format!("{what}: {e}"))?;
        m.check_manifold().map_err(|e| format!("{what}: {e}"))?;
        if m.triangles.is_empty() {
            return Err(format!("{what}: empty"));
        }
        if m.colors.len() != m.positions.len() || m.normals.len() != m.positions.len() {
            return Err(format!("{what}: colours or normals missing"));
        }
        for &[a, b, c] in &m.triangles {
            let (pa, pb, pc) = (m.positions[a as usize], m.positions[b as usize], m.positions[c as usize]);
            if (pb - pa).cross(pc - pa).length_squared() <= tiny {
                return Err(format!("{what}: degenerate triangle"));
            }
        }
        if CLOSED.contains(&part.name) && m.open_edge_count() != 0 {
            return Err(format!("{what}: a closed body with {} open edges", m.open_edge_count()));
        }
        if THIN.contains(&part.name) != part.double_sided {
            return Err(format!("{what}: thin surfaces and only they are double-sided"));
        }
    }
    let (measure, lo, hi) = size_range(name).ok_or(format!("{name}: no size range"))?;
    let size = measure.of(plant);
    if !(lo * 0.999..=hi * 1.001).contains(&size) {
        return Err(format!("{name} {detail:?}: size {size} outside {lo}..{hi}"));
    }
    if name == "jellyfish" {
        if (low + high).length() > 1e-4 {
            return Err(format!("{name}: not centred ({low} .. {high})"));
        }
    } else if measure == Measure::Height {
        // Rooted: the holdfast may sit a little in the ground, nothing reaches far into it.
        if low.z < -0.02 * size {
            return Err(format!("{name} {detail:?}: reaches {} below the ground", low.z));
        }
    } else if low.z.abs() > 1e-5 {
        return Err(format!("{name} {detail:?}: lowest point {} not on the ground", low.z));
    }
    if detail == Detail::Near && plant.triangle_count() > BUDGET {
        return Err(format!("{name}: {} triangles over budget {BUDGET}", plant.triangle_count()));
    }
    Ok(())
}

#[test]
fn generators_are_named_and_sized() {
    let names: Vec<&str> = generators().iter().map(|g| g.name()).collect();
    let mut unique = names.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), names.len(), "{names:?}");
    assert_eq!(names.len(), 11);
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
fn far_keeps_the_silhouette() {
    for g in generators() {
        let extent = |detail| {
            let (lo, hi) = g.generate(Seed(3), detail).bounds().unwrap();
            hi - lo
        };
        let (near, far) = (extent(Detail::Near), extent(Detail::Far));
        let ratio = far / near;
        assert!(ratio.min_element() > 0.6 && ratio.max_element() < 1.6, "{}: near {near} far {far}", g.name());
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
    for g in generators() {
        let family = match g.class() {
            "kelp" | "seaweed" => "kelp",
            "shell" => "shell",
            "urchin" => "urchin",
            "jellyfish" => "jellyfish",
            other => panic!("{}: unexpected class {other}", g.name()),
        };
        for seed in 0..4 {
            for part in g.generate(Seed(seed), Detail::Near).parts {
                let (m, what) = (&part.material, format!("{} {}", g.name(), part.name));
                assert_eq!(m.family, family, "{what}");
                assert!(m.base_color.cmpge(glam::Vec3::ZERO).all() && m.base_color.max_element() <= 0.85, "{what}");
                assert!(part.mesh.colors.iter().all(|c| c.min_element() >= 0.0 && c.max_element() <= 1.0), "{what}");
                assert!((0.0..=1.0).contains(&m.translucency), "{what}");
            }
        }
    }
}

#[test]
fn jellyfish_tentacles_are_more_transparent_than_its_arms() {
    let g = generators().into_iter().find(|g| g.name() == "jellyfish").unwrap();
    let plant = g.generate(Seed(2), Detail::Near);
    let translucency = |name: &str| plant.parts.iter().find(|p| p.name == name).unwrap().material.translucency;
    assert!(translucency("Tentacles") > translucency("Cap") && translucency("Cap") > translucency("Arms"));
    // Arms and tentacles hang below the bell.
    let (cap_lo, _) = plant.parts.iter().find(|p| p.name == "Cap").unwrap().mesh.bounds().unwrap();
    let (arms_lo, _) = plant.parts.iter().find(|p| p.name == "Arms").unwrap().mesh.bounds().unwrap();
    assert!(arms_lo.z < cap_lo.z - 0.5 * cap_lo.z.abs(), "arms {arms_lo} vs cap {cap_lo}");
}

#[test]
fn shells_map_growth_to_u_from_hinge_to_rim() {
    for g in generators().into_iter().filter(|g| g.class() == "shell") {
        let plant = g.generate(Seed(4), Detail::Near);
        let mesh = &plant.parts[0].mesh;
        assert_eq!(mesh.uvs.len(), mesh.positions.len(), "{}", g.name());
        assert!(mesh.uvs.iter().all(|uv| (0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y)), "{}", g.name());
        // Growth runs from a point (hinge or apex) outward: the u = 0 end is far smaller
        // than the u = 1 end.
        let spread = |lo: f32, hi: f32| {
            let points: Vec<glam::Vec3> = mesh
                .positions
                .iter()
                .zip(&mesh.uvs)
                .filter(|(_, uv)| (lo..=hi).contains(&uv.x))
                .map(|(p, _)| *p)
                .collect();
            let centre = points.iter().sum::<glam::Vec3>() / points.len() as f32;
            points.iter().map(|p| p.distance(centre)).fold(0.0f32, f32::max)
        };
        let (young, old) = (spread(0.0, 0.15), spread(0.85, 1.0));
        assert!(young < 0.6 * old, "{}: u = 0 spread {young}, u = 1 spread {old}", g.name());
    }
}

#[test]
fn kelp_leans_with_the_current() {
    let g = generators().into_iter().find(|g| g.name() == "kelp").unwrap();
    let top = |heading: f64| {
        let mut overrides = toml::Table::new();
        overrides.insert("ocean_current".into(), toml::Value::Float(0.8));
        overrides.insert("current_heading".into(), toml::Value::Float(heading));
        overrides.insert("axis_shift".into(), toml::Value::Float(0.0));
        let plant = g.with_overrides(&overrides).unwrap().generate(Seed(1), Detail::Near);
        let stem = &plant.parts.iter().find(|p| p.name == "Stem").unwrap().mesh;
        stem.positions.iter().copied().max_by(|a, b| a.z.total_cmp(&b.z)).unwrap()
    };
    assert!(top(0.0).x > 0.3 * top(0.0).z, "{}", top(0.0));
    assert!(top(std::f64::consts::PI).x < -0.3 * top(0.0).z, "{}", top(std::f64::consts::PI));
}

proptest! {
    // Ten cases by default (fast); PROPTEST_CASES=... for a longer search.
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(10),
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_parameters_give_valid_assets(seed in any::<u64>(), draws in prop::collection::vec(0.0f64..=1.0, 16)) {
        for g in generators() {
            contract::check_random_parameters(g.as_ref(), Seed(seed), &draws, validate).map_err(TestCaseError::fail)?;
        }
    }
}

/// Out-of-range and NaN parameters (which validation would reject, but a caller may build
/// directly) are clamped: the geometry stays finite and valid.
#[test]
fn wild_parameters_are_clamped() {
    for g in generators() {
        for (float, int) in [(f64::NAN, i64::MIN), (-1e9, -1_000_000_000), (1e9, 1_000_000_000)] {
            let mut overrides = toml::Table::new();
            for info in describe(g.params()) {
                let value = if info.integer { toml::Value::Integer(int) } else { toml::Value::Float(float) };
                overrides.insert(info.path.clone(), value);
            }
            let g = g.with_overrides(&overrides).unwrap();
            for detail in Detail::ALL {
                let plant = g.generate(Seed(9), detail);
                assert!(!plant.parts.is_empty(), "{}: no parts with {float}", g.name());
                for part in &plant.parts {
                    part.mesh.check().unwrap_or_else(|e| panic!("{} {}: {e} with {float}", g.name(), part.name));
                    assert!(part.mesh.triangle_count() > 0);
                }
                assert!(plant.triangle_count() <= BUDGET, "{}: {} triangles", g.name(), plant.triangle_count());
            }
        }
    }
}

/// Release timings and triangle counts at the defaults:
/// `cargo test -p strata-marine --release -- --ignored --nocapture`.
#[test]
#[ignore]
fn report_timings() {
    for g in generators() {
        for detail in Detail::ALL {
            let start = std::time::Instant::now();
            let runs = 10;
            let mut triangles = 0;
            for s in 0..runs {
                triangles += g.generate(Seed(s), detail).triangle_count();
            }
            let ms = start.elapsed().as_secs_f64() * 1e3 / runs as f64;
            println!("{:10} {:5} {ms:7.2} ms {:7} triangles", g.name(), detail.name(), triangles / runs as usize);
        }
    }
}
