use std::collections::BTreeSet;

use glam::Vec3;
use strata_plants::Detail;
use strata_sdf::{TerrainSdf, TerrainShape};

use super::*;

fn shape(text: &str) -> TerrainShape {
    toml::from_str(text).unwrap()
}

/// Hills 8 m high sloping into water at level 0.
fn hills() -> TerrainShape {
    shape(
        "[ground]\namplitude = 8.0\nfeature_size = 60.0\noctaves = 4\nlacunarity = 2.0\ngain = 0.5\nslope = 0.0\n\
         [water]\nlevel = 0.0\nbeach_height = 1.0\n",
    )
}

/// A boulder placement: 2 m apart out to 80 m, with `extra` lines replacing those or adding.
fn placement(extra: &str) -> Placement {
    let mut table: toml::Table =
        toml::from_str("generator = \"boulder\"\nmin_distance = 2.0\nmax_distance = 80.0").unwrap();
    table.extend(toml::from_str::<toml::Table>(extra).unwrap());
    table.try_into().unwrap()
}

fn field() -> TerrainSdf {
    TerrainSdf::for_scene(&hills(), Seed(3))
}

fn slope_deg(field: &TerrainSdf, p: Vec3) -> f32 {
    let e = 0.05;
    let d = |o: Vec3| field.distance(p + o) - field.distance(p - o);
    let n = Vec3::new(d(Vec3::X * e), d(Vec3::Y * e), d(Vec3::Z * e)).normalize();
    n.z.acos().to_degrees()
}

#[test]
fn the_masks_hold() {
    let field = field();
    let eyes = [Vec3::new(0.0, 0.0, 30.0)];
    let p = placement("slope_max_deg = 12.0\nabove_water_min = 0.5\ncamera_clearance = 6.0\nsink = 0.0");
    let all = place(&placement("sink = 0.0"), Seed(1), &field, &Eyes { points: &eyes, cameras: &[] }, None);
    let masked = place(&p, Seed(1), &field, &Eyes { points: &eyes, cameras: &[] }, None);
    assert!(masked.len() > 100 && masked.len() < all.len(), "{} of {}", masked.len(), all.len());
    for b in &masked {
        assert!(b.position.z >= 0.5 - 1e-3, "under the water line: {}", b.position);
        assert!(b.position.truncate().length() >= 6.0, "inside the clearance: {}", b.position);
        assert!(slope_deg(&field, b.position) <= 12.5, "too steep at {}", b.position);
        assert!(field.distance(b.position).abs() < 0.05, "not on the surface: {}", b.position);
    }
    // Without the masks some would be in the water, on steep ground or next to the camera.
    assert!(all.iter().any(|b| b.position.z < 0.5 || slope_deg(&field, b.position) > 12.5));
}

#[test]
fn placements_are_the_same_whatever_the_reach() {
    let field = field();
    let eyes = [Vec3::new(0.0, 0.0, 30.0)];
    let small = place(&placement("max_distance = 30.0"), Seed(2), &field, &Eyes { points: &eyes, cameras: &[] }, None);
    let large = place(&placement("max_distance = 70.0"), Seed(2), &field, &Eyes { points: &eyes, cameras: &[] }, None);
    assert!(!small.is_empty() && small.len() < large.len());
    for b in &small {
        let same = large.iter().find(|a| a.id == b.id).expect("kept in the larger reach");
        assert_eq!(same, b);
    }
    let again = place(&placement("max_distance = 30.0"), Seed(2), &field, &Eyes { points: &eyes, cameras: &[] }, None);
    assert_eq!(small, again);
}

#[test]
fn patches_cluster_and_near_follows_its_entry() {
    let field = field();
    let eyes = [Vec3::new(0.0, 0.0, 30.0)];
    let all = place(&placement(""), Seed(4), &field, &Eyes { points: &eyes, cameras: &[] }, None);
    let patchy = place(
        &placement("patch_cover = 0.3\npatch_size = 20.0"),
        Seed(4),
        &field,
        &Eyes { points: &eyes, cameras: &[] },
        None,
    );
    assert!(patchy.len() * 2 < all.len() && !patchy.is_empty(), "{} of {}", patchy.len(), all.len());
    let trees: Vec<Vec3> = patchy.iter().map(|b| b.position).collect();
    let under = place(
        &placement("near_radius = 3.0\nmin_distance = 0.5"),
        Seed(5),
        &field,
        &Eyes { points: &eyes, cameras: &[] },
        Some(&trees),
    );
    assert!(!under.is_empty());
    for b in &under {
        assert!(trees.iter().any(|t| t.truncate().distance(b.position.truncate()) <= 3.0));
    }
}

#[test]
fn a_preset_names_the_bad_field() {
    let bad: Result<Placement, _> = toml::from_str("generator = \"oak_tree_9\"\nmin_distance = 2.0");
    assert!(bad.unwrap_err().to_string().contains("unknown generator `oak_tree_9` (one of boulder"));
    let bad: Result<Placement, _> =
        toml::from_str("generator = \"boulder\"\nmin_distance = 2.0\n[shape]\nroughnes = 0.1");
    assert!(bad.unwrap_err().to_string().contains("roughnes"));
    let wide = placement("[shape]\nroughness = 0.9");
    let v = strata_core::preset::violations(&wide);
    assert_eq!(v.0[0].0, "shape.roughness", "{v:?}");
}

#[test]
fn every_catalogued_generator_has_a_unique_name() {
    let names: Vec<&str> = catalogue().iter().map(|g| g.name()).collect::<Vec<_>>().leak().to_vec();
    let unique: BTreeSet<&str> = names.iter().copied().collect();
    assert_eq!(unique.len(), names.len(), "{names:?}");
}

#[test]
fn variant_noise_makes_clumps() {
    let field = field();
    let eyes = [Vec3::new(0.0, 0.0, 30.0)];
    // The share of instances whose nearest neighbour has the same variant.
    let same_as_neighbour = |extra: &str| {
        let placed = place(&placement(extra), Seed(6), &field, &Eyes { points: &eyes, cameras: &[] }, None);
        let same = placed
            .iter()
            .filter(|b| {
                let nearest = placed
                    .iter()
                    .filter(|o| o.id != b.id)
                    .min_by(|x, y| x.position.distance(b.position).total_cmp(&y.position.distance(b.position)));
                nearest.is_some_and(|o| o.variant == b.variant)
            })
            .count();
        same as f64 / placed.len().max(1) as f64
    };
    let random = same_as_neighbour("variants = 8");
    let clumped = same_as_neighbour("variants = 8\nvariant_patch_size = 40.0");
    assert!(random < 0.2 && clumped > 0.4, "same variant as the nearest: {random} drawn, {clumped} by noise");
}

/// Most triangles one of the added generators may emit at its defaults, Near.
fn added_budget(name: &str) -> usize {
    match name {
        "tussock" => 25_000,
        "star_coral" | "pebbles" | "boulder_pile" => 40_000,
        "elkhorn_coral" | "fan_coral" => 50_000,
        _ => 12_000,
    }
}

#[test]
fn every_added_generator_builds_closed_where_it_should_within_its_budget() {
    // Solids are closed; blades, leaves, petals, thalli and the like are open sheets.
    const SOLIDS: [&str; 5] = ["Bark", "Stones", "Cap", "Center", "Body"];
    for name in crate::ADDED_FOR_INFINIGEN {
        let g = find(name).unwrap_or_else(|e| panic!("{e}"));
        assert!(!strata_core::preset::describe(g.params()).is_empty(), "{name}: no parameters to list");
        let mut triangles = Vec::new();
        for detail in Detail::ALL {
            let plant = g.generate(Seed(1), detail);
            assert!(!plant.parts.is_empty(), "{name} {detail:?}: nothing built");
            for part in &plant.parts {
                let what = format!("{name} {detail:?} {}", part.name);
                part.mesh.check().unwrap_or_else(|e| panic!("{what}: {e}"));
                part.mesh.check_manifold().unwrap_or_else(|e| panic!("{what}: {e}"));
                if SOLIDS.contains(&part.name) {
                    assert_eq!(part.mesh.open_edge_count(), 0, "{what}: a solid with open edges");
                }
            }
            triangles.push(plant.triangle_count());
        }
        assert!(triangles[0] <= added_budget(name), "{name}: {} triangles at Near", triangles[0]);
        assert!(triangles[1] * 4 <= triangles[0], "{name}: Far {} of Near {}", triangles[1], triangles[0]);
    }
}
