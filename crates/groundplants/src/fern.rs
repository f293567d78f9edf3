//! A fern: bipinnate fronds arching out from a crown. Each frond is a rachis (tube) carrying
//! pinnae on both sides, each pinna leaflets on both sides (at Far, each pinna is a single
//! leaf-shaped ribbon). Young fronds stand upright and curl at the tip (fiddleheads); after
//! Infinigen's Fern parameters.

use std::f32::consts::{PI, TAU};
use std::ops::RangeInclusive;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor};
use strata_core::{Rng, Seed};
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, fit, part, plant};
use crate::look::{leaf, painted, painted_along, stem, vary};
use crate::paths::{across, curve, heading, keep_above, point_at};
use crate::random::{gauss, signed};
use strata_core::preset::{clamp_count as count, clamp_real as real};

/// The fern's top lies in this range (metres).
pub const HEIGHT: (f32, f32) = (0.4, 1.2);

const NUM_PINNAE: RangeInclusive<i64> = 3..=14;
const NUM_PINNA: RangeInclusive<i64> = 6..=30;
const NUM_LEAVES: RangeInclusive<i64> = 2..=12;
const FROND_LENGTH: RangeInclusive<f64> = 0.4..=1.3;
const AGE: RangeInclusive<f64> = 0.0..=1.0;
const AGE_VARIETY: RangeInclusive<f64> = 0.0..=0.5;
const PINNAE_ROTATION: RangeInclusive<f64> = 0.2..=1.3;
const PINNAE_ROTATION_RANDOMNESS: RangeInclusive<f64> = 0.0..=0.5;
const PINNAE_GRAVITY: RangeInclusive<f64> = 0.0..=1.5;
const PINNA_ROTATION: RangeInclusive<f64> = 0.6..=1.5;
const PINNAE_CONTOUR: RangeInclusive<f64> = 0.0..=1.0;
const LEAF_WIDTH_RANDOMNESS: RangeInclusive<f64> = 0.0..=0.5;

/// Leaf triangles allowed at Near; leaflets per pinna are reduced to stay within it.
const LEAF_BUDGET: usize = 17_000;
/// Triangles of one leaflet (a four-point pointed ribbon).
const LEAFLET_TRIANGLES: usize = 4;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FernParams {
    pub num_pinnae: i64,
    pub num_pinna: i64,
    pub num_leaves: i64,
    pub frond_length: f64,
    pub age: f64,
    pub age_variety: f64,
    pub pinnae_rotation: f64,
    pub pinnae_rotation_randomness: f64,
    pub pinnae_gravity: f64,
    pub pinna_rotation: f64,
    pub pinnae_contour: f64,
    pub leaf_width_randomness: f64,
}

impl Default for FernParams {
    fn default() -> Self {
        FernParams {
            num_pinnae: 8,
            num_pinna: 16,
            num_leaves: 6,
            frond_length: 0.75,
            age: 0.75,
            age_variety: 0.2,
            pinnae_rotation: 0.6,
            pinnae_rotation_randomness: 0.15,
            pinnae_gravity: 0.7,
            pinna_rotation: 1.1,
            pinnae_contour: 0.5,
            leaf_width_randomness: 0.2,
        }
    }
}

impl Params for FernParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.integer("num_pinnae", self.num_pinnae, NUM_PINNAE, "fronds from the crown");
        v.integer("num_pinna", self.num_pinna, NUM_PINNA, "pinnae per side of a frond (half at Far)");
        v.integer(
            "num_leaves",
            self.num_leaves,
            NUM_LEAVES,
            "leaflets per side of a pinna (Near; capped by the budget)",
        );
        v.number("frond_length", self.frond_length, FROND_LENGTH, "length of a grown frond, metres");
        v.number("age", self.age, AGE, "frond age: young fronds are short, upright and curled at the tip");
        v.number("age_variety", self.age_variety, AGE_VARIETY, "age deviation between fronds");
        v.number(
            "pinnae_rotation",
            self.pinnae_rotation,
            PINNAE_ROTATION,
            "frond lean from vertical at the crown, radians",
        );
        v.number(
            "pinnae_rotation_randomness",
            self.pinnae_rotation_randomness,
            PINNAE_ROTATION_RANDOMNESS,
            "lean and azimuth deviation between fronds, fraction",
        );
        v.number("pinnae_gravity", self.pinnae_gravity, PINNAE_GRAVITY, "droop of a frond towards its tip, radians");
        v.number("pinna_rotation", self.pinna_rotation, PINNA_ROTATION, "angle of the pinnae from the rachis, radians");
        v.number(
            "pinnae_contour",
            self.pinnae_contour,
            PINNAE_CONTOUR,
            "frond outline: 0 widest at the base, 1 widest a sixth of the way up",
        );
        v.number(
            "leaf_width_randomness",
            self.leaf_width_randomness,
            LEAF_WIDTH_RANDOMNESS,
            "leaflet width deviation, fraction",
        );
    }
}

pub fn species() -> Species<FernParams> {
    Species {
        name: "fern",
        class: "fern",
        description: "a fern: bipinnate fronds arching out from a crown",
        params: FernParams::default(),
        build,
    }
}

/// What every frond shares.
struct Shape {
    pinna: u32,
    leaves: u32,
    length: f32,
    lean: f32,
    lean_randomness: f32,
    gravity: f32,
    pinna_rotation: f32,
    contour: f32,
    width_randomness: f32,
    detail: Detail,
}

fn build(p: &FernParams, seed: Seed, detail: Detail) -> Plant {
    let fronds = count(p.num_pinnae, NUM_PINNAE);
    let pinna = count(p.num_pinna, NUM_PINNA);
    let affordable = LEAF_BUDGET / (fronds * pinna * 2 * 2) as usize / LEAFLET_TRIANGLES;
    let shape = Shape {
        pinna: match detail {
            Detail::Near => pinna,
            Detail::Far => pinna.div_ceil(2),
        },
        leaves: count(p.num_leaves, NUM_LEAVES).min(affordable.max(1) as u32),
        length: real(p.frond_length, FROND_LENGTH),
        lean: real(p.pinnae_rotation, PINNAE_ROTATION),
        lean_randomness: real(p.pinnae_rotation_randomness, PINNAE_ROTATION_RANDOMNESS),
        gravity: real(p.pinnae_gravity, PINNAE_GRAVITY),
        pinna_rotation: real(p.pinna_rotation, PINNA_ROTATION),
        contour: real(p.pinnae_contour, PINNAE_CONTOUR),
        width_randomness: real(p.leaf_width_randomness, LEAF_WIDTH_RANDOMNESS),
        detail,
    };
    let (age, variety) = (real(p.age, AGE), real(p.age_variety, AGE_VARIETY));
    let green = Vec3::new(0.05, 0.15, 0.035);
    let (mut rachises, mut leaves) = (TriMesh::default(), TriMesh::default());
    for f in 0..fronds {
        let mut rng = seed.child("frond").index(f as u64).rng();
        let frond_age = (age + variety * gauss(&mut rng)).clamp(0.05, 1.0);
        let azimuth = TAU * (f as f32 + 0.5 * shape.lean_randomness * signed(&mut rng)) / fronds as f32;
        let (rachis, leaf_mesh) = frond(&shape, azimuth, frond_age, &mut rng);
        let colour = vary(&mut rng, green, 0.12);
        geom::append(&mut rachises, &painted(rachis, vary(&mut rng, Vec3::new(0.08, 0.12, 0.03), 0.1)));
        geom::append(&mut leaves, &painted_along(leaf_mesh, colour * 0.85, colour * 1.1));
    }
    let mut plant = plant([
        part("Stem", stem(Vec3::new(0.08, 0.12, 0.03)), false, rachises),
        part("Leaves", leaf(green), true, leaves),
    ]);
    fit(&mut plant, Measure::Height, HEIGHT.0, HEIGHT.1);
    plant
}

/// The frond's outline: pinna length over the longest at `t` (0 at the base, 1 at the tip),
/// blending Infinigen's two contour modes.
fn contour(t: f32, mode: f32) -> f32 {
    let linear = 1.0 - t;
    let peaked = if t < 1.0 / 6.0 { 0.4 + 3.6 * t } else { (1.0 - t) * 1.2 };
    (linear + (peaked - linear) * mode).max(0.06)
}

/// One frond: its rachis tube and its leaf surfaces.
fn frond(s: &Shape, azimuth: f32, age: f32, rng: &mut Rng) -> (TriMesh, TriMesh) {
    let length = s.length * (0.45 + 0.55 * age) * (1.0 + 0.08 * gauss(rng));
    let lean = s.lean * (0.4 + 0.6 * age) * (1.0 + s.lean_randomness * gauss(rng)).max(0.2);
    // Young fronds curl over at the tip: a fiddlehead of up to about a full turn.
    let curl = (1.0 - age) * 5.0;
    let gravity = s.gravity * (1.0 + 0.2 * gauss(rng));
    let segments = match s.detail {
        Detail::Near => 16,
        Detail::Far => 5,
    };
    let crown = heading(azimuth, PI / 2.0) * 0.02;
    let mut path = curve(crown, length, segments, |t| heading(azimuth, lean + gravity * t * t + curl * t * t * t * t));
    keep_above(&mut path, 0.01);
    let n = path.len();
    let radius = 0.003 + 0.004 * s.length;
    let radii: Vec<f32> = (0..n).map(|i| radius * (1.0 - 0.8 * i as f32 / (n - 1) as f32)).collect();
    let rachis = geom::tube(&path, &radii, if s.detail == Detail::Near { 5 } else { 3 }, true);

    let side = across(azimuth);
    let mut leaves = TriMesh::default();
    for j in 0..s.pinna {
        for sign in [1.0f32, -1.0] {
            let t = 0.12 + 0.86 * (j as f32 + 0.5 + 0.25 * sign) / s.pinna as f32;
            let (at, tangent) = point_at(&path, t);
            let normal = tangent.cross(side).normalize_or(Vec3::Z);
            let pinna_length = length * 0.3 * contour(t, s.contour) * (1.0 + 0.08 * gauss(rng));
            let rotation = s.pinna_rotation * (1.0 + 0.05 * gauss(rng));
            let dir = (tangent * libm::cosf(rotation) + side * sign * libm::sinf(rotation) - normal * 0.15).normalize();
            let pinna = match s.detail {
                Detail::Near => leaflets(at, dir, normal, pinna_length, s, rng),
                Detail::Far => leaflet(at, dir, normal, pinna_length, 0.5, 3),
            };
            geom::append(&mut leaves, &pinna);
        }
    }
    keep_above(&mut leaves.positions, 0.0);
    (rachis, leaves)
}

/// A pinna's leaflets in pairs along its axis, shrinking towards its tip.
fn leaflets(at: Vec3, dir: Vec3, normal: Vec3, length: f32, s: &Shape, rng: &mut Rng) -> TriMesh {
    let across_pinna = normal.cross(dir).normalize_or(Vec3::X);
    let mut mesh = TriMesh::default();
    for k in 0..s.leaves {
        let u = (k as f32 + 0.5) / s.leaves as f32;
        let from = at + dir * length * u;
        let leaflet_length = length * 0.32 * (1.0 - 0.7 * u);
        for sign in [1.0f32, -1.0] {
            let d = (dir * 0.45 + across_pinna * sign * 0.9).normalize();
            let width = 0.45 * (1.0 + s.width_randomness * gauss(rng)).clamp(0.3, 1.7);
            geom::append(&mut mesh, &leaflet(from, d, normal, leaflet_length, width, 4));
        }
    }
    mesh
}

/// A pointed leaf-shaped ribbon of `points` points from `at` along `dir`, lying in the plane
/// with the given normal, `width` times as wide as long at its widest.
fn leaflet(at: Vec3, dir: Vec3, normal: Vec3, length: f32, width: f32, points: u32) -> TriMesh {
    let path: Vec<Vec3> = (0..points).map(|i| at + dir * length * i as f32 / (points - 1) as f32).collect();
    let side = normal.cross(dir).normalize_or(Vec3::X);
    geom::ribbon(&path, |t| width * length * libm::powf(libm::sinf(PI * t).max(0.0), 0.6), |_| side, 0.2, 1)
}
