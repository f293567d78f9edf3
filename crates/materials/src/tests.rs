use super::*;
use graph::Point;

fn at(x: f32, y: f32, z: f32) -> Point {
    Point { position: Vec3::new(x, y, z), uv: Vec2::new(x, y), up: 1.0 }
}

#[test]
fn every_family_has_unique_name_and_a_graph_that_evaluates_within_physical_ranges() {
    let mut names: Vec<&str> = catalogue().iter().map(|f| f.name).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), catalogue().len());
    for f in catalogue() {
        let m = Material::with_values(f, &[], Seed(7)).unwrap();
        let samples: Vec<_> =
            (0..400).map(|k| m.sample(&at(k as f32 * 0.037, k as f32 * 0.011, 0.3 * k as f32 * 0.01))).collect();
        for s in &samples {
            assert!(s.color.is_finite() && s.roughness.is_finite() && s.height.is_finite(), "{}: {s:?}", f.name);
            assert!(s.color.max_element() <= 0.95 && s.color.min_element() >= 0.0, "{}: albedo {}", f.name, s.color);
            assert!((0.0..=1.0).contains(&s.roughness), "{}: roughness {}", f.name, s.roughness);
            assert!(s.displacement.abs() <= 0.5, "{}: displacement {}", f.name, s.displacement);
        }
        // A pattern, not a flat colour (water's pattern is its waves' bump).
        let first = samples[0];
        let varies = |s: &graph::Sample| {
            (s.color - first.color).abs().max_element() > 0.005 || (s.height - first.height).abs() > 0.01
        };
        assert!(samples.iter().any(varies), "{} is uniform", f.name);
    }
}

#[test]
fn parameters_vary_per_seed_and_overrides_are_checked() {
    let sand = find("sand").unwrap();
    let a = Material::with_values(sand, &[], Seed(1)).unwrap();
    let b = Material::with_values(sand, &[], Seed(2)).unwrap();
    assert_ne!(a.values, b.values);
    assert_ne!(a.digest(), b.digest());
    assert_eq!(a.digest(), Material::with_values(sand, &[], Seed(1)).unwrap().digest());
    let table: toml::Table = toml::from_str("ripple_height = 0.02\ncolor = [0.4, 0.3, 0.2]").unwrap();
    let m = Material::new(sand, &table, Seed(1)).unwrap();
    assert_eq!(m.values["ripple_height"], ParamValue::Number(0.02));
    for (bad, says) in [
        ("ripple_hieght = 0.02", "unknown parameter `ripple_hieght`"),
        ("ripple_height = 3.0", "outside"),
        ("color = 0.4", "must be [r, g, b]"),
        ("color = [0.99, 0.3, 0.2]", "outside"),
    ] {
        let table: toml::Table = toml::from_str(bad).unwrap();
        let e = Material::new(sand, &table, Seed(1)).unwrap_err();
        assert!(e.contains(says), "{bad}: {e}");
    }
    assert!(find("sandd").unwrap_err().contains("unknown material family `sandd`"));
}

#[test]
fn displacing_families_move_the_ground_by_centimetres_and_the_rest_not_at_all() {
    for f in catalogue() {
        let m = Material::with_values(f, &[], Seed(3)).unwrap();
        let d: Vec<f32> =
            (0..500).map(|k| m.displacement(Vec3::new(k as f32 * 0.013, k as f32 * 0.007, 0.0), 1.0)).collect();
        let spread = d.iter().cloned().fold(f32::MIN, f32::max) - d.iter().cloned().fold(f32::MAX, f32::min);
        if f.displaces() {
            assert!(spread > 1e-3 && spread < 0.3, "{}: displacement spread {spread}", f.name);
        } else {
            assert_eq!(spread, 0.0, "{}", f.name);
        }
    }
    assert!(find("sand").unwrap().displaces() && !find("granite").unwrap().displaces());
}

#[test]
fn a_bake_tiles_seamlessly_and_keeps_the_graphs_mean_colour() {
    let m = Material::with_values(find("soil").unwrap(), &[], Seed(5)).unwrap();
    let n = 64;
    let bake = bake::bake(&m, n);
    assert_eq!((bake.color.len(), bake.normal.len()), (n * n, n * n));
    // Opposite edges are as close as neighbouring texels inside the tile.
    let at = |x: usize, y: usize| bake.color[y * n + x];
    let seam: f32 = (0..n).map(|y| (at(0, y) - at(n - 1, y)).length()).sum::<f32>() / n as f32;
    let inside: f32 = (0..n).map(|y| (at(n / 2, y) - at(n / 2 - 1, y)).length()).sum::<f32>() / n as f32;
    assert!(seam < 2.0 * inside + 1e-3, "seam {seam} against {inside} inside");
    let mean = bake.mean_color();
    let graph_mean = m.mean_color();
    assert!((mean - graph_mean).length() < 0.1 * graph_mean.length(), "bake {mean} graph {graph_mean}");
    assert!(bake.normal.iter().all(|v| (v.length() - 1.0).abs() < 1e-3 && v.z > 0.0));
    let (d, r, nm) = bake.images();
    assert_eq!((d.len(), r.len(), nm.len()), (3 * n * n, n * n, 3 * n * n));
}

#[test]
fn the_graph_json_names_its_parameters_and_every_node_type() {
    let f = find("sandstone").unwrap();
    let json: serde_json::Value = serde_json::from_str(&f.graph.to_json()).unwrap();
    let nodes = json["nodes"].as_array().unwrap();
    assert!(nodes.iter().all(|n| n["op"].is_string() && n["ty"].is_string()));
    assert!(f.graph.to_json().contains("\"param\":\"band_spacing\""));
    assert!(json["outputs"]["displacement"].is_object());
}

#[test]
fn authored_materials_are_checked_field_by_field() {
    let p = |n: &str, v: &[f64]| (n.to_owned(), v.to_vec());
    assert!(check_authored("sand", &[p("ripple_height", &[0.01]), p("color", &[0.4, 0.3, 0.2])]).is_ok());
    for (family, params, says) in [
        ("sandd", vec![], "strata:material:family: unknown material family `sandd`"),
        ("sand", vec![p("ripple_height", &[0.5])], "strata:material:params:ripple_height: 0.5 is outside"),
        ("sand", vec![p("ripples", &[0.5])], "strata:material:params:ripples: not a parameter"),
        ("sand", vec![p("color", &[0.5])], "strata:material:params:color: 1 values"),
    ] {
        let e = check_authored(family, &params).unwrap_err();
        assert!(e.starts_with(says), "{e}");
    }
}

/// The parameters an input of a graph's JSON depends on, through the nodes it reads.
fn params_behind(input: &serde_json::Value, nodes: &serde_json::Value, out: &mut Vec<String>) {
    match input {
        serde_json::Value::Object(m) => {
            if let Some(name) = m.get("param").and_then(|p| p.as_str()) {
                out.push(name.to_owned());
            } else if let Some(node) = m.get("node").and_then(|n| n.as_u64()) {
                params_behind(&nodes[node as usize], nodes, out);
            } else {
                m.values().for_each(|v| params_behind(v, nodes, out));
            }
        }
        serde_json::Value::Array(a) => a.iter().for_each(|v| params_behind(v, nodes, out)),
        _ => {}
    }
}

#[test]
fn the_emissive_families_glow_by_a_parameter() {
    let emissive: Vec<&Family> = catalogue().iter().filter(|f| f.graph.outputs.emission.is_some()).collect();
    let names: Vec<&str> = emissive.iter().map(|f| f.name).collect();
    assert_eq!(names, ["lava", "crystal", "jellyfish"]);
    for f in emissive {
        // An override of `glow` reaches the Cycles shader only if the emission depends on it.
        let json: serde_json::Value = serde_json::from_str(&f.graph.to_json()).unwrap();
        let mut behind = Vec::new();
        params_behind(&json["outputs"]["emission"], &json["nodes"], &mut behind);
        assert!(behind.iter().any(|p| p == "glow"), "{}: emission depends on {behind:?}", f.name);
    }
}

#[test]
fn only_glowing_families_have_a_mean_emission_and_it_follows_glow() {
    for f in catalogue() {
        let m = Material::with_values(f, &[], Seed(1)).unwrap();
        let glow = m.mean_emission();
        assert_eq!(glow.max_element() > 0.0, f.graph.outputs.emission.is_some(), "{}: {glow}", f.name);
        if f.param("glow").is_some() {
            let dim = Material::with_values(f, &[("glow", ParamValue::Number(1.0))], Seed(1)).unwrap();
            let bright = Material::with_values(f, &[("glow", ParamValue::Number(10.0))], Seed(1)).unwrap();
            assert!(bright.mean_emission().max_element() > 5.0 * dim.mean_emission().max_element(), "{}", f.name);
        }
    }
}

#[test]
fn only_the_jellyfish_is_see_through_and_its_translucency_decides_how_far() {
    let see_through: Vec<&str> =
        catalogue().iter().filter(|f| f.graph.outputs.transmission.is_some()).map(|f| f.name).collect();
    assert_eq!(see_through, ["jellyfish"]);
    for f in catalogue() {
        // Opaque graphs serialise as they did before transmission existed.
        let json: serde_json::Value = serde_json::from_str(&f.graph.to_json()).unwrap();
        let has = json["outputs"].get("transmission").is_some();
        assert_eq!(has, f.graph.outputs.transmission.is_some(), "{}", f.name);
        let m = Material::with_values(f, &[], Seed(2)).unwrap();
        assert_eq!(m.mean_transmission() > 0.0, has, "{}: {}", f.name, m.mean_transmission());
    }
    let jelly = find("jellyfish").unwrap();
    let json: serde_json::Value = serde_json::from_str(&jelly.graph.to_json()).unwrap();
    let mut behind = Vec::new();
    params_behind(&json["outputs"]["transmission"], &json["nodes"], &mut behind);
    assert!(behind.iter().any(|p| p == "translucency"), "transmission depends on {behind:?}");
    let through = |t: f32| {
        let m = Material::with_values(jelly, &[("translucency", ParamValue::Number(t))], Seed(2)).unwrap();
        m.mean_transmission()
    };
    let (clear, cloudy, opaque) = (through(0.95), through(0.4), through(0.0));
    assert!(clear > 0.7 && clear < 0.95, "translucency 0.95 lets {clear} through");
    assert!(cloudy > 0.2 && cloudy < clear, "translucency 0.4 lets {cloudy} through");
    assert_eq!(opaque, 0.0);
}

#[test]
fn the_shells_bands_run_across_its_growth_direction() {
    // Colour changes faster along u (growth: band after band) than along v (along one band).
    let m = Material::with_values(find("shell").unwrap(), &[], Seed(4)).unwrap();
    let colour = |u: f32, v: f32| m.sample(&Point { position: Vec3::ZERO, uv: Vec2::new(u, v), up: 1.0 }).color;
    let step = 0.001;
    let change = |du: f32, dv: f32| -> f32 {
        (0..400)
            .map(|k| {
                let (u, v) = (0.05 + k as f32 * 0.0007, 0.1 + k as f32 * 0.0003);
                (colour(u + du, v + dv) - colour(u, v)).length()
            })
            .sum()
    };
    let (along_u, along_v) = (change(step, 0.0), change(0.0, step));
    assert!(along_u > 2.0 * along_v, "along u {along_u}, along v {along_v}");
}
