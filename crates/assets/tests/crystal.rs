use proptest::prelude::*;
use strata_assets::{CrystalParams, crystal};
use strata_core::Seed;
use strata_core::preset::{Validate, describe, violations};
use strata_mesh::TriMesh;

/// Triangles of one prism: 12 outline points and 4 rings, or 6 points and 2 rings unbevelled;
/// two fans close them.
fn prism_triangles(bevel: f64) -> usize {
    if bevel > 0.0 { 12 * (2 * 3 + 2) } else { 6 * (2 + 2) }
}

/// Everything the output contract promises, checked on one mesh of `p` (in range).
fn assert_contract(m: &TriMesh, p: &CrystalParams) {
    m.check().unwrap();
    m.check_manifold().unwrap();
    assert_eq!(m.open_edge_count(), 0);
    let prisms = p.count as usize;
    assert_eq!(m.triangle_count(), prisms * prism_triangles(p.bevel));
    // Each prism is a closed sphere: V - E + F = 2 per component.
    let edges = 3 * m.triangles.len() / 2;
    assert_eq!(m.positions.len() as i64 - edges as i64 + m.triangles.len() as i64, 2 * prisms as i64);

    // Outward facing: counter-clockwise triangles enclose a positive volume, at most that of
    // the prisms' bounding cylinders.
    let volume: f32 = m
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum();
    let (length, radius) = (p.length as f32, p.radius as f32);
    let cylinder = std::f32::consts::PI * radius * radius * length;
    assert!(volume > 0.0 && volume < prisms as f32 * cylinder, "volume {volume}");

    let (lo, hi) = m.bounds().unwrap();
    assert!(hi.z <= length * (1.0 + 1e-5), "top {} above length {length}", hi.z);
    assert!(hi.z > 0.5 * length, "top {} of length {length}", hi.z);
    // Sunk, but only by about a radius per prism's lean.
    assert!(lo.z < 0.0 && lo.z > -2.5 * radius, "bottom {} for radius {radius}", lo.z);
    let reach = hi.truncate().max(-lo.truncate()).max_element();
    assert!(reach < 4.0 * radius + length * (p.spread as f32).to_radians().sin(), "reach {reach}");

    assert_eq!(m.normals.len(), m.positions.len());
    assert!(m.normals.iter().all(|n| n.is_finite() && (n.length() - 1.0).abs() < 1e-4));
}

fn params(
    count: i64,
    length: f64,
    radius: f64,
    length_jitter: f64,
    spread: f64,
    tip: f64,
    bevel: f64,
) -> CrystalParams {
    CrystalParams { count, length, radius, length_jitter, spread, tip, bevel }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn every_cluster_is_closed_manifold_and_within_its_bounds(
        seed in any::<u64>(),
        count in 1i64..=40,
        length in 0.02f64..=3.0,
        thickness in 0.0f64..=0.25,
        length_jitter in 0.0f64..=0.9,
        spread in 0.0f64..=80.0,
        tip in 0.05f64..=0.6,
        bevel in prop_oneof![Just(0.0), 0.0f64..=0.3],
    ) {
        let radius = (thickness * length).clamp(0.002, 0.5);
        let p = params(count, length, radius, length_jitter, spread, tip, bevel);
        prop_assert!(p.validate().is_ok());
        assert_contract(&crystal(&p, Seed(seed)), &p);
    }
}

#[test]
fn the_default_cluster_holds_the_contract() {
    let p = CrystalParams::default();
    let m = crystal(&p, Seed(1));
    assert_contract(&m, &p);
    assert_eq!(m.triangle_count(), 7 * 96);
}

#[test]
fn bevels_keep_the_facets_flat() {
    // The share of one prism's surface shaded flat and true: triangles whose three vertex
    // normals are all within half a degree of the triangle's own.
    let flat = |bevel: f64| {
        let m = crystal(&params(1, 1.0, 0.1, 0.0, 0.0, 0.2, bevel), Seed(3));
        let (mut flat, mut all) = (0.0, 0.0);
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let n = (b - a).cross(c - a);
            let area = 0.5 * n.length();
            all += area;
            if t.iter().all(|&i| m.normals[i as usize].dot(n.normalize()) > 0.5f32.to_radians().cos()) {
                flat += area;
            }
        }
        flat / all
    };
    assert!(flat(0.06) > 0.8, "bevelled: {} of the surface shaded flat", flat(0.06));
    // Without bevels a prism is shaded as if it were round.
    assert!(flat(0.0) < 0.05, "sharp: {} of the surface shaded flat", flat(0.0));
}

#[test]
fn length_scales_the_cluster_up() {
    let top = |length: f64| crystal(&params(5, length, 0.04, 0.3, 30.0, 0.2, 0.06), Seed(8)).bounds().unwrap().1.z;
    let (short, long) = (top(0.3), top(1.2));
    assert!(long > 3.5 * short && long < 4.2 * short, "top {short} at 0.3 m, {long} at 1.2 m");
}

#[test]
fn same_seed_same_mesh_other_seed_other_mesh() {
    let p = CrystalParams::default();
    let a = crystal(&p, Seed(42));
    assert_eq!(a, crystal(&p, Seed(42)));
    let bytes = |m: &TriMesh| m.positions.iter().flat_map(|v| v.to_array()).map(f32::to_bits).collect::<Vec<_>>();
    assert_eq!(bytes(&a), bytes(&crystal(&p, Seed(42))));
    for s in 43..47 {
        let b = crystal(&p, Seed(s));
        assert_eq!(a.positions.len(), b.positions.len());
        let mean: f32 =
            a.positions.iter().zip(&b.positions).map(|(p, q)| p.distance(*q)).sum::<f32>() / a.positions.len() as f32;
        assert!(mean > 0.02, "seed {s} moved vertices by {mean} m on average");
    }
}

#[test]
fn more_prisms_keep_the_others_shapes() {
    let few = crystal(&params(3, 0.5, 0.05, 0.5, 40.0, 0.2, 0.06), Seed(5));
    let many = crystal(&params(3 + 4, 0.5, 0.05, 0.5, 40.0, 0.2, 0.06), Seed(5));
    // The patch the prisms stand on widens with their number, so compare shapes and leans,
    // not places: every prism's edge lengths and normals stay.
    let lengths = |m: &TriMesh, k: usize| -> Vec<f32> {
        m.triangles[..k].iter().map(|t| m.positions[t[0] as usize].distance(m.positions[t[1] as usize])).collect()
    };
    let k = few.triangle_count();
    assert!(lengths(&few, k).iter().zip(&lengths(&many, k)).all(|(x, y)| (x - y).abs() < 1e-5));
    assert!(few.normals.iter().zip(&many.normals).all(|(n, m)| n.distance(*m) < 1e-5));
    assert_ne!(few.positions[..], many.positions[..few.positions.len()], "the patch did not widen");
}

#[test]
fn params_are_described_and_clamped() {
    let listed: Vec<String> = describe(&CrystalParams::default()).into_iter().map(|p| p.path).collect();
    assert_eq!(listed, ["count", "length", "radius", "length_jitter", "spread", "tip", "bevel"]);
    assert!(CrystalParams::default().validate().is_ok());

    let base = CrystalParams::default();
    let cases = [
        ("count", CrystalParams { count: 0, ..base.clone() }, CrystalParams { count: 1, ..base.clone() }),
        ("count", CrystalParams { count: 41, ..base.clone() }, CrystalParams { count: 40, ..base.clone() }),
        ("length", CrystalParams { length: 5.0, ..base.clone() }, CrystalParams { length: 3.0, ..base.clone() }),
        ("spread", CrystalParams { spread: f64::NAN, ..base.clone() }, CrystalParams { spread: 0.0, ..base.clone() }),
        ("radius", CrystalParams { radius: 0.2, ..base.clone() }, CrystalParams { radius: 0.1125, ..base.clone() }),
        ("radius", CrystalParams { radius: -1.0, ..base.clone() }, CrystalParams { radius: 0.002, ..base.clone() }),
        (
            "length_jitter",
            CrystalParams { length_jitter: 1.5, ..base.clone() },
            CrystalParams { length_jitter: 0.9, ..base.clone() },
        ),
        ("spread", CrystalParams { spread: 120.0, ..base.clone() }, CrystalParams { spread: 80.0, ..base.clone() }),
        ("tip", CrystalParams { tip: 0.0, ..base.clone() }, CrystalParams { tip: 0.05, ..base.clone() }),
        ("bevel", CrystalParams { bevel: -0.1, ..base.clone() }, CrystalParams { bevel: 0.0, ..base.clone() }),
        ("bevel", CrystalParams { bevel: 0.9, ..base.clone() }, CrystalParams { bevel: 0.3, ..base.clone() }),
    ];
    for (field, bad, clamped) in cases {
        let found = violations(&bad).0;
        assert_eq!(found.len(), 1, "{bad:?}");
        assert_eq!(found[0].0, field);
        // Out-of-range input makes exactly the mesh of the nearest value in range.
        let m = crystal(&bad, Seed(9));
        assert_eq!(m, crystal(&clamped, Seed(9)), "{field}");
        assert_contract(&m, &clamped);
    }
}
