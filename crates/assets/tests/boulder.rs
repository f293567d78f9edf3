use std::collections::HashMap;

use glam::Vec3;
use proptest::prelude::*;
use strata_assets::{BoulderParams, boulder};
use strata_core::Seed;
use strata_core::preset::{Validate, describe, from_toml, violations};
use strata_mesh::TriMesh;

/// Everything the output contract promises, checked on one mesh.
fn assert_contract(m: &TriMesh, detail: i64) {
    m.check().unwrap();
    assert_eq!(m.triangle_count(), 20 * 4usize.pow(detail as u32));
    assert_eq!(m.open_edge_count(), 0);

    // Every directed edge once and its reverse once: each edge has exactly two triangles and
    // they agree on orientation. With V - E + F = 2 the surface is a closed sphere.
    let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
    for &[a, b, c] in &m.triangles {
        assert!(a != b && b != c && c != a, "triangle repeats a vertex");
        for e in [(a, b), (b, c), (c, a)] {
            *directed.entry(e).or_default() += 1;
        }
    }
    for (&(u, v), &k) in &directed {
        assert_eq!(k, 1, "directed edge {u}-{v} used {k} times");
        assert_eq!(directed.get(&(v, u)), Some(&1), "edge {u}-{v} has one side only");
    }
    let euler = m.positions.len() as i64 - (directed.len() / 2) as i64 + m.triangles.len() as i64;
    assert_eq!(euler, 2);

    // Outward facing: counter-clockwise triangles enclose a positive volume.
    let volume: f32 = m
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum();
    assert!(volume > 0.05, "volume {volume}");

    let (lo, hi) = m.bounds().unwrap();
    assert_eq!(lo.z, 0.0, "base must rest exactly on z = 0");
    let radius = m.positions.iter().map(|p| p.truncate().length()).fold(0.0f32, f32::max);
    assert!((radius - 1.0).abs() < 1e-5, "horizontal radius {radius}");
    assert!((lo.x + hi.x).abs() < 1e-5 && (lo.y + hi.y).abs() < 1e-5, "not centred: {lo} {hi}");
    assert!(hi.z > 0.2 && hi.z < 2.5, "height {}", hi.z);

    assert_eq!(m.normals.len(), m.positions.len());
    assert!(m.normals.iter().all(|n| n.is_finite() && (n.length() - 1.0).abs() < 1e-4));
    assert_eq!(m.colors.len(), m.positions.len());
    assert!(m.colors.iter().all(|c| c.is_finite() && c.cmpge(Vec3::ZERO).all() && c.cmple(Vec3::ONE).all()));
    assert_eq!(m.attributes.len(), 1);
    let (name, cavity) = &m.attributes[0];
    assert_eq!(name, "cavity");
    assert!(cavity.iter().all(|c| (0.0..=1.0).contains(c)));
}

fn params(detail: i64, roughness: f64, noise_frequency: f64, elongation: f64, flatness: f64) -> BoulderParams {
    BoulderParams { detail, roughness, noise_frequency, elongation, flatness }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn every_boulder_is_closed_manifold_and_finite(
        seed in any::<u64>(),
        detail in 1i64..=4,
        roughness in 0.0f64..=0.6,
        noise_frequency in 0.1f64..=16.0,
        elongation in 1.0f64..=3.0,
        flatness in 0.0f64..=0.6,
    ) {
        let p = params(detail, roughness, noise_frequency, elongation, flatness);
        prop_assert!(p.validate().is_ok());
        assert_contract(&boulder(&p, Seed(seed)), detail);
    }
}

#[test]
fn extremes_and_full_detail_hold_the_contract() {
    for (i, p) in [
        params(6, 0.14, 2.0, 1.6, 0.2),
        params(1, 0.6, 16.0, 3.0, 0.6),
        params(3, 0.6, 0.1, 1.0, 0.0),
        params(2, 0.0, 16.0, 3.0, 0.6),
    ]
    .iter()
    .enumerate()
    {
        assert_contract(&boulder(p, Seed(i as u64)), p.detail);
    }
    let default = BoulderParams::default();
    let m = boulder(&default, Seed(1));
    assert_contract(&m, default.detail);
    assert_eq!(m.triangle_count(), 20480);
}

#[test]
fn flatness_makes_a_flat_base_facing_down() {
    let on_ground = |flatness: f64| {
        let m = boulder(&params(4, 0.2, 3.0, 1.5, flatness), Seed(5));
        let base: Vec<usize> = (0..m.positions.len()).filter(|&i| m.positions[i].z == 0.0).collect();
        let down = base.iter().filter(|&&i| m.normals[i].z < -0.99).count();
        (base.len(), down, m.positions.len())
    };
    let (none, _, _) = on_ground(0.0);
    assert!(none <= 2, "{none} vertices on the ground without a cut");
    let (base, down, total) = on_ground(0.4);
    assert!(base * 10 > total, "only {base} of {total} vertices on the base");
    // Only the rim's vertices see the walls as well.
    assert!(down * 10 > base * 7, "{down} of {base} base normals face down");
}

#[test]
fn same_seed_same_mesh() {
    let p = params(4, 0.3, 4.0, 2.0, 0.3);
    assert_eq!(boulder(&p, Seed(42)), boulder(&p, Seed(42)));
}

#[test]
fn seeds_change_the_shape() {
    let p = BoulderParams { detail: 3, ..BoulderParams::default() };
    let a = boulder(&p, Seed(1));
    for s in 2..6 {
        let b = boulder(&p, Seed(s));
        let mean: f32 =
            a.positions.iter().zip(&b.positions).map(|(p, q)| p.distance(*q)).sum::<f32>() / a.positions.len() as f32;
        assert!(mean > 0.05, "seed {s} moved vertices by {mean} on average");
        assert_ne!(a.bounds(), b.bounds());
    }
}

#[test]
fn cavity_marks_crevices_only() {
    // A smooth body (no relief) is close to convex: nothing is a crevice.
    let smooth = boulder(&params(4, 0.0, 2.0, 1.5, 0.2), Seed(3));
    let max = smooth.attributes[0].1.iter().copied().fold(0.0f32, f32::max);
    assert!(max < 0.2, "smooth boulder has cavity {max}");
    // A rough one has deep crevices, but they are the exception.
    let rough = boulder(&params(4, 0.2, 3.0, 1.5, 0.2), Seed(3));
    let cavity = &rough.attributes[0].1;
    let max = cavity.iter().copied().fold(0.0f32, f32::max);
    let mean = cavity.iter().sum::<f32>() / cavity.len() as f32;
    assert!(max > 0.8, "rough boulder's deepest cavity {max}");
    assert!(mean < 0.2, "rough boulder's mean cavity {mean}");
}

#[test]
fn params_are_described_and_validated() {
    let listed: Vec<String> = describe(&BoulderParams::default()).into_iter().map(|p| p.path).collect();
    assert_eq!(listed, ["detail", "roughness", "noise_frequency", "elongation", "flatness"]);
    assert!(BoulderParams::default().validate().is_ok());

    let base = BoulderParams::default();
    let cases = [
        ("detail", BoulderParams { detail: 0, ..base.clone() }),
        ("detail", BoulderParams { detail: 7, ..base.clone() }),
        ("roughness", BoulderParams { roughness: -0.01, ..base.clone() }),
        ("roughness", BoulderParams { roughness: 0.61, ..base.clone() }),
        ("noise_frequency", BoulderParams { noise_frequency: 0.05, ..base.clone() }),
        ("noise_frequency", BoulderParams { noise_frequency: f64::NAN, ..base.clone() }),
        ("elongation", BoulderParams { elongation: 0.9, ..base.clone() }),
        ("elongation", BoulderParams { elongation: 3.5, ..base.clone() }),
        ("flatness", BoulderParams { flatness: 0.7, ..base.clone() }),
    ];
    for (field, p) in cases {
        let found = violations(&p).0;
        assert_eq!(found.len(), 1, "{p:?}");
        assert_eq!(found[0].0, field);
        // Out-of-range input is clamped, so the contract still holds.
        assert_contract(&boulder(&BoulderParams { detail: p.detail.clamp(1, 3), ..p }, Seed(9)), p.detail.clamp(1, 3));
    }
}

#[test]
fn presets_reject_unknown_and_out_of_range_fields() {
    let ok = "detail = 3\nroughness = 0.2\nnoise_frequency = 2.0\nelongation = 1.5\nflatness = 0.1\n";
    assert_eq!(from_toml::<BoulderParams>(ok, "t").unwrap().detail, 3);
    let e = from_toml::<BoulderParams>(&format!("{ok}colour = 1\n"), "t").unwrap_err();
    assert!(e.to_string().contains("unknown field `colour`"), "{e}");
    let e = from_toml::<BoulderParams>(&ok.replace("flatness = 0.1", "flatness = 0.9"), "t").unwrap_err();
    assert_eq!(e.field, "flatness");
}
