//! Bellflower (Campanula): bells with five-lobed rims hanging from short stalks along the
//! nodding top of an arching stem.

use std::f32::consts::TAU;
use std::ops::RangeInclusive;

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use super::HEIGHT;
use super::stem::{Stem, StemParams, stem_parts};
use crate::assemble::{Measure, fit, part, plant};
use crate::loft::revolve;
use crate::look::{painted_along, petal, pick, vary};
use crate::paths::{curve, heading};
use crate::random::{between, signed, unit};
use strata_core::preset::{clamp_count as count, clamp_real as real};

const NUM_BELLS: RangeInclusive<i64> = 1..=7;
const BELL_LENGTH: RangeInclusive<f64> = 0.01..=0.035;
const BELL_FLARE: RangeInclusive<f64> = 0.0..=0.8;
const LOBE_DEPTH: RangeInclusive<f64> = 0.0..=0.4;
const ARCH: RangeInclusive<f64> = 0.0..=1.5;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BellflowerParams {
    pub stem: StemParams,
    pub num_bells: i64,
    pub bell_length: f64,
    pub bell_flare: f64,
    pub lobe_depth: f64,
    pub arch: f64,
}

impl Default for BellflowerParams {
    fn default() -> Self {
        BellflowerParams {
            stem: StemParams::new(0.45, 4, 0.05, 0.25),
            num_bells: 4,
            bell_length: 0.022,
            bell_flare: 0.4,
            lobe_depth: 0.2,
            arch: 0.8,
        }
    }
}

impl Params for BellflowerParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.section("stem", &self.stem);
        v.integer("num_bells", self.num_bells, NUM_BELLS, "bells along the top of the stem");
        v.number("bell_length", self.bell_length, BELL_LENGTH, "bell length, metres");
        v.number("bell_flare", self.bell_flare, BELL_FLARE, "widening of the rim, fraction of the length");
        v.number("lobe_depth", self.lobe_depth, LOBE_DEPTH, "depth of the five rim lobes");
        v.number("arch", self.arch, ARCH, "bend of the stem's top over towards the ground, radians");
    }
}

pub fn species() -> Species<BellflowerParams> {
    Species {
        name: "bellflower",
        class: "flower",
        description: "a bellflower: five-lobed bells hanging along an arching stem",
        params: BellflowerParams::default(),
        build,
    }
}

/// Violet, blue-violet, white.
const PALETTE: [Vec3; 3] = [Vec3::new(0.22, 0.1, 0.5), Vec3::new(0.12, 0.14, 0.55), Vec3::new(0.72, 0.72, 0.75)];

fn build(p: &BellflowerParams, seed: Seed, detail: Detail) -> Plant {
    let stem = Stem::grow(&p.stem, seed, detail, real(p.arch, ARCH));
    let bells = count(p.num_bells, NUM_BELLS);
    let length = real(p.bell_length, BELL_LENGTH);
    let colour = pick(&mut seed.child("colour").rng(), &PALETTE);
    let bell = bell(p, detail);
    let (stalk_segments, stalk_sides) = match detail {
        Detail::Near => (4, 5),
        Detail::Far => (1, 3),
    };
    let (mut stalks, mut petals) = (TriMesh::default(), TriMesh::default());
    for i in 0..bells {
        let mut rng = seed.child("bell").index(i as u64).rng();
        // The top bell at the tip, the others spaced down the upper third.
        let t = 1.0 - 0.35 * i as f32 / bells.max(2) as f32 - 0.03 * unit(&mut rng) * i.min(1) as f32;
        let from = stem.at(t);
        let azimuth = TAU * unit(&mut rng);
        let reach = between(&mut rng, 1.0, 1.6) * length;
        // A short stalk out and over, ending where the bell hangs.
        let stalk = curve(from, reach, stalk_segments, |s| heading(azimuth, 0.9 + 1.6 * s));
        let radii: Vec<f32> =
            (0..stalk.len()).map(|k| stem.radius * (0.45 - 0.15 * k as f32 / stalk.len() as f32)).collect();
        geom::append(&mut stalks, &geom::tube(&stalk, &radii, stalk_sides, true));
        let top = *stalk.last().expect("a stalk has points");
        let swing = glam::Quat::from_rotation_z(azimuth) * glam::Quat::from_rotation_y(0.25 * signed(&mut rng));
        let size = between(&mut rng, 0.85, 1.1);
        let to = glam::Affine3A::from_scale_rotation_translation(Vec3::splat(size), swing, top)
            * glam::Affine3A::from_translation(-Vec3::Z * length * 1.02);
        let c = vary(&mut rng, colour, 0.08);
        geom::append(&mut petals, &painted_along(geom::transformed(&bell, to), c * 0.7, c));
    }
    let [stem_part, leaves] = stem_parts(&p.stem, &stem, &stalks, seed);
    let mut plant = plant([stem_part, leaves, part("Petals", petal(colour), true, petals)]);
    fit(&mut plant, Measure::Height, HEIGHT.0, HEIGHT.1);
    plant
}

/// One bell about +z: open rim at z = 0, closed top at its length; texture v runs rim to top
/// reversed (1 at the rim) so the rim is the paler end.
fn bell(p: &BellflowerParams, detail: Detail) -> TriMesh {
    let length = real(p.bell_length, BELL_LENGTH);
    let flare = real(p.bell_flare, BELL_FLARE);
    let lobes = real(p.lobe_depth, LOBE_DEPTH);
    let (around, rings) = match detail {
        Detail::Near => (20, 8),
        Detail::Far => (8, 3),
    };
    let profile: Vec<Vec2> = (0..rings)
        .map(|i| {
            let s = i as f32 / rings as f32;
            let open = 1.0 - s;
            let r = length * (0.32 * libm::sqrtf(1.0 - s * s * s) + 0.5 * flare * open * open * open * open);
            Vec2::new(r.max(0.05 * length), length * s)
        })
        .collect();
    let mut mesh = revolve(
        &profile,
        around,
        |i, a| {
            let open = 1.0 - i as f32 / rings as f32;
            1.0 + lobes * open * open * open * libm::cosf(5.0 * a)
        },
        None,
        Some(length * 1.02),
    );
    mesh.uvs = mesh.positions.iter().map(|q| Vec2::new(0.0, 1.0 - q.z / length)).collect();
    mesh
}
