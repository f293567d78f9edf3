//! Bellflower (Campanula): bells with five-lobed rims hanging from short stalks along the
//! nodding top of an arching stem.

use std::f32::consts::TAU;

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use super::HEIGHT;
use super::stem::{Stem, StemParams, stem_parts};
use crate::assemble::{Measure, fit, part, plant};
use crate::loft::revolve;
use crate::look::{painted_along, petal, pick, vary};
use crate::paths::{curve, heading};
use crate::random::{between, signed, unit};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct BellflowerParams {
    #[param(section, default = StemParams::new(0.45, 4, 0.05, 0.25))]
    pub stem: StemParams,
    /// bells along the top of the stem
    #[param(range = 1..=7, default = 4)]
    pub num_bells: i64,
    /// bell length, metres
    #[param(range = 0.01..=0.035, default = 0.022, unit = "m")]
    pub bell_length: f64,
    /// widening of the rim, fraction of the length
    #[param(range = 0.0..=0.8, default = 0.4)]
    pub bell_flare: f64,
    /// depth of the five rim lobes
    #[param(range = 0.0..=0.4, default = 0.2)]
    pub lobe_depth: f64,
    /// bend of the stem's top over towards the ground, radians
    #[param(range = 0.0..=1.5, default = 0.8, unit = "rad")]
    pub arch: f64,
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
    let p = &p.clamped();
    let stem = Stem::grow(&p.stem, seed, detail, p.arch as f32);
    let bells = p.num_bells as u32;
    let length = p.bell_length as f32;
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
    let p = &p.clamped();
    let length = p.bell_length as f32;
    let flare = p.bell_flare as f32;
    let lobes = p.lobe_depth as f32;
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
