//! Columnar cactus (Cereus, saguaro): a ribbed trunk with a few arms that leave it sideways
//! and curve up, after Infinigen's Columnar Cactus parameters.

use std::f32::consts::{FRAC_PI_2, TAU};

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use super::body::{Ribs, column_radius, ribbed};
use super::spines::{Areole, SpineParams, spines};
use crate::assemble::{Measure, fit, part, plant};
use crate::look::{cactus, painted, spine, vary};
use crate::paths::{curve, heading, point_at};
use crate::random::{between, signed, unit};

pub const HEIGHT_RANGE: (f32, f32) = (1.0, 5.0);

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct ColumnarParams {
    /// trunk length, metres
    #[param(range = 1.0..=5.0, default = 2.5, unit = "m")]
    pub height: f64,
    /// trunk radius at the ground, metres
    #[param(range = 0.08..=0.35, default = 0.18, unit = "m")]
    pub base_radius: f64,
    /// ribs around the trunk and arms
    #[param(range = 5..=20, default = 12)]
    pub groove_count: i64,
    /// groove depth, fraction of the radius
    #[param(range = 0.0..=0.35, default = 0.15)]
    pub groove_scale: f64,
    /// arms
    #[param(range = 0..=6, default = 3)]
    pub branch_count: i64,
    /// arm radius, fraction of the trunk's
    #[param(range = 0.4..=0.9, default = 0.7)]
    pub radius_decay_branch: f64,
    /// taper of trunk and arms towards the top
    #[param(range = 0.0..=0.5, default = 0.15)]
    pub radius_decay_root: f64,
    /// waviness of trunk and arms, fraction of height
    #[param(range = 0.0..=0.15, default = 0.04)]
    pub perturbation_scale: f64,
    #[param(section, default = SpineParams::new(0.7, 5, 0.03))]
    pub spikes: SpineParams,
}

pub fn species() -> Species<ColumnarParams> {
    Species {
        name: "cactus_columnar",
        class: "cactus",
        description: "a columnar cactus: a ribbed trunk with arms curving up, spiny ribs",
        params: ColumnarParams::default(),
        build,
    }
}

/// Near triangles for the ribbed bodies, and for bodies and needles together.
const BODY_BUDGET: usize = 34_000;
const BUDGET: usize = 58_000;

fn build(p: &ColumnarParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let height = p.height as f32;
    let r0 = p.base_radius as f32;
    let taper = p.radius_decay_root as f32;
    let wobble = p.perturbation_scale as f32;
    let arm_ratio = p.radius_decay_branch as f32;
    let ribs = Ribs {
        count: p.groove_count as u32,
        depth: p.groove_scale as f32,
        twist: 0.0,
        per_rib: match detail {
            Detail::Near => 4,
            Detail::Far => 2,
        },
    };
    // Rings about every 7 cm, sparser where trunk and arms would exceed the body budget (a
    // third as many at Far); areoles on every ring.
    let arms = p.branch_count as u32;
    let total_length = height * (1.0 + 0.65 * arms as f32);
    let near_spacing = (total_length * (ribs.count * 4 * 2) as f32 / BODY_BUDGET as f32).max(0.07);
    let (spacing, fewest) = match detail {
        Detail::Near => (near_spacing, 6),
        Detail::Far => (3.0 * near_spacing, 2),
    };
    let mut rng = seed.child("shape").rng();

    let mut skin = TriMesh::default();
    let mut areoles: Vec<Areole> = Vec::new();
    let mut add = |path: &[Vec3], r: f32, length: f32| {
        let n = path.len();
        let radii: Vec<f32> = (0..n).map(|i| column_radius(i as f32 / (n - 1) as f32, r, length, taper)).collect();
        let t = point_at(path, 1.0).1;
        let body = ribbed(path, &radii, ribs, path[n - 1] + t * radii[n - 1] * 0.5, 1, p.spikes.top_cap());
        geom::append(&mut skin, &body.mesh);
        areoles.extend(body.areoles);
    };

    let trunk_rings = ((height / spacing) as u32).clamp(fewest, 64);
    let lean = heading(TAU * unit(&mut rng), 0.05 * unit(&mut rng));
    let trunk = waved(curve(Vec3::ZERO, height, trunk_rings, |_| lean), wobble * height, seed.child("trunk"));
    add(&trunk, r0, height);

    let first_azimuth = TAU * unit(&mut rng);
    for a in 0..arms {
        let mut rng = seed.child("arm").index(a as u64).rng();
        let from = between(&mut rng, 0.25, 0.6);
        let at = trunk[((from * trunk_rings as f32) as usize).min(trunk.len() - 1)];
        let azimuth = first_azimuth + TAU * a as f32 / arms as f32 * (1.0 + 0.2 * signed(&mut rng));
        let length = (height * (1.0 - from)) * between(&mut rng, 0.5, 0.85);
        // Out sideways from inside the trunk, then up: the elbow is long enough to carry the
        // arm about three trunk radii out (a smoothstep turn travels half its length sideways)
        // before it rises parallel to the trunk.
        let trunk_radius = column_radius(from, r0, height, taper);
        let r = trunk_radius * arm_ratio;
        let elbow = (between(&mut rng, 5.0, 7.0) * trunk_radius / length).clamp(0.15, 0.7);
        let rings = ((length / spacing) as u32).clamp(fewest, 48);
        let path = curve(at, length, rings, |t| {
            let up = (t / elbow).min(1.0);
            heading(azimuth, FRAC_PI_2 * (1.0 - up * up * (3.0 - 2.0 * up)))
        });
        add(&waved(path, wobble * length, seed.child("arm wave").index(a as u64)), r, length);
    }

    let green = vary(&mut seed.child("colour").rng(), super::SKIN, 0.15);
    let needles =
        spines(&p.spikes, &areoles, BUDGET.saturating_sub(skin.triangle_count()), seed.child("spines"), detail);
    let mut plant = plant([
        part("Body", cactus(green), false, painted(skin, green)),
        part("Spines", spine(super::SPINE), false, needles),
    ]);
    fit(&mut plant, Measure::Height, HEIGHT_RANGE.0, HEIGHT_RANGE.1);
    plant
}

/// `path` with a smooth sideways wave of about `amount` (metres), growing from nothing at
/// its start so that the base stays put.
fn waved(mut path: Vec<Vec3>, amount: f32, seed: Seed) -> Vec<Vec3> {
    let mut rng = seed.rng();
    let (fx, fy) = (between(&mut rng, 0.6, 1.6), between(&mut rng, 0.6, 1.6));
    let (px, py) = (TAU * unit(&mut rng), TAU * unit(&mut rng));
    let n = path.len().max(2);
    for (i, p) in path.iter_mut().enumerate() {
        let s = i as f32 / (n - 1) as f32;
        let x = libm::sinf(TAU * fx * s + px) - libm::sinf(px);
        let y = libm::sinf(TAU * fy * s + py) - libm::sinf(py);
        *p += Vec3::new(x, y, 0.0) * (0.25 * amount * s);
    }
    path
}
