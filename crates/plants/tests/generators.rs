//! Contract tests of every tree, bush and litter generator: determinism, valid manifold
//! parts over random parameters, plausible sizes, every parameter mattering, far detail
//! being much lighter, budgets and materials.

use proptest::prelude::*;
use strata_core::Seed;
use strata_core::preset::{ParamInfo, describe};
use strata_plants::{Detail, Plant, PlantGenerator, generators};

fn range(info: &ParamInfo) -> (f64, f64) {
    info.bounds().expect("a numeric range")
}

/// A TOML override setting the dotted `path` to `value`.
fn set(table: &mut toml::Table, path: &str, value: toml::Value) {
    match path.split_once('.') {
        Some((head, rest)) => {
            let entry = table.entry(head).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            set(entry.as_table_mut().expect("a section"), rest, value);
        }
        None => {
            table.insert(path.to_owned(), value);
        }
    }
}

/// `u` in 0..1 mapped into the parameter's range.
fn value_at(info: &ParamInfo, u: f64) -> toml::Value {
    let (lo, hi) = range(info);
    if info.integer {
        toml::Value::Integer((lo + u * (hi - lo)).round() as i64)
    } else {
        toml::Value::Float(lo + u * (hi - lo))
    }
}

/// The realistic height range of a preset's `growth_height` (m), or `None` for litter.
fn height_range(name: &str) -> Option<(f64, f64)> {
    Some(match name {
        "broadleaf" => (8.0, 20.0),
        "conifer" => (10.0, 25.0),
        "palm" => (8.0, 15.0),
        "birch" => (10.0, 18.0),
        "dead_tree" => (6.0, 16.0),
        "bush" => (1.0, 2.5),
        "dry_shrub" => (0.4, 1.2),
        _ => return None,
    })
}

fn param(generator: &dyn PlantGenerator, path: &str) -> f64 {
    describe(generator.params()).into_iter().find(|p| p.path == path).map(|p| p.value.parse().unwrap()).unwrap()
}

/// A generator with every parameter drawn from `u` (its growth height from the preset's
/// realistic range).
fn randomised(generator: &dyn PlantGenerator, u: &[f64]) -> Box<dyn PlantGenerator> {
    let mut table = toml::Table::new();
    for (info, &u) in describe(generator.params()).iter().zip(u.iter().cycle()) {
        let value = match (info.path.ends_with("growth_height"), height_range(generator.name())) {
            (true, Some((lo, hi))) => toml::Value::Float(lo + u * (hi - lo)),
            _ => value_at(info, u),
        };
        set(&mut table, &info.path, value);
    }
    generator.with_overrides(&table).unwrap()
}

fn check_parts(plant: &Plant) -> Result<(), String> {
    if plant.parts.is_empty() {
        return Err("no parts".into());
    }
    for part in &plant.parts {
        let mesh = &part.mesh;
        let fail = |what: String| format!("{}: {what}", part.name);
        if mesh.triangles.is_empty() {
            return Err(fail("empty part".into()));
        }
        mesh.check().map_err(fail)?;
        mesh.check_manifold().map_err(fail)?;
        if mesh.colors.len() != mesh.positions.len() || mesh.normals.len() != mesh.positions.len() {
            return Err(fail("missing colours or normals".into()));
        }
        for &[a, b, c] in &mesh.triangles {
            let [pa, pb, pc] = [a, b, c].map(|i| mesh.positions[i as usize]);
            if (pb - pa).cross(pc - pa).length_squared() <= 1e-18 {
                return Err(fail(format!("degenerate triangle {a} {b} {c}")));
            }
        }
    }
    Ok(())
}

/// Height and footing of a plant against its parameters.
fn check_size(generator: &dyn PlantGenerator, plant: &Plant) -> Result<(), String> {
    let (lo, hi) = plant.bounds().ok_or("no vertices")?;
    let height = hi.z - lo.z;
    let name = generator.name();
    if generator.class() == "litter" {
        let width = (hi - lo).truncate().max_element();
        // Curled pieces rise by a fraction of their length: a few cm for realistic sizes.
        let rise = 0.05 + 0.4 * param(generator, "piece_size");
        if lo.z < -1e-4 || hi.z as f64 > rise || !(0.003..=3.0).contains(&width) {
            return Err(format!("{name}: litter spans {lo} .. {hi}"));
        }
        return Ok(());
    }
    let (h, extra) = if name == "palm" {
        let h = param(generator, "growth_height");
        (h, param(generator, "frond_length") + 0.5)
    } else {
        let h = param(generator, "skeleton.growth_height");
        let leaf = if name == "dead_tree" { 0.0 } else { param(generator, "leaves.leaf_size") };
        (h, 1.3 * param(generator, "twigs.twig_scale").min(0.3 * h + 0.05) + 1.5 * leaf + 0.3 + 0.1 * h)
    };
    // A leaning trunk's base ring dips into the ground by up to its radius.
    if !(0.5 * h..=h + extra).contains(&(height as f64)) || (lo.z as f64) < -0.3 - 0.05 * h {
        return Err(format!("{name}: height {height} for growth height {h} (bounds {lo} .. {hi})"));
    }
    Ok(())
}

#[test]
fn generators_are_listed_in_a_fixed_order_with_their_classes() {
    let listed: Vec<(&str, &str)> = generators().iter().map(|g| (g.name(), g.class())).collect();
    assert_eq!(
        listed,
        [
            ("broadleaf", "tree"),
            ("conifer", "tree"),
            ("palm", "tree"),
            ("birch", "tree"),
            ("dead_tree", "tree"),
            ("bush", "bush"),
            ("dry_shrub", "bush"),
            ("leaf_litter", "litter"),
            ("twig_litter", "litter"),
            ("needle_litter", "litter"),
        ]
    );
}

#[test]
fn same_inputs_give_identical_plants_and_seeds_differ() {
    for generator in generators() {
        for detail in Detail::ALL {
            let a = generator.generate(Seed(11), detail);
            assert_eq!(a, generator.generate(Seed(11), detail), "{} is not deterministic", generator.name());
            assert_ne!(a, generator.generate(Seed(12), detail), "{} ignores its seed", generator.name());
        }
    }
}

#[test]
fn default_plants_are_valid_at_both_details() {
    for generator in generators() {
        for detail in Detail::ALL {
            let plant = generator.generate(Seed(5), detail);
            check_parts(&plant).unwrap_or_else(|e| panic!("{} {}: {e}", generator.name(), detail.name()));
            check_size(generator.as_ref(), &plant).unwrap();
        }
    }
}

#[test]
fn far_detail_is_much_lighter_and_near_fits_the_budget() {
    for generator in generators() {
        let near = generator.generate(Seed(2), Detail::Near).triangle_count();
        let far = generator.generate(Seed(2), Detail::Far).triangle_count();
        let (budget, ratio) = match generator.class() {
            "tree" => (300_000, 5),
            "bush" => (100_000, 5),
            _ => (20_000, 2),
        };
        assert!(near <= budget, "{}: {near} triangles at near", generator.name());
        assert!(far * ratio <= near, "{}: far {far} vs near {near}", generator.name());
    }
}

#[test]
fn every_named_parameter_changes_the_geometry() {
    for generator in generators() {
        let base_far = generator.generate(Seed(1), Detail::Far);
        for info in describe(generator.params()) {
            let (lo, hi) = range(&info);
            let value: f64 = info.value.parse().unwrap();
            let toward = if value - lo < hi - value { 0.75 } else { 0.25 };
            let moved = (value + (lo + toward * (hi - lo) - value) * 0.5 - lo) / (hi - lo);
            let mut table = toml::Table::new();
            set(&mut table, &info.path, value_at(&info, moved));
            let changed = generator.with_overrides(&table).unwrap();
            let differs = changed.generate(Seed(1), Detail::Far) != base_far
                || changed.generate(Seed(1), Detail::Near) != generator.generate(Seed(1), Detail::Near);
            assert!(differs, "{}: {} has no effect", generator.name(), info.path);
        }
    }
}

#[test]
fn materials_are_physical_and_parts_are_named() {
    for generator in generators() {
        let plant = generator.generate(Seed(3), Detail::Far);
        for part in &plant.parts {
            let m = &part.material;
            let c = m.base_color;
            match part.name {
                "Bark" => {
                    let family = if generator.name() == "birch" { "birch_bark" } else { "bark" };
                    assert_eq!(m.family, family);
                    assert!(!part.double_sided);
                    let mean = (c.x + c.y + c.z) / 3.0;
                    let (lo, hi) = if generator.name() == "birch" { (0.45, 0.65) } else { (0.05, 0.35) };
                    assert!((lo..=hi).contains(&mean), "{}: bark albedo {c}", generator.name());
                }
                "Leaves" => {
                    assert_eq!(m.family, "leaf");
                    assert!(part.double_sided);
                    assert!((0.3..=0.5).contains(&m.translucency));
                    assert!((0.04..=0.25).contains(&c.max_element()), "{}: leaf albedo {c}", generator.name());
                }
                other => panic!("unexpected part {other}"),
            }
        }
        let names: Vec<&str> = plant.parts.iter().map(|p| p.name).collect();
        match generator.name() {
            "dead_tree" | "twig_litter" => assert_eq!(names, ["Bark"]),
            "leaf_litter" | "needle_litter" => assert_eq!(names, ["Leaves"]),
            _ => assert_eq!(names, ["Bark", "Leaves"]),
        }
    }
}

#[test]
fn leaves_vary_in_colour() {
    let plant = generators()[0].generate(Seed(4), Detail::Far);
    let leaves = plant.parts.iter().find(|p| p.name == "Leaves").unwrap();
    let first = leaves.mesh.colors[0];
    assert!(leaves.mesh.colors.iter().any(|c| (*c - first).length() > 1e-3));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, ..ProptestConfig::default() })]

    #[test]
    fn random_parameters_give_valid_plants(u in prop::collection::vec(0.0f64..=1.0, 23), seed in any::<u64>()) {
        for generator in generators() {
            let generator = randomised(generator.as_ref(), &u);
            let plant = generator.generate(Seed(seed), Detail::Far);
            prop_assert!(check_parts(&plant).is_ok(), "{}: {:?}", generator.name(), check_parts(&plant));
            prop_assert!(check_size(generator.as_ref(), &plant).is_ok(), "{:?}", check_size(generator.as_ref(), &plant));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3, ..ProptestConfig::default() })]

    #[test]
    /// Near builds of the lighter generators (trees are covered at near by the default and
    /// budget tests, and at far over random parameters, to keep this test fast).
    fn random_parameters_give_valid_near_plants(u in prop::collection::vec(0.0f64..=1.0, 23), seed in any::<u64>()) {
        for generator in generators().into_iter().filter(|g| g.class() != "tree" || g.name() == "palm") {
            let generator = randomised(generator.as_ref(), &u);
            let plant = generator.generate(Seed(seed), Detail::Near);
            prop_assert!(check_parts(&plant).is_ok(), "{}: {:?}", generator.name(), check_parts(&plant));
            prop_assert!(plant.triangle_count() <= 350_000, "{}: {}", generator.name(), plant.triangle_count());
        }
    }
}

#[test]
fn out_of_range_and_nan_parameters_are_clamped_into_valid_plants() {
    let mut built = 0;
    for generator in generators() {
        for extreme in [f64::NAN, -1e9, 1e9] {
            let mut table = toml::Table::new();
            for info in describe(generator.params()) {
                let value = match (info.integer, extreme.is_nan()) {
                    (true, true) => toml::Value::Integer(i64::MIN),
                    (true, false) => toml::Value::Integer(extreme as i64),
                    (false, _) => toml::Value::Float(extreme),
                };
                set(&mut table, &info.path, value);
            }
            // Ranges are checked by preset validation, not here: the generator must cope.
            let Ok(wild) = generator.with_overrides(&table) else { continue };
            let plant = wild.generate(Seed(9), Detail::Far);
            built += 1;
            if !plant.parts.is_empty() {
                check_parts(&plant).unwrap_or_else(|e| panic!("{} at {extreme}: {e}", generator.name()));
            }
        }
    }
    assert!(built > 0, "no override was accepted");
}
