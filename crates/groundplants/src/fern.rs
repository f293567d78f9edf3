//! A fern: bipinnate fronds arching out from a crown. Each frond is a rachis (tube) carrying
//! pinnae on both sides, each pinna leaflets on both sides (at Far, each pinna is a single
//! leaf-shaped ribbon). Young fronds stand upright and curl at the tip (fiddleheads); after
//! Infinigen's Fern parameters.

use std::f32::consts::{PI, TAU};

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::preset::Params;
use strata_core::{Rng, Seed};
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, fit, part, plant};
use crate::look::{leaf, painted, painted_along, stem, vary};
use crate::paths::{across, curve, heading, keep_above, point_at};
use crate::random::{gauss, signed};

/// The fern's top lies in this range (metres).
pub const HEIGHT: (f32, f32) = (0.4, 1.2);

/// Leaf triangles allowed at Near; leaflets per pinna are reduced to stay within it.
const LEAF_BUDGET: usize = 17_000;
/// Triangles of one leaflet (a four-point pointed ribbon).
const LEAFLET_TRIANGLES: usize = 4;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct FernParams {
    /// fronds from the crown
    #[param(range = 3..=14, default = 8)]
    pub num_pinnae: i64,
    /// pinnae per side of a frond (half at Far)
    #[param(range = 6..=30, default = 16)]
    pub num_pinna: i64,
    /// leaflets per side of a pinna (Near; capped by the budget)
    #[param(range = 2..=12, default = 6)]
    pub num_leaves: i64,
    /// length of a grown frond, metres
    #[param(range = 0.4..=1.3, default = 0.75, unit = "m")]
    pub frond_length: f64,
    /// frond age: young fronds are short, upright and curled at the tip
    #[param(range = 0.0..=1.0, default = 0.75)]
    pub age: f64,
    /// age deviation between fronds
    #[param(range = 0.0..=0.5, default = 0.2)]
    pub age_variety: f64,
    /// frond lean from vertical at the crown, radians
    #[param(range = 0.2..=1.3, default = 0.6, unit = "rad")]
    pub pinnae_rotation: f64,
    /// lean and azimuth deviation between fronds, fraction
    #[param(range = 0.0..=0.5, default = 0.15, unit = "fraction")]
    pub pinnae_rotation_randomness: f64,
    /// droop of a frond towards its tip, radians
    #[param(range = 0.0..=1.5, default = 0.7, unit = "rad")]
    pub pinnae_gravity: f64,
    /// angle of the pinnae from the rachis, radians
    #[param(range = 0.6..=1.5, default = 1.1, unit = "rad")]
    pub pinna_rotation: f64,
    /// frond outline: 0 widest at the base, 1 widest a sixth of the way up
    #[param(range = 0.0..=1.0, default = 0.5)]
    pub pinnae_contour: f64,
    /// leaflet width deviation, fraction
    #[param(range = 0.0..=0.5, default = 0.2, unit = "fraction")]
    pub leaf_width_randomness: f64,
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
    let p = &p.clamped();
    let fronds = p.num_pinnae as u32;
    let pinna = p.num_pinna as u32;
    let affordable = LEAF_BUDGET / (fronds * pinna * 2 * 2) as usize / LEAFLET_TRIANGLES;
    let shape = Shape {
        pinna: match detail {
            Detail::Near => pinna,
            Detail::Far => pinna.div_ceil(2),
        },
        leaves: (p.num_leaves as u32).min(affordable.max(1) as u32),
        length: p.frond_length as f32,
        lean: p.pinnae_rotation as f32,
        lean_randomness: p.pinnae_rotation_randomness as f32,
        gravity: p.pinnae_gravity as f32,
        pinna_rotation: p.pinna_rotation as f32,
        contour: p.pinnae_contour as f32,
        width_randomness: p.leaf_width_randomness as f32,
        detail,
    };
    let (age, variety) = (p.age as f32, p.age_variety as f32);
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
